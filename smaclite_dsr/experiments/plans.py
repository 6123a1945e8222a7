"""A sweep's plan file, OUT/sweep_<experiment>.json: the runs each invocation of the sweep asked for
(merged over invocations, in index order) and each one's last state, so that `report` can count a cell's
seeds and mark the runs it still lacks. It reads and writes JSON only, so `report` loads no torch and no
simulator.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Sequence

PLAN_PREFIX = "sweep_"
"""A sweep writes OUT/sweep_<name>.json: the runs it was asked for, so `report` can mark missing ones."""


def plan_path(out: str | Path, experiment: str) -> Path:
    return Path(out) / f"{PLAN_PREFIX}{experiment}.json"


def write_plan(out: str | Path, header: dict[str, Any], runs: Sequence[dict[str, Any]]) -> Path:
    """Write `header` (experiment, file, description, scale) and `runs` (each with its index and name)
    to OUT/sweep_<experiment>.json, merged with the runs that earlier invocations asked for."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    path = plan_path(out, header["experiment"])
    old = {}
    if path.is_file():
        try:
            old = {r["name"]: r for r in json.loads(path.read_text()).get("runs", [])}
        except (OSError, ValueError):
            old = {}
    for r in runs:
        old[r["name"]] = {**old.get(r["name"], {}), **r}
    path.write_text(json.dumps({**header, "runs": sorted(old.values(), key=lambda r: r["index"])}, indent=1))
    return path


def record_results(out: str | Path, experiment: str, records: Sequence[dict]) -> None:
    """Note each run's last state (and a failure's error) in the plan file, for `report`."""
    path = plan_path(out, experiment)
    plan = json.loads(path.read_text())
    by_name = {r["run"]: r for r in records}
    for run in plan["runs"]:
        rec = by_name.get(run["name"])
        if rec is not None:
            run["state"] = rec["state"]
            for key in ("started", "ended", "node"):  # when and where it ran (a skipped run: not now)
                if key in rec and rec["state"] != "skipped":
                    run[key] = rec[key]
            if rec["state"] == "failed":
                run["error"] = rec.get("error", "")
            else:
                run.pop("error", None)
    path.write_text(json.dumps(plan, indent=1))


def read_plans(root: str | Path) -> list[dict]:
    """The runs every sweep into `root` was asked for (see write_plan), in file and index order."""
    runs = []
    for path in sorted(Path(root).glob(f"{PLAN_PREFIX}*.json")):
        try:
            runs += json.loads(path.read_text()).get("runs", [])
        except (OSError, ValueError):
            continue
    return runs
