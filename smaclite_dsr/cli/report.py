"""The `report` command's run: write the report and print its table (its arguments, their check and `-h`
text: `cli.report_args`)."""
from __future__ import annotations

import argparse
from pathlib import Path

from smaclite_dsr.experiments.report import write_sweep_report


def run(args: argparse.Namespace) -> int:
    root = Path(args.runs_dir)  # checked by `report_args.check`
    report = write_sweep_report(root, args.out, title=args.title or f"Runs under {root}",
                                notes=args.note, expected_seeds=args.seeds, metric=args.metric)
    print(f"report: {report}")
    table = report.parent / "table1.md"
    print((table if table.is_file() else report.parent / "results.md").read_text())
    return 0
