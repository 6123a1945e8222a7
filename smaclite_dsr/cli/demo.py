"""The `demo` command's run: `compare` with the demo's settings (its arguments and `-h` text:
`cli.demo_args`)."""
from __future__ import annotations

import argparse

from smaclite_dsr.cli import compare, compare_args

SCENARIO = "lbf-8x8-2p-2f-coop"
METHODS = "mappo+sight=2,mappo+sight=8,mappo+sight=8+dsr"
SETS = ("standardise_rewards=true", "test_interval=10000", "test_episodes=50", "log_interval=10000")


def run(args: argparse.Namespace) -> int:
    argv = [SCENARIO, "--methods", METHODS, "--seeds", str(args.seeds), "--t-max", str(args.t_max), "--out",
            args.out, "--workers", str(args.workers), "--set", *SETS]
    parser = argparse.ArgumentParser(prog="smaclite-train compare")
    compare_args.add_arguments(parser)
    cmd = parser.parse_args(argv)
    print(compare_args.command_line(cmd), flush=True)
    return compare.run(cmd)
