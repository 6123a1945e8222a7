"""Experiment files: reading and checking one, with the scenario and trainer files alone (no torch, no
simulator), so a mistake in a file is answered before a sweep loads either (`experiments.sweep`
expands the file into its runs).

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
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

from smaclite_dsr.experiments.methods import parse_method
from smaclite_dsr.output_paths import name_problem
from smaclite_dsr.paths import trainer_path
from smaclite_dsr.scenario import load_scenario
from smaclite_dsr.train.config import MAX_T_MAX, parse_set
from smaclite_dsr.validate import ConfigError, Fields, load_yaml

MAX_RUNS = 10_000
"""The most runs a sweep's grid may hold (and so the most seeds of a group): more than any study trains,
and what `sweep --list` prints in a second or two."""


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

    def with_seeds(self, n: int) -> Experiment:
        """Every group with seeds 0..n-1 instead of the file's (`sweep --seeds`)."""
        check_seed_count(n, "--seeds")
        cells = sum(len(g.scenarios) * len(g.trainers) * len(g.variants) for g in self.groups)
        if cells * n > MAX_RUNS:
            raise ConfigError(f"--seeds {n}: {cells} cells x {n:,} seeds is {cells * n:,} runs, over the bound of "
                              f"{MAX_RUNS:,} runs in a sweep")
        return dataclasses.replace(self, groups=tuple(dataclasses.replace(g, seeds=tuple(range(n)))
                                                      for g in self.groups))


def method_name(trainer: str, variant: str) -> str:
    return trainer if variant in ("", "default") else f"{trainer}+{variant}"


def check_seed_count(n: int, where: str) -> None:
    """A number of seeds (`--seeds N`): 1..MAX_RUNS, refused before any range is made of it."""
    if not 1 <= n <= MAX_RUNS:
        raise ConfigError(f"{where}: expected a number of seeds in 1..{MAX_RUNS:,} (the runs a sweep may hold), "
                          f"got {n:,}")


def _seeds(f: Fields, name: str, default: Any) -> tuple[int, ...]:
    value = f.raw(name, default)
    if isinstance(value, int) and not isinstance(value, bool):
        f.check(1 <= value <= MAX_RUNS, name, f"a number of seeds in 1..{MAX_RUNS:,} (the runs a sweep may hold) "
                                             "or a list of seeds", value)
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
    f.check(name_problem(name) is None, "name", f"one folder name (runs go to runs/<name>; this is "
                                                f"{name_problem(name)})", name)
    description = f.str("description", "")
    seeds = _seeds(f, "seeds", 5)
    common = _overrides(f, "overrides")
    t_max_all = f.raw("t_max", None)
    if t_max_all is not None:
        f.int("t_max", min=1, max=MAX_T_MAX)
    groups = []
    for i, g in enumerate(f.items("groups")):
        gname = g.str("name", f"group{i}")
        scenarios = _names(g, "scenarios")
        trainers = _names(g, "trainers")
        variants = _names(g, "variants") if g.has("variants") else ("default",)
        g_seeds = _seeds(g, "seeds", list(seeds)) if g.has("seeds") else seeds
        t_max = g.raw("t_max", t_max_all)
        if t_max is not None:
            t_max = g.int("t_max", min=1, max=MAX_T_MAX) if g.has("t_max") else int(t_max_all)
        over = {**common, **_overrides(g, "overrides")}
        g.done()
        _check_names(g, scenarios, trainers, variants)
        groups.append(Group(gname, scenarios, trainers, variants, g_seeds, t_max, tuple(sorted(over.items())),
                            f"{source}: groups[{i}]"))
    f.done()
    runs = sum(len(g.scenarios) * len(g.trainers) * len(g.variants) * len(g.seeds) for g in groups)
    if runs > MAX_RUNS:
        raise ConfigError(f"{source}: field 'groups': the grid holds {runs:,} runs (scenarios x trainers x variants "
                          f"x seeds, summed over the groups), over the bound of {MAX_RUNS:,} runs in a sweep")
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
