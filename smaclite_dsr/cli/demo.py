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
from __future__ import annotations

import argparse

from smaclite_dsr.cli import compare

SCENARIO = "lbf-8x8-2p-2f-coop"
METHODS = "mappo+sight=2,mappo+sight=8,mappo+sight=8+dsr"
SETS = ("standardise_rewards=true", "test_interval=10000", "test_episodes=50", "log_interval=10000")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seeds", type=int, default=2, metavar="N", help="seeds per method (default 2)")
    parser.add_argument("--t-max", type=int, default=100_000, metavar="T", help="env steps per run (default 100,000)")
    parser.add_argument("--out", default="runs/demo", metavar="DIR", help="folder of runs (default runs/demo)")
    parser.add_argument("--workers", type=int, default=2, metavar="N", help="runs at a time (default 2)")


def run(args: argparse.Namespace) -> int:
    argv = [SCENARIO, "--methods", METHODS, "--seeds", str(args.seeds), "--t-max", str(args.t_max), "--out",
            args.out, "--workers", str(args.workers), "--set", *SETS]
    parser = argparse.ArgumentParser(prog="smaclite-train compare")
    compare.add_arguments(parser)
    compare_args = parser.parse_args(argv)
    print(compare.command_line(compare_args), flush=True)
    return compare.run(compare_args)
