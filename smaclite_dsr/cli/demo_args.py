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


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seeds", type=int, default=2, metavar="N", help="seeds per method (default 2)")
    parser.add_argument("--t-max", type=int, default=100_000, metavar="T", help="env steps per run (default 100,000)")
    parser.add_argument("--out", default="runs/demo", metavar="DIR", help="folder of runs (default runs/demo)")
    parser.add_argument("--workers", type=int, default=2, metavar="N", help="runs at a time (default 2)")
