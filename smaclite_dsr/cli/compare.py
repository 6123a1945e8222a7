"""The `compare` command's run: check every method, run the seeds, write the report and print one line
per method (its arguments and `-h` text: `cli.compare_args`)."""
from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

from smaclite_dsr.cli.compare_args import command_line, split_methods
from smaclite_dsr.cli.errors import fail
from smaclite_dsr.experiments.methods import parse_method
from smaclite_dsr.experiments.records import discover
from smaclite_dsr.experiments.report import write_report
from smaclite_dsr.experiments.runner import build_config, run_all, summary_line
from smaclite_dsr.experiments.runs import RunSpec
from smaclite_dsr.experiments.settings import group
from smaclite_dsr.scenario import scenario_label
from smaclite_dsr.train.config import parse_set


def run(args: argparse.Namespace) -> int:
    methods = split_methods(args.methods)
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
