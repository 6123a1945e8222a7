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
# (The docstring above is the command's `-h`.) The arguments live apart from the run (`cli.compare`), which
# loads torch and the simulators, so `-h` and a mistyped option are answered in a fraction of a second.
from __future__ import annotations

import argparse
import re

from smaclite_dsr.cli.sweep_args import WORKERS, check_workers
from smaclite_dsr.cli.values import COUNT, integer, output_folder
from smaclite_dsr.experiments.experiment_file import MAX_RUNS, check_seed_count
from smaclite_dsr.experiments.methods import parse_method
from smaclite_dsr.experiments.runs import RunSpec, spec_config
from smaclite_dsr.output_paths import check_name, shown
from smaclite_dsr.train.config import MAX_T_MAX, parse_set
from smaclite_dsr.validate import ConfigError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="scenario name or YAML path")
    parser.add_argument("--methods", required=True, metavar="M1,M2,..",
                        help="comma-separated methods, e.g. im_qatten,im_qatten+cama,im_qatten+dsr")
    parser.add_argument("--seeds", type=integer(1, MAX_RUNS, "a number of seeds"), default=3, metavar="N",
                        help="seeds 0..N-1 per method (default 3)")
    parser.add_argument("--t-max", type=COUNT, required=True, metavar="T", help="training env steps per run")
    parser.add_argument("--out", type=output_folder, default="runs/compare", metavar="DIR",
                        help="folder of runs (default runs/compare)")
    parser.add_argument("--workers", type=WORKERS, metavar="N", help="runs at a time (default: the CPU count)")
    parser.add_argument("--set", action="extend", nargs="+", default=[], metavar="KEY=VALUE",
                        help="override settings of every run (as smaclite-train --set)")
    parser.add_argument("--report-only", action="store_true", help="write the report from existing runs")


def check(args: argparse.Namespace) -> None:
    """The counts, before the run loads torch: a seed count or budget out of bounds is answered at once."""
    check_seed_count(args.seeds, "--seeds")
    if not 1 <= args.t_max <= MAX_T_MAX:
        raise ConfigError(f"--t-max: expected an integer in 1..{MAX_T_MAX:,} (10^12 env steps), got {args.t_max}")
    check_workers(args.workers)
    methods = split_methods(args.methods)
    if not methods:
        raise ConfigError(f"--methods {shown(args.methods)}: give at least one method, e.g. qmix,qmix+dsr")
    sets = tuple(parse_set(args.set).items())
    for k, method in enumerate(methods):  # every method's config, checked (its ranges meet the env in the run)
        if method in methods[:k]:
            raise ConfigError(f"--methods: {method!r} is given twice (each method is one folder of runs)")
        parse_method(method)
        check_name(method, "--methods: method")
        spec_config(RunSpec(args.scenario, method, 0, args.t_max, sets))


def split_methods(text: str) -> list[str]:
    """'qmix,qmix+dsr=3,6,9' -> ['qmix', 'qmix+dsr=3,6,9']: a comma before a digit belongs to a set."""
    return [m.strip() for m in re.split(r",(?=\s*[A-Za-z_])", text) if m.strip()]


def command_line(args: argparse.Namespace) -> str:
    """The compare command that makes these runs (whichever way it was started)."""
    parts = ["smaclite-train compare", args.scenario, "--methods", args.methods, "--seeds", str(args.seeds),
             "--t-max", str(args.t_max), "--out", args.out]
    if args.set:
        parts += ["--set", *args.set]
    return " ".join(parts)
