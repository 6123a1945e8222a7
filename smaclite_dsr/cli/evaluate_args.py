"""Run test episodes from a run's latest checkpoint (or --model) and print the result. A damaged model
file is refused, naming the newest intact one before it.

The policy plays with its evaluation epsilon (PPO: sampling from itself) at the controller's evaluation
range (DSR: the range with the best window mean; fixed: its range; schedule: the current phase's), unless
--sight says otherwise.

Examples:
  smaclite-train eval runs/5m_vs_6m/qmix/dsr3-6-9/seed0
  smaclite-train eval runs/5m_vs_6m/qmix/dsr3-6-9/seed0 --episodes 200 --sight 9 --gif replay.gif
"""
# (The docstring above is the command's `-h`.) The arguments live apart from the run (`cli.evaluate`),
# which loads torch and the simulators, so `-h` and a mistyped option are answered in a fraction of a second.
from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run_dir", metavar="RUN_DIR", help="a run folder (holds config.yaml and checkpoints/)")
    parser.add_argument("--model", "--checkpoint", dest="model", metavar="PATH",
                        help="a model_<step>.pt file (default: the latest)")
    parser.add_argument("--episodes", type=int, metavar="N", help="test episodes (default: the run's test_episodes)")
    parser.add_argument("--sight", type=float, metavar="D", help="sight range (default: the controller's choice)")
    parser.add_argument("--epsilon", type=float, metavar="E",
                        help="exploration epsilon (default: the run's evaluation_epsilon)")
    parser.add_argument("--seed", type=int, default=12345, metavar="K", help="seed of the test episodes")
    parser.add_argument("--envs", type=int, metavar="N", help="envs stepped together (default: test_parallel_envs)")
    parser.add_argument("--device", choices=["cpu", "cuda"], help="torch device (default: the run's)")
    parser.add_argument("--gif", metavar="PATH", help="also write a replay of one episode (combat maps), the same "
                                                      "as `smaclite-train replay`: a .gif, or an .mp4 with the "
                                                      "video extra")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
