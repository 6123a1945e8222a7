"""Experiment files: a sweep is an explicit product, expanded deterministically, each run addressable by
its index (STYLE.md, habit 11).

An experiment file (YAML, `experiments/*.yaml`) is a list of groups; each group is the product

    scenarios x trainers x variants x seeds

where a variant is a method modifier (see `experiments.methods`: `sight=6`, `sight=6+dsr`,
`dsr=2,6,10`, `schedule=2,4,6,8,10`, `dsr+ucb_c=1`, ... or `default` for the scenario's own range),
so each run is the method `TRAINER+VARIANT` on a scenario with a seed:

    name: paper-table1
    description: QMIX with and without DSR (Table 1)
    seeds: 5                      # seeds 0..4, or a list [0, 3, 7]
    overrides: {}                 # settings (--set keys) of every run
    groups:
      - name: lbf
        scenarios: [lbf-10x10-4p-2f-coop, lbf-10x10-4p-2f]
        trainers: [qmix]
        variants: [sight=10, sight=10+dsr, sight=6, sight=6+dsr]
        t_max: 2050000            # optional: the trainer file's t_max for the scenario otherwise
        seeds: 3                  # optional: the file's seeds otherwise
        overrides: {test_interval: 50000}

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

from smaclite_dsr.experiments.methods import parse_method
from smaclite_dsr.experiments.runner import build_config
from smaclite_dsr.experiments.runs import RunSpec
from smaclite_dsr.paths import trainer_path
from smaclite_dsr.scenario import load_scenario, scenario_label
from smaclite_dsr.train.config import load_run_config, parse_set, resolve_config
from smaclite_dsr.validate import ConfigError, Fields, load_yaml

SCALED_KEYS = ("test_interval", "log_interval", "epsilon_anneal_time", "sight.ucb_window")
"""Settings that `--scale` multiplies along with t_max (those counted in env steps or training episodes).
`save_interval` is not among them: a shortened run keeps the full run's checkpoint spacing (and so,
often, only its final checkpoint) rather than writing as many model files as the full run."""


@dataclass(frozen=True)
class Group:
    name: str
    scenarios: tuple[str, ...]
    trainers: tuple[str, ...]
    variants: tuple[str, ...]
    seeds: tuple[int, ...]
    t_max: int | None
    overrides: tuple[tuple[str, Any], ...]
    where: str
    """Where the group is in its file, for errors: 'experiments/x.yaml: groups[1]'."""


@dataclass(frozen=True)
class Experiment:
    name: str
    description: str
    groups: tuple[Group, ...]
    source: str

    def plan_header(self, scale: float) -> dict[str, Any]:
        """What the plan file (`experiments.plans`) says of the sweep."""
        return {"experiment": self.name, "file": self.source, "description": self.description, "scale": scale}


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


def method_name(trainer: str, variant: str) -> str:
    return trainer if variant in ("", "default") else f"{trainer}+{variant}"


# ----- reading an experiment file --------------------------------------------------------------------
def _seeds(f: Fields, name: str, default: Any) -> tuple[int, ...]:
    value = f.raw(name, default)
    if isinstance(value, int) and not isinstance(value, bool):
        f.check(value >= 1, name, "a positive number of seeds or a list of seeds", value)
        return tuple(range(value))
    ok = isinstance(value, list) and value and all(isinstance(v, int) and not isinstance(v, bool) and v >= 0
                                                   for v in value) and len(set(value)) == len(value)
    f.check(bool(ok), name, "a positive number of seeds or a list of distinct seeds >= 0", value)
    return tuple(value)


def _overrides(f: Fields, name: str) -> dict[str, Any]:
    """A mapping of settings, with the keys of `--set` (dotted: `env_args.state`, `sight.ucb_c`)."""
    value = f.raw(name, {})
    if value is None:
        return {}
    f.check(isinstance(value, dict), name, "a mapping of settings (as --set KEY: VALUE)", value)
    for key in value:
        try:
            parse_set([f"{key}=0"])
        except ConfigError:
            f.fail(f"{name}.{key}", "no such setting (the keys of --set, dotted: env_args.state, sight.ucb_c; "
                                    "see smaclite-train SCENARIO TRAINER --help)")
    return dict(value)


def _names(f: Fields, name: str) -> tuple[str, ...]:
    value = f.raw(name)
    if isinstance(value, str):
        value = [value]
    ok = isinstance(value, list) and value and all(isinstance(v, (str, int, float)) and not isinstance(v, bool)
                                                   for v in value)
    f.check(bool(ok), name, "a non-empty list of names", value)
    out = tuple("" if v is None else str(v).strip() for v in value)
    dup = [v for v in out if out.count(v) > 1]
    f.check(not dup, name, f"distinct names ({dup[0]!r} is listed twice)" if dup else "", value)
    return out


def load_experiment(path: str | Path) -> Experiment:
    """Read and check an experiment file: every error names the file and the field."""
    path = Path(path)
    source = str(path)
    f = Fields(load_yaml(path), source)
    name = f.str("name", path.stem)
    description = f.str("description", "")
    seeds = _seeds(f, "seeds", 5)
    common = _overrides(f, "overrides")
    t_max_all = f.raw("t_max", None)
    if t_max_all is not None:
        f.int("t_max", min=1)
    groups = []
    for i, g in enumerate(f.items("groups")):
        gname = g.str("name", f"group{i}")
        scenarios = _names(g, "scenarios")
        trainers = _names(g, "trainers")
        variants = _names(g, "variants") if g.has("variants") else ("default",)
        g_seeds = _seeds(g, "seeds", list(seeds)) if g.has("seeds") else seeds
        t_max = g.raw("t_max", t_max_all)
        if t_max is not None:
            t_max = g.int("t_max", min=1) if g.has("t_max") else int(t_max_all)
        over = {**common, **_overrides(g, "overrides")}
        g.done()
        _check_names(g, scenarios, trainers, variants)
        groups.append(Group(gname, scenarios, trainers, variants, g_seeds, t_max, tuple(sorted(over.items())),
                            f"{source}: groups[{i}]"))
    f.done()
    names = [g.name for g in groups]
    dup = [n for n in names if names.count(n) > 1]
    if dup:
        raise ConfigError(f"{source}: field 'groups': group names must be distinct ({dup[0]!r} is used twice)")
    return Experiment(name, description, tuple(groups), source)


def _check_names(g: Fields, scenarios: Sequence[str], trainers: Sequence[str], variants: Sequence[str]) -> None:
    for i, s in enumerate(scenarios):
        try:
            load_scenario(s)
        except (ConfigError, FileNotFoundError, ValueError) as exc:
            g.fail(f"scenarios[{i}]", f"{exc}")
    for i, t in enumerate(trainers):
        try:
            trainer_path(t)
        except ConfigError as exc:
            g.fail(f"trainers[{i}]", f"{exc}")
    for i, v in enumerate(variants):
        try:
            parse_method(method_name("trainer", v))
        except ValueError as exc:
            g.fail(f"variants[{i}]", f"{str(exc).replace('trainer+', '', 1)}")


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


def config_drift(spec: RunSpec, out: str | Path) -> list[str]:
    """Settings in which an existing run folder differs from what the sweep asks for (t_max aside):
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
        if key == "t_max" or old.get(key) == new.get(key):
            continue
        diffs.append(f"{key}: {old.get(key)!r} there, {new.get(key)!r} asked")
    return diffs
