"""A sweep: an experiment file (`experiments.experiment_file`) expanded deterministically into its runs,
each addressable by its index (STYLE.md, habit 11).

Runs are numbered in the order groups > scenarios > trainers > variants > seeds, and live in
OUT/<scenario>/<method>/seed<k>/ (what `compare` and `report` read). `--scale F` multiplies the
budget and, with it, every setting counted in env steps or episodes (SCALED_KEYS), so a shortened
sweep keeps the paper's shape (as many test points, exploration over the same share of training);
settings given on the command line (`--set`) are taken as they are, never scaled.
"""
from __future__ import annotations

import fnmatch
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Sequence

from smaclite_dsr.experiments.experiment_file import Experiment, Group, method_name
from smaclite_dsr.experiments.methods import parse_method
from smaclite_dsr.experiments.runner import build_config
from smaclite_dsr.experiments.runs import RunSpec
from smaclite_dsr.scenario import scenario_label
from smaclite_dsr.train.config import load_run_config, resolve_config
from smaclite_dsr.validate import ConfigError

SCALED_KEYS = ("test_interval", "log_interval", "epsilon_anneal_time", "sight.ucb_window")
"""Settings that `--scale` multiplies along with t_max (those counted in env steps or training episodes).
`save_interval` is not among them: a shortened run keeps the full run's checkpoint spacing (and so,
often, only its final checkpoint) rather than writing as many model files as the full run."""


@dataclass(frozen=True)
class PlannedRun:
    index: int
    group: str
    spec: RunSpec

    @property
    def name(self) -> str:
        return self.spec.name

    def plan_entry(self) -> dict[str, Any]:
        """The run as the plan file (`experiments.plans`) lists it."""
        return {"index": self.index, "name": self.name, "group": self.group,
                "scenario": scenario_label(self.spec.scenario), "method": self.spec.method, "seed": self.spec.seed,
                "t_max": self.spec.t_max}


# ----- expanding the grid ----------------------------------------------------------------------------
def expand(exp: Experiment, scale: float = 1.0, sets: dict[str, Any] | None = None,
           check: bool = True) -> list[PlannedRun]:
    """Every run of the experiment, in order, with the budget scaled and the command line's settings
    applied last; with `check`, each distinct configuration is resolved once (errors name the group)."""
    if not scale > 0:
        raise ConfigError(f"--scale must be a positive number, got {scale}")
    sets = dict(sets or {})
    runs: list[PlannedRun] = []
    seen: dict[str, str] = {}
    for g in exp.groups:
        for scenario in g.scenarios:
            for trainer in g.trainers:
                for variant in g.variants:
                    method = method_name(trainer, variant)
                    t_max, run_sets = _scaled(g, scenario, method, scale, sets, check)
                    for seed in g.seeds:
                        spec = RunSpec(scenario, method, seed, t_max, run_sets)
                        where = f"{g.where} ({g.name})"
                        if spec.name in seen:
                            raise ConfigError(f"{where}: run {spec.name} is also in {seen[spec.name]}; a run folder "
                                              "holds one run: give the groups different variants or scenarios")
                        seen[spec.name] = where
                        runs.append(PlannedRun(len(runs), g.name, spec))
    return runs


def _scaled(g: Group, scenario: str, method: str, scale: float, sets: dict[str, Any],
            check: bool) -> tuple[int, tuple[tuple[str, Any], ...]]:
    """The run's budget and settings: the group's overrides, scaled where counted in steps, then `sets`."""
    base = dict(g.overrides)
    try:
        t_max = g.t_max if g.t_max is not None else _trainer_t_max(scenario, method, base, sets)
        if check or scale != 1.0:
            cfg = build_config(RunSpec(scenario, method, 0, t_max, tuple(sorted({**base, **sets}.items()))))
    except (ConfigError, ValueError) as exc:
        raise ConfigError(f"{g.where} ({g.name}): {scenario} {method}: {exc}") from None
    if scale != 1.0:
        values = cfg.to_dict()
        for key in SCALED_KEYS:
            if key in sets:
                continue
            if key == "sight.ucb_window":
                if cfg.sight.mode != "dsr":
                    continue
                value = cfg.sight.ucb_window
            elif key in values:
                value = values[key]
            else:
                continue
            base[key] = max(1, int(round(value * scale)))
    if "t_max" in sets:
        t_max = int(sets["t_max"])
    elif scale != 1.0:
        t_max = max(1, int(round(t_max * scale)))
    merged = {**base, **{k: v for k, v in sets.items() if k != "t_max"}}
    return int(t_max), tuple(sorted(merged.items()))


def _trainer_t_max(scenario: str, method: str, base: dict, sets: dict) -> int:
    """The trainer file's t_max for the scenario's kind (after the overrides), when a group names none."""
    m = parse_method(method)
    over = {**m.sets, **base, **{k: v for k, v in sets.items() if k != "t_max"}}
    return resolve_config(scenario, m.trainer, over).t_max


# ----- choosing part of the grid ---------------------------------------------------------------------
_RANGE = re.compile(r"^\d+(-\d+)?(,\d+(-\d+)?)*$")


def select(runs: Sequence[PlannedRun], patterns: Iterable[str]) -> list[PlannedRun]:
    """The runs matching any pattern: indices and ranges ('0-9,12'), a group's name ('flagship'), or
    globs on the run name '<scenario>/<method>/seed<k>' ('8m_vs_9m/*', '*+dsr/*', '*/seed0'); a pattern
    without wildcards matches names containing it ('lbf-10x10-4p-2f-coop/')."""
    patterns = [p.strip() for p in patterns if p and p.strip()]
    if not patterns:
        return list(runs)
    out = []
    for r in runs:
        for p in patterns:
            if _RANGE.match(p):
                if any(_in_range(r.index, part) for part in p.split(",")):
                    out.append(r)
                    break
            elif p == r.group:
                out.append(r)
                break
            elif any(c in p for c in "*?["):
                if fnmatch.fnmatchcase(r.name, p):
                    out.append(r)
                    break
            elif p in r.name:
                out.append(r)
                break
    return out


def _in_range(index: int, part: str) -> bool:
    lo, _, hi = part.partition("-")
    return int(lo) <= index <= int(hi or lo)


RESUMABLE = ("t_max", "torch_threads", "device")
"""Settings a continued run takes from the sweep that continues it (its budget; its threads and device,
from the resources its task is given), so no drift."""


def config_drift(spec: RunSpec, out: str | Path) -> list[str]:
    """Settings in which an existing run folder differs from what the sweep asks for (RESUMABLE aside):
    such a run is kept (skipped or continued) as it is, so say so."""
    run_dir = spec.run_dir(out)
    if not (run_dir / "config.yaml").is_file():
        return []
    try:
        old = load_run_config(run_dir).to_dict()
        new = build_config(spec).to_dict()
    except (ConfigError, ValueError):
        return []
    diffs = []
    for key in sorted(set(old) | set(new)):
        if key in RESUMABLE or old.get(key) == new.get(key):
            continue
        diffs.append(f"{key}: {old.get(key)!r} there, {new.get(key)!r} asked")
    return diffs
