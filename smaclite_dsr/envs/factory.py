"""`make_env`, `make_vec_env` and `parallel_env`: one entry point for every kind of scenario.

Each environment kind registers a factory `(scenario, n_envs, sight_range, seed, autoreset, **options)`
and the names of its options; other keyword arguments override the scenario's fields.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from smaclite_dsr.envs.base import VecEnv, check_flag, check_n_envs, check_seed
from smaclite_dsr.envs.pettingzoo import PettingZooEnv
from smaclite_dsr.envs.single_env import SingleEnv
from smaclite_dsr.scenario import load_scenario


@dataclass(frozen=True)
class EnvKind:
    factory: Callable[..., VecEnv]
    options: tuple[str, ...]
    """Keyword arguments that configure the env rather than override the scenario."""


ENV_KINDS: dict[str, EnvKind] = {}


def register_env_kind(kind: str, factory: Callable[..., VecEnv], options: tuple[str, ...] = ()) -> None:
    ENV_KINDS[kind] = EnvKind(factory, options)


def _split(scenario: Any, kwargs: dict[str, Any]) -> tuple[Any, EnvKind, dict[str, Any]]:
    kind = scenario.kind if hasattr(scenario, "kind") else None  # a loaded scenario record names its kind
    if not isinstance(scenario, (str, Path)) and not (isinstance(kind, str) and kind in ENV_KINDS):
        raise ValueError(f"scenario must be a scenario name (see `smaclite-train scenarios`), a YAML path or a "
                         f"loaded scenario, got {scenario!r}")
    if isinstance(scenario, (str, Path)):
        probe = load_scenario(scenario)
        kind = ENV_KINDS[probe.kind]
        options = {k: v for k, v in kwargs.items() if k in kind.options}
        overrides = {k: v for k, v in kwargs.items() if k not in kind.options}
        scen = load_scenario(scenario, **overrides) if overrides else probe
        return scen, kind, options
    kind = ENV_KINDS[scenario.kind]
    unknown = sorted(set(kwargs) - set(kind.options))
    if unknown:
        raise TypeError(f"unknown option(s) {unknown} for a {scenario.kind} env; options: {list(kind.options)}")
    return scenario, kind, dict(kwargs)


def make_vec_env(scenario: str | Path | Any, n_envs: int, sight_range: Any = None, seed: int | None = None,
                 autoreset: bool = True, **kwargs: Any) -> VecEnv:
    """N envs of one scenario (a name from `scenarios/`, a YAML path, or a loaded scenario) in one process.

    `sight_range` is one d or one per env (default: the scenario's); `seed` makes the episodes
    reproducible; other keywords are env options (e.g. `state="global"`) or scenario field overrides
    (e.g. `episode_limit=50`)."""
    n_envs, seed, autoreset = check_n_envs(n_envs), check_seed(seed), check_flag(autoreset, "autoreset")
    scen, kind, options = _split(scenario, kwargs)
    d = scen.sight_range if sight_range is None else sight_range
    return kind.factory(scen, n_envs=n_envs, sight_range=d, seed=seed, autoreset=autoreset, **options)


def make_env(scenario: str | Path | Any, sight_range: Any = None, seed: int | None = None,
             **kwargs: Any) -> SingleEnv:
    """One env with SMAC's API: `reset() -> (obs, state)`, `step(actions) -> (reward, terminated, info)`."""
    return SingleEnv(make_vec_env(scenario, 1, sight_range=sight_range, seed=seed, autoreset=False, **kwargs))


def parallel_env(scenario: str | Path | Any, sight_range: Any = None, seed: int | None = None,
                 render_mode: str | None = None, **kwargs: Any):
    """A PettingZoo `ParallelEnv` over one env of the scenario."""
    return PettingZooEnv(make_env(scenario, sight_range=sight_range, seed=seed, **kwargs), render_mode=render_mode)
