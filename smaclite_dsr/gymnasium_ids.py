"""Gymnasium ids that carry the setting in their name, as the paper names its rows, so that gymma's
`env_args.key` is all an EPyMARL user sets (sacred rejects other env_args without `--force`):

    smaclite_dsr/8m_vs_9m-21s-v0                 8m_vs_9m at the fixed sight range d = 21
    smaclite_dsr/lbf-10x10-4p-4f-coop-10s-v0     LBF at d = 10
    smaclite_dsr/8m_vs_9m-dsr21-v0               8m_vs_9m whose env chooses each episode's d itself:
                                                 DSR's SW-UCB over the paper's set {3, 6, ..., 21}

Which d get ids: the paper's set for the scenario's kind (section 4.1), up to what the env can serve:
combat and dynamic-team maps 3, 6, ..., 21; LBF 2, 4, ..., 10 (up to the field's side: 8 on an 8x8
field); RWARE 1, ..., 5. A `-dsr<d>` id exists for every such d but the smallest, over the paper's
set ending at d. Every id registers its scenario's episode limit as `max_episode_steps`.

This module registers every id of the package, `smaclite_dsr/<scenario>-v0` and
`smaclite_dsr/scenario-v0` (any YAML file as a make-kwarg) included, by entry-point strings: it reads
the scenario files and imports neither the envs nor their simulators (numba, lbforaging, rware), so
`import smaclite_dsr` (which calls it) stays light, and gymnasium imports an env's module at its first
`make`. It sits with the sight controllers (it reads the paper's sets from `sight.spec`).
"""
from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import gymnasium
import numpy as np

from smaclite_dsr.scenario import known_scenarios, scenario_path
from smaclite_dsr.sight.spec import PAPER_LARGEST, paper_set
from smaclite_dsr.validate import load_yaml

ID_PREFIX = "smaclite_dsr/"
ANY_SCENARIO_ID = f"{ID_PREFIX}scenario-v0"
FIXED_ENTRY = "smaclite_dsr.envs.gymnasium_env:GymnasiumEnv"
CHOOSING_ENTRY = "smaclite_dsr.adapters.sight_choosing_env:SightChoosingEnv"
"""The ids' entry points (`tests/test_gymnasium.py` checks that they name the classes)."""


class ScenarioFacts(NamedTuple):
    kind: str
    episode_limit: int
    field_side: int | None
    """LBF: the larger side of the field (the env's largest sight range); None for other kinds."""


@lru_cache(maxsize=None)
def shipped_scenarios() -> dict[str, ScenarioFacts]:
    """What registering an id needs of each shipped scenario, read from its file without building it
    (a few milliseconds each, at import; `tests/test_gymnasium.py` checks them against the loaded records)."""
    facts = {}
    for name in known_scenarios():
        data = load_yaml(scenario_path(name))
        side = data.get("field_size")
        facts[name] = ScenarioFacts(data.get("kind", "combat"), int(data["episode_limit"]),
                                    None if side is None else int(np.max(side)))
    return facts


def register_id(env_id: str, entry_point: str, kwargs: dict, max_episode_steps: int | None) -> None:
    """Register an id; one with a time limit also tells its env that limit (`registered_limit`), so that an
    `episode_limit` make-kwarg above it, which gymnasium's TimeLimit would cut short, is refused."""
    if max_episode_steps is not None:
        kwargs = {**kwargs, "registered_limit": max_episode_steps}
    if env_id not in gymnasium.registry:
        gymnasium.register(id=env_id, entry_point=entry_point, kwargs=kwargs, max_episode_steps=max_episode_steps,
                           disable_env_checker=False)


def register_envs() -> None:
    """Register `smaclite_dsr/<scenario>-v0` for every shipped scenario (its episode limit as
    `max_episode_steps`) and `smaclite_dsr/scenario-v0` (any YAML file: no registered limit)."""
    for name, facts in shipped_scenarios().items():
        register_id(f"{ID_PREFIX}{name}-v0", FIXED_ENTRY, {"scenario": name}, facts.episode_limit)
    register_id(ANY_SCENARIO_ID, FIXED_ENTRY, {}, None)


def register_ids() -> None:
    """Register `<scenario>-<d>s-v0` and `<scenario>-dsr<d>-v0` for every shipped scenario."""
    for name, facts in shipped_scenarios().items():
        largest = PAPER_LARGEST[facts.kind] if facts.field_side is None else min(PAPER_LARGEST[facts.kind],
                                                                                 facts.field_side)
        grid = paper_set(facts.kind, largest)
        for d in grid:
            register_id(f"{ID_PREFIX}{name}-{d:g}s-v0", FIXED_ENTRY, {"scenario": name, "sight_range": d},
                        facts.episode_limit)
        for d in grid[1:]:
            register_id(f"{ID_PREFIX}{name}-dsr{d:g}-v0", CHOOSING_ENTRY,
                     {"scenario": name, "ranges": list(paper_set(facts.kind, d))}, facts.episode_limit)
