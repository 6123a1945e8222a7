"""Write the report of the runs under a folder, in the paper's forms.

  smaclite-train report runs/paper-table1
  smaclite-train report runs/sight-dilemma --out reports/sight-dilemma --title "Sight range dilemma"
  smaclite-train report runs/combat --metric test/return_mean --metric test/win_rate

Runs are found as RUNS_DIR/<scenario>/<method>/seed<k>/ (what `sweep` and `compare` write). The report
folder (default RUNS_DIR/report) holds report.md, linking:
- table1.md / table1.csv: the paper's Table 1 form, one row per setting (scenario at sight range d, a
  trainer): the final test return (LBF, RWARE) or win rate (SMAC), mean ± std over seeds, without DSR
  (the fixed range d) and with DSR (the paper's set ending at d), the higher in bold;
- results.md / results.csv: every method of every scenario (schedules, ablations, other sets too);
- per scenario, learning curves (mean and std band over seeds) and the share of training episodes at
  each sight range for the methods that vary it (per unit type for per-type DSR); per Table-1 setting,
  its learning curves;
- per scenario that compares fixed ranges or sensing costs, the front of final performance against the
  mean chosen range (<scenario>_front.png / .csv).
A run that has not reached its t_max is partial; a setting a sweep asked for (RUNS_DIR/sweep_*.json)
with no run, or with fewer seeds than asked, is marked as such. Nothing is dropped silently.
A rebuild into the same folder removes the files the last build wrote and this one does not (a scenario
gone, a figure renamed; their list is the folder's .report-files) and touches nothing else there.
"""
from __future__ import annotations

import argparse
from pathlib import Path

from smaclite_dsr.cli.values import integer, output_folder
from smaclite_dsr.experiments.experiment_file import MAX_RUNS
from smaclite_dsr.experiments.methods import reference_of
from smaclite_dsr.experiments.records import discover
from smaclite_dsr.scenario import scenario_label
from smaclite_dsr.validate import ConfigError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("runs_dir", metavar="RUNS_DIR", help="folder of runs (<scenario>/<method>/seed<k>/)")
    parser.add_argument("--out", type=output_folder, metavar="DIR", help="report folder (default: RUNS_DIR/report)")
    parser.add_argument("--title", help="the report's title (default: the folder's name)")
    parser.add_argument("--note", action="append", default=[], metavar="TEXT",
                        help="a paragraph at the top of report.md (repeatable): the command, machine, wall time")
    parser.add_argument("--metric", metavar="TAG", action="append",
                        help="test metric of the results table and curves, e.g. test/return_mean "
                             "(default: win rate on SMAC maps, else return); repeat it to report more "
                             "metrics, each with its own curves and statistics (the first is the main one)")
    parser.add_argument("--seeds", type=integer(1, MAX_RUNS, "a number of seeds"), metavar="N",
                        help="seeds each setting should have, where no sweep plan says (default: the most found)")


def check(args: argparse.Namespace) -> None:
    """The folder of runs and each --metric, before the report's plotting loads: a metric no run logged
    is refused with the ones they did."""
    root = Path(args.runs_dir)
    if not root.is_dir():
        raise ConfigError(f"{root}: no such folder" if not root.exists() else f"{root}: a file, not a folder of runs")
    if args.out is None:
        output_folder(str(root / "report"))
    runs = discover(root)
    for r in runs:  # a config.yaml copied from another run would put its curves in the wrong row
        ref = reference_of(r.method)
        trainer = (ref[1] if ref else r.method).split("/")[0].split("+")[0]
        if (r.scenario_ref and scenario_label(r.scenario_ref) != r.scenario) or \
                (r.trainer_ref and not ref and r.trainer_ref != trainer):
            raise ConfigError(f"{r.run_dir / 'config.yaml'}: the config of a run of {scenario_label(r.scenario_ref)} "
                              f"with {r.trainer_ref}, in the folder of scenario {r.scenario!r}, method {r.method!r}: "
                              f"{root} must hold <scenario>/<method>/seed<k>/ (is it a folder above that?), or the "
                              "file belongs to another run")
    if args.metric:
        logged = sorted({k for r in runs for k in r.metrics})
        for metric in args.metric:
            if metric not in logged:
                raise ConfigError(f"--metric {metric!r}: no run under {root} logged it (logged: "
                                  f"{', '.join(logged) or 'nothing: no run with metrics'})")
