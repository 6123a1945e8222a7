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
from typing import Any, Iterable, Sequence

from smaclite_dsr.experiments.experiment_file import Experiment, Group, method_name
from smaclite_dsr.experiments.methods import parse_method
from smaclite_dsr.experiments.runs import RunSpec, spec_config
from smaclite_dsr.output_paths import shown
from smaclite_dsr.scenario import scenario_label
from smaclite_dsr.train.config import resolve_config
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
            cfg = spec_config(RunSpec(scenario, method, 0, t_max, tuple(sorted({**base, **sets}.items()))))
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
    merged = tuple(sorted({**base, **{k: v for k, v in sets.items() if k != "t_max"}}.items()))
    if check and (scale != 1.0 or "t_max" in sets):  # what the scale or --set t_max made, checked as run
        try:
            spec_config(RunSpec(scenario, method, 0, t_max, merged))
        except (ConfigError, ValueError) as exc:
            how = f"--scale {scale:g}" if scale != 1.0 else "--set t_max"
            raise ConfigError(f"{g.where} ({g.name}): {scenario} {method} with {how}: {exc}") from None
    return int(t_max), merged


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
    without wildcards matches names containing it ('lbf-10x10-4p-2f-coop/'). No pattern: every run; an empty
    pattern, or one that matches no run, is a ConfigError (a typo would otherwise run nothing, or everything)."""
    patterns = list(patterns)
    for p in patterns:
        if not p.strip():
            raise ConfigError(f"--only {p!r}: an empty pattern (give indices, a group's name or a glob, e.g. "
                              f"--only '*/seed0')")
        if not any(_matches(r, p.strip()) for r in runs):
            groups = ", ".join(dict.fromkeys(r.group for r in runs))
            raise ConfigError(f"--only {shown(p)}: matches no run of the grid ({len(runs)} runs, indices 0-"
                              f"{len(runs) - 1}; groups: {groups})")
    patterns = [p.strip() for p in patterns]
    if not patterns:
        return list(runs)
    return [r for r in runs if any(_matches(r, p) for p in patterns)]


def _matches(r: PlannedRun, p: str) -> bool:
    if _RANGE.match(p):
        return any(_in_range(r.index, part) for part in p.split(","))
    if p == r.group:
        return True
    if any(c in p for c in "*?["):
        return fnmatch.fnmatchcase(r.name, p)
    return p in r.name


def _in_range(index: int, part: str) -> bool:
    lo, _, hi = part.partition("-")
    return int(lo) <= index <= int(hi or lo)
