"""Compare methods head to head on one scenario, over seeds, and write a report.

  smaclite-train compare dt-sz --methods im_qatten,im_qatten+cama,im_qatten+dsr --seeds 3 --t-max 200000
  smaclite-train compare 8m_vs_9m --methods qmix,qmix+dsr --seeds 5 --t-max 1000000 --set env_args.state=global

A method is a trainer plus modifiers: +dsr (DSR over the paper's set for the scenario's range),
+dsr=3,6,9, +sight=21, +schedule=2,4,6,8,10, +cama (CAMA's ranking), +qatten (Qatten mixer).
Runs go to OUT/<scenario>/<method>/seed<k>/ on a local process pool; finished runs are not rerun and
killed ones continue from their last checkpoint, so the same command resumes a comparison. The report
(OUT/<scenario>/report/: learning curves, the ranges DSR chose, results.md and results.csv) is
written at the end, from whatever runs exist.
"""
from __future__ import annotations

import argparse
import csv
import re
import sys
from pathlib import Path

from smaclite_dsr.cli.errors import fail
from smaclite_dsr.experiments.methods import parse_method
from smaclite_dsr.experiments.records import discover
from smaclite_dsr.experiments.report import write_report
from smaclite_dsr.experiments.runner import build_config, run_all, summary_line
from smaclite_dsr.experiments.runs import RunSpec
from smaclite_dsr.experiments.settings import group
from smaclite_dsr.scenario import scenario_label
from smaclite_dsr.train.config import parse_set


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="scenario name or YAML path")
    parser.add_argument("--methods", required=True, metavar="M1,M2,..",
                        help="comma-separated methods, e.g. im_qatten,im_qatten+cama,im_qatten+dsr")
    parser.add_argument("--seeds", type=int, default=3, metavar="N", help="seeds 0..N-1 per method (default 3)")
    parser.add_argument("--t-max", type=int, required=True, metavar="T", help="training env steps per run")
    parser.add_argument("--out", default="runs/compare", metavar="DIR", help="folder of runs (default runs/compare)")
    parser.add_argument("--workers", type=int, metavar="N", help="runs at a time (default: the CPU count)")
    parser.add_argument("--set", action="extend", nargs="+", default=[], metavar="KEY=VALUE",
                        help="override settings of every run (as smaclite-train --set)")
    parser.add_argument("--report-only", action="store_true", help="write the report from existing runs")


def split_methods(text: str) -> list[str]:
    """'qmix,qmix+dsr=3,6,9' -> ['qmix', 'qmix+dsr=3,6,9']: a comma before a digit belongs to a set."""
    return [m.strip() for m in re.split(r",(?=\s*[A-Za-z_])", text) if m.strip()]


def run(args: argparse.Namespace) -> int:
    methods = split_methods(args.methods)
    if not methods:
        return fail("--methods: give at least one method", "compare")
    if args.seeds < 1 or args.t_max < 1:
        return fail("--seeds and --t-max must be positive", "compare")
    sets = tuple(parse_set(args.set).items())
    specs = [RunSpec(args.scenario, m, seed, args.t_max, sets) for m in methods for seed in range(args.seeds)]
    for m in methods:  # every method is checked (trainer, modifiers, ranges) before anything runs
        try:
            parse_method(m)
            build_config(RunSpec(args.scenario, m, 0, args.t_max, sets))
        except ValueError as exc:
            return fail(str(exc), "compare")
    out = Path(args.out)
    records = []
    if not args.report_only:
        print(f"{len(specs)} runs: {len(methods)} methods x {args.seeds} seeds on {scenario_label(args.scenario)}, "
              f"t_max {args.t_max:,}, into {out}", file=sys.stderr)
        records = run_all(specs, out, workers=args.workers)
        print(f"runs: {summary_line(records)}", file=sys.stderr)
        for r in records:
            if r["state"] == "failed":
                print(f"  failed {r['run']}: {r['error']}", file=sys.stderr)
    scen = scenario_label(args.scenario)
    runs = [r for r in discover(out) if r.scenario == scen and r.method in methods]
    settings = sorted(group(r for r in runs), key=lambda s: methods.index(s.method))
    report = write_report(settings, out / scen / "report", f"{scen}: {', '.join(methods)}", expected_seeds=args.seeds,
                          notes=[f"{args.seeds} seeds per method, t_max {args.t_max:,} env steps each.",
                                 f"Command: `{command_line(args)}`"])
    print(f"report: {report}")
    print((report.parent / "results.md").read_text())
    print(final_lines(report.parent, scen))
    return 1 if any(r["state"] == "failed" for r in records) else 0


def command_line(args: argparse.Namespace) -> str:
    """The compare command that makes these runs (whichever way it was started)."""
    parts = ["smaclite-train compare", args.scenario, "--methods", args.methods, "--seeds", str(args.seeds),
             "--t-max", str(args.t_max), "--out", args.out]
    if args.set:
        parts += ["--set", *args.set]
    return " ".join(parts)


def final_lines(folder: Path, scenario: str) -> str:
    """One line per method (its final result, mean ± std and IQM with its interval, over seeds), then
    the figures to look at."""
    results = list(csv.DictReader((folder / "results.csv").open()))
    iqm = {r["method"]: r for r in csv.DictReader((folder / "statistics.csv").open()) if r["score"] == "final"
           and r["metric"] == results[0]["metric"]} if results and (folder / "statistics.csv").is_file() else {}
    width = max((len(r["method"]) for r in results), default=0)
    lines = []
    for r in results:
        if int(r["seeds"]) == 0:
            lines.append(f"{r['method']:<{width}}  no result ({r['status']})")
            continue
        line = f"{r['method']:<{width}}  final test {r['metric'].replace('_', ' ')} {float(r['mean']):.3f} ± " \
               f"{float(r['std']):.3f} over {r['seeds']} seeds"
        if r["method"] in iqm:
            q = iqm[r["method"]]
            line += f"; IQM {float(q['iqm']):.3f} [{float(q['iqm_low']):.3f}, {float(q['iqm_high']):.3f}]"
            if q["meaningful"] != "True":
                line += " (under 3 seeds: the interval is not meaningful)"
        lines.append(line)
    lines.append(f"learning curves: {folder / (scenario + '_curves.png')}")
    if (folder / f"{scenario}_sight_ranges.png").is_file():
        lines.append(f"ranges DSR chose: {folder / (scenario + '_sight_ranges.png')}")
    return "\n".join(lines)
