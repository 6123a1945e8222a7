"""Runs' compact records: finding, loading and copying them. The one way `report`, `compare` and
`sweep --results` read runs.

A run's record is four small files in its folder, written by the training loop beside its
checkpoints and event files:

    config.yaml     the resolved config (what was run)
    metrics.jsonl   one line per test point (test/, sight/eval_range, the controller's statistics)
    sight.jsonl     one line per log interval: episodes per sight range (per unit type for per-type
                    DSR), the mean range and area, and the controller's evaluation range
    done.json       once the run has finished: its t_max and last test point

A record needs neither TensorBoard events nor checkpoints, so a folder of records alone (a study's
`docs/results/<study>/runs/`, tens of KB a run) reports exactly as the run folders do, and a sweep
told `--results DIR` treats a run whose record is in DIR as finished.
"""
from __future__ import annotations

import json
import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from smaclite_dsr.train.logger import METRICS_FILE, SIGHT_FILE, read_jsonl
from smaclite_dsr.validate import load_yaml

CONFIG_FILE, DONE_FILE = "config.yaml", "done.json"
RECORD_FILES = (CONFIG_FILE, METRICS_FILE, SIGHT_FILE, DONE_FILE)
"""A run's compact record; done.json last, so a record copied part-way never reads as finished."""


def done_t_max(run_dir: str | Path) -> int | None:
    """The t_max a run's done.json records (None: not finished, or no readable done.json)."""
    path = Path(run_dir) / DONE_FILE
    try:
        return int(json.loads(path.read_text()).get("t_max", -1))
    except (OSError, ValueError, AttributeError):
        return None


def is_finished(run_dir: str | Path, t_max: int) -> bool:
    done = done_t_max(run_dir)
    return done is not None and done >= t_max


def copy_record(run_dir: str | Path, dest: str | Path) -> Path:
    """Copy a run's record files into `dest` (created), each replaced atomically, done.json last."""
    run_dir, dest = Path(run_dir), Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    for name in RECORD_FILES:
        src = run_dir / name
        if not src.is_file():
            continue
        tmp = dest / f".{name}.tmp"
        shutil.copyfile(src, tmp)
        os.replace(tmp, dest / name)
    return dest


@dataclass
class RunData:
    scenario: str
    method: str
    seed: int
    run_dir: Path
    t_max: int
    steps: np.ndarray
    metrics: dict[str, np.ndarray]
    finished: bool
    sight_log: list[dict] = field(default_factory=list)
    """sight.jsonl: per log interval, the episodes at each range (`ranges`, or per group `groups`),
    `mean_range`, `mean_area` and `episodes`, against `step` (the interval's end)."""
    sight_set: tuple[float, ...] = ()
    """The run's configured ranges (config.yaml `sight.ranges`): its d is the largest."""
    scenario_ref: str = ""
    """The scenario as the run's config names it (a name or a YAML path)."""
    trainer_ref: str = ""
    """The trainer the run's config names."""

    @property
    def last_step(self) -> int:
        return int(self.steps[-1]) if self.steps.size else 0

    def range_counts(self, group: str | None = None) -> tuple[np.ndarray, dict[float, np.ndarray]]:
        """(interval steps, range -> episodes at that range per interval), for the shared range or,
        with `group`, one unit type's range under per-type DSR."""
        rows = [r for r in self.sight_log if (group is None and "ranges" in r)
                or (group is not None and group in r.get("groups", {}))]
        steps = np.array([r["step"] for r in rows], dtype=np.int64)
        counts = [r["ranges"] if group is None else r["groups"][group] for r in rows]
        values = sorted({float(k) for c in counts for k in c})
        return steps, {v: np.array([c.get(f"{v:g}", 0) for c in counts], dtype=np.int64) for v in values}

    @property
    def sight_groups(self) -> list[str]:
        """The unit-type groups of per-type DSR, in the order first logged (empty: one shared range)."""
        return list(dict.fromkeys(g for r in self.sight_log for g in r.get("groups", {})))

    @property
    def varied_range(self) -> bool:
        """Whether the run played more than one range (or per-type ranges)."""
        return bool(self.sight_groups) or len(self.range_counts()[1]) > 1

    def late_mean(self, key: str = "mean_range") -> float:
        """The mean over training episodes in the second half of training of `mean_range` (or
        `mean_area`), from the log intervals that end there, weighted by their episodes."""
        rows = [r for r in self.sight_log if r.get("episodes")]
        if not rows:
            return float("nan")
        end = max(r["step"] for r in rows)
        late = [r for r in rows if r["step"] >= end / 2]
        weights = np.array([r["episodes"] for r in late], dtype=np.float64)
        return float(np.dot(weights, [r[key] for r in late]) / weights.sum())


def load_run(run_dir: str | Path, scenario: str, method: str, seed: int) -> RunData:
    """A run from its record files alone."""
    run_dir = Path(run_dir)
    lines = read_jsonl(run_dir / METRICS_FILE)
    steps = np.array([r["step"] for r in lines], dtype=np.int64)
    keys = sorted({k for r in lines for k, v in r.items() if k.startswith("test/") and isinstance(v, (int, float))})
    metrics = {k: np.array([r.get(k, np.nan) for r in lines], dtype=np.float64) for k in keys}
    t_max, sight_set, scenario_ref, trainer_ref = 0, (), "", ""
    if (run_dir / CONFIG_FILE).is_file():
        cfg = load_yaml(run_dir / CONFIG_FILE)
        t_max = int(cfg.get("t_max", 0))
        sight = cfg.get("sight")
        if isinstance(sight, dict) and isinstance(sight.get("ranges"), list):
            sight_set = tuple(float(v) for v in sight["ranges"])
        scenario_ref, trainer_ref = str(cfg.get("scenario", "")), str(cfg.get("trainer", ""))
    finished = is_finished(run_dir, t_max) or (steps.size > 0 and steps[-1] >= t_max > 0)
    return RunData(scenario, method, seed, run_dir, t_max, steps, metrics, bool(finished),
                   sight_log=read_jsonl(run_dir / SIGHT_FILE), sight_set=sight_set, scenario_ref=scenario_ref,
                   trainer_ref=trainer_ref)


def discover(root: str | Path, exclude: Path | None = None) -> list[RunData]:
    """Every run under `root` laid out as <scenario>/<method...>/seed<k>/ (a folder with config.yaml),
    whether a full run folder or a record alone; none under `exclude` when it is a folder inside root
    (a report folder there), but all of them when it holds root (a study's report beside its runs/)."""
    root = Path(root)
    skip = Path(exclude).resolve() if exclude is not None else None
    if skip is not None and root.resolve() not in skip.parents:
        skip = None
    runs = []
    for cfg in sorted(root.glob(f"**/{CONFIG_FILE}")):
        run_dir = cfg.parent
        if skip is not None and skip in run_dir.resolve().parents:
            continue
        rel = run_dir.relative_to(root).parts
        if len(rel) < 3 or not rel[-1].startswith("seed") or not rel[-1][4:].isdigit():
            continue
        runs.append(load_run(run_dir, rel[0], "/".join(rel[1:-1]), int(rel[-1][4:])))
    return runs
