"""Agent groups of per-type DSR: which group each agent is in, and the per-agent ranges of a choice.

A group is named by a unit type (every agent of that type, whatever its slot: dynamic teams draw
types per episode) or by `agent<i>` (slot i, which takes precedence over its type's group). Only the
public VecEnv interface is used: `unit_type_names`, `agent_type_ids()`, `set_agent_sight_ranges`.
"""
from __future__ import annotations

import re
from typing import Any, Sequence

import numpy as np

AGENT_GROUP = re.compile(r"agent(\d+)$")


class AgentGroups:
    def __init__(self, groups: Sequence[str], unit_type_names: Sequence[str], n_agents: int, where: str = "env"):
        self.groups = tuple(groups)
        names = tuple(unit_type_names)
        self.type_group = np.full(len(names), -1, dtype=np.int64)
        self.slot_group = np.full(n_agents, -1, dtype=np.int64)
        for g, name in enumerate(self.groups):
            m = AGENT_GROUP.match(name)
            if m and int(m.group(1)) < n_agents:
                self.slot_group[int(m.group(1))] = g
            elif name in names:
                self.type_group[names.index(name)] = g
            else:
                raise ValueError(f"per-type sight group {name!r}: {where} has no such unit type or agent; expected "
                                 f"one of the unit types ({', '.join(names)}) or agent0..agent{n_agents - 1}")
        self.unit_type_names = names

    def of(self, type_ids: np.ndarray) -> np.ndarray:
        """(k, n_agents) group index of each agent; -1 for an empty slot. Raises for an agent no group names."""
        g = np.where(type_ids >= 0, self.type_group[np.maximum(type_ids, 0)], -1)
        g = np.where(self.slot_group >= 0, self.slot_group, g)
        orphan = (g < 0) & (type_ids >= 0)
        if orphan.any():
            e, a = map(int, np.argwhere(orphan)[0])
            raise ValueError(f"agent {a} is a {self.unit_type_names[type_ids[e, a]]}, which no per-type sight group "
                             f"names (groups: {', '.join(self.groups)}); "
                             f"add {self.unit_type_names[type_ids[e, a]]}=D1,D2,.. or agent{a}=D1,D2,..")
        return g

    def agent_ranges(self, choices: np.ndarray, type_ids: np.ndarray, fill: float) -> np.ndarray:
        """(k, n_agents) ranges: row r's agents get `choices[r, group]`; empty slots get `fill`."""
        g = self.of(type_ids)
        picked = np.take_along_axis(choices, np.maximum(g, 0), axis=1)
        return np.where(g >= 0, picked, fill)

    def shares(self, type_ids: np.ndarray) -> np.ndarray:
        """Share of the (present) agents in each group, averaged over the rows."""
        g = self.of(type_ids)
        counts = np.stack([(g == k).sum(axis=1) for k in range(len(self.groups))], axis=1).astype(np.float64)
        return (counts / np.maximum(counts.sum(axis=1, keepdims=True), 1)).mean(axis=0)

    def apply(self, env: Any, choices: Sequence[Sequence[float]], env_ids: np.ndarray, fill: float) -> np.ndarray:
        """Set the agents of envs `env_ids` (whose episodes start now) to their groups' ranges."""
        ids = np.asarray(env_ids, dtype=np.int64)
        ranges = self.agent_ranges(np.asarray(choices, dtype=np.float64).reshape(len(ids), len(self.groups)),
                                   env.agent_type_ids()[ids], fill)
        env.set_agent_sight_ranges(ranges, ids)
        return ranges
