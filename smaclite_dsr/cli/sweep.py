"""The `sweep` command's run: expand the experiment file's grid, run it, record and report it (its
arguments and `-h` text: `cli.sweep_args`)."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from smaclite_dsr.experiments import plans
from smaclite_dsr.experiments.report import write_sweep_report
from smaclite_dsr.experiments.runner import config_drift, run_all, summary_line
from smaclite_dsr.experiments.runs import run_state


def run(args: argparse.Namespace) -> int:
    exp, grid, chosen = args.experiment, args.grid, args.chosen  # read and checked by `sweep_args.check`
    out = Path(args.out or Path("runs") / exp.name)
    results = Path(args.results) if args.results else None
    if args.order == "seed":
        chosen = sorted(chosen, key=lambda r: (r.spec.seed, r.index))
    scale = f", budgets x{args.scale:g}" if args.scale != 1.0 else ""
    print(f"{exp.name}: {len(grid)} runs in the grid, {len(chosen)} chosen{scale}, into {out}", file=sys.stderr)
    width = len(str(max(len(grid) - 1, 0)))
    for r in chosen:
        state = run_state(r.spec, out, results)
        print(f"  #{r.index:<{width}} {state:<7} {r.name}  t_max {r.spec.t_max:,}", file=sys.stderr)
        if state != "new":
            for diff in config_drift(r.spec, out):
                print(f"  {'':<{width + 1}} warning: the existing run differs ({diff}); it is kept as it is",
                      file=sys.stderr)
    if args.list or not chosen:
        return 0
    plan_folders = (out, results) if results is not None else (out,)
    for folder in plan_folders:
        plans.write_plan(folder, exp.plan_header(args.scale), [r.plan_entry() for r in chosen])
    records = run_all([r.spec for r in chosen], out, workers=args.workers, backend=args.backend,
                      address=args.address, labels={r.name: f"#{r.index}" for r in chosen}, results=results,
                      resources=args.resources, retries=args.retries, status_every=args.status_every)
    for folder in plan_folders:
        plans.record_results(folder, exp.name, records)
    print(f"{exp.name}: {summary_line(records)}", file=sys.stderr)
    for rec in records:
        if rec["state"] == "failed":
            print(f"  failed {rec['run']}: {rec['error']}", file=sys.stderr)
    if not args.no_report:
        report = write_sweep_report(out, title=f"{exp.name}: {exp.description}" if exp.description else exp.name,
                                    notes=["Command: `smaclite-train sweep " + " ".join(sys.argv[2:]) + "`"])
        print(f"report: {report}")
    return 1 if any(r["state"] == "failed" for r in records) else 0
