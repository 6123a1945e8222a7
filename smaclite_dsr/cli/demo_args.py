"""The main job on a small default: DSR against fixed sight ranges, head to head, in about 3 minutes.

  smaclite-train demo                       # MAPPO on lbf-8x8-2p-2f-coop: d=2, d=8, DSR over {2,4,6,8}
  smaclite-train demo --seeds 5 --t-max 200000

It is `smaclite-train compare` with these settings (printed before it starts): 2 seeds per method,
100,000 env steps each, both cores, into runs/demo. MAPPO standardises rewards here (EPyMARL's
mappo.yaml does; the paper's table C.5 does not): at this budget the paper's soft target critic
(tau 0.01 per update, one update per 10 episodes) is still near its random start, and its noise
outweighs LBF's small unscaled rewards, so some seeds never learn (see docs/training.md). At the end: one
line per method and the paths of the learning curves and of the ranges DSR chose.
"""
# (The docstring above is the command's `-h`.) The arguments live apart from the run (`cli.demo`), which
# loads torch and the simulators, so `-h` is answered in a fraction of a second.
from __future__ import annotations

import argparse

from smaclite_dsr.cli import compare_args
from smaclite_dsr.cli.sweep_args import WORKERS
from smaclite_dsr.cli.values import COUNT, integer, output_folder
from smaclite_dsr.experiments.experiment_file import MAX_RUNS
from smaclite_dsr.validate import ConfigError

SCENARIO = "lbf-8x8-2p-2f-coop"
METHODS = "mappo+sight=2,mappo+sight=8,mappo+sight=8+dsr"
SETS = ("standardise_rewards=true", "test_interval=10000", "test_episodes=50", "log_interval=10000")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seeds", type=integer(1, MAX_RUNS, "a number of seeds"), default=2, metavar="N",
                        help="seeds per method (default 2)")
    parser.add_argument("--t-max", type=COUNT, default=100_000, metavar="T", help="env steps per run (default 100,000)")
    parser.add_argument("--out", type=output_folder, default="runs/demo", metavar="DIR",
                        help="folder of runs (default runs/demo)")
    parser.add_argument("--workers", type=WORKERS, default=2, metavar="N", help="runs at a time (default 2)")


def check(args: argparse.Namespace) -> None:
    """The compare command the demo is (`args.compare`), checked as `compare` checks its own, before torch loads."""
    argv = [SCENARIO, "--methods", METHODS, "--seeds", str(args.seeds), "--t-max", str(args.t_max), "--out",
            args.out, "--workers", str(args.workers), "--set", *SETS]
    parser = argparse.ArgumentParser(prog="smaclite-train demo", exit_on_error=False)
    compare_args.add_arguments(parser)
    try:
        args.compare = parser.parse_args(argv)
    except argparse.ArgumentError as exc:
        raise ConfigError(str(exc)) from None
    compare_args.check(args.compare)
