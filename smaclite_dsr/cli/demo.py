"""The `demo` command's run: `compare` with the demo's settings (its arguments, their check and `-h`
text: `cli.demo_args`)."""
from __future__ import annotations

import argparse

from smaclite_dsr.cli import compare, compare_args


def run(args: argparse.Namespace) -> int:
    print(compare_args.command_line(args.compare), flush=True)
    return compare.run(args.compare)
