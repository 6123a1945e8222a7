"""Who fights in an episode: a map's fixed groups, or a dynamic-team composition drawn per episode.

A roster knows the slot counts (allies first, then enemies), every unit type a slot may hold, and
draws the types, presence, spawn positions and the scripted side's attack point of new episodes into
preallocated arrays (nothing is allocated per episode beyond small per-env draws).
"""
from __future__ import annotations

import math

import numpy as np

from smaclite_dsr.envs.combat.rules import REWARD_DEATH, REWARD_WIN
from smaclite_dsr.scenario.combat_map import SPAWN_GAP, CombatScenario
from smaclite_dsr.scenario.dynamic import DynamicTeamScenario
from smaclite_dsr.sim.unit_types import UnitTable


def _max_reward(table: UnitTable, enemy_types: np.ndarray) -> float:
    """SMAC's max_reward: 10 per kill + 200 for the win + all enemies' hp and shields."""
    return (len(enemy_types) * REWARD_DEATH + REWARD_WIN
            + float((table.hp[enemy_types] + table.shield[enemy_types]).sum()))


class FixedRoster:
    """The map's unit groups, the same every episode; SC2's randomness is the spawn jitter."""

    def __init__(self, scenario: CombatScenario, table: UnitTable, n_envs: int):
        self.scenario = scenario
        self.n_agents, self.n_enemies = scenario.n_agents, scenario.n_enemies
        names = scenario.ally_names() + scenario.enemy_names()
        slot_types = np.array([table.index(n) for n in names], dtype=np.int64)
        self.ally_types = np.unique(slot_types[: self.n_agents])
        self.enemy_types = np.unique(slot_types[self.n_agents:])
        self.max_reward = _max_reward(table, slot_types[self.n_agents:])
        self.spawn = scenario.spawn_layout()
        r = table.radius[slot_types][:, None]
        self.lo = np.array(scenario.playable[:2]) + r
        self.hi = np.array(scenario.playable[2:]) - r
        self.types = np.ascontiguousarray(np.broadcast_to(slot_types, (n_envs, len(slot_types))))
        self.present = np.ones(self.types.shape, dtype=bool)
        self.attack_point = np.tile(np.array(scenario.attack_point, dtype=np.float64), (n_envs, 1))
        self.pos = np.zeros((n_envs,) + self.spawn.shape)

    def draw(self, rngs: list[np.random.Generator], env_ids: np.ndarray):
        k = len(env_ids)
        pos = self.pos[:k]
        pos[:] = self.spawn
        jitter = self.scenario.spawn_jitter
        if jitter > 0:
            for i, e in enumerate(env_ids):
                pos[i] += rngs[e].uniform(-jitter, jitter, size=self.spawn.shape)
            np.clip(pos, self.lo, self.hi, out=pos)
        return self.types[:k], self.present[:k], pos, self.attack_point[:k]


class DynamicRoster:
    """REFIL's dynamic teams: both sides get one composition, drawn uniformly over the split's
    compositions; units take random slots (REFIL's random tags); the two team centres sit
    `separation / 2` either side of the map centre along a random angle, units on a touching grid
    around them with a uniform jitter. The scripted side attack-moves to the allies' centre. With
    `enemy_handicap: k`, k of the scripted side's units, drawn at random, stay out (never one that is
    the side's last attacker)."""

    def __init__(self, scenario: DynamicTeamScenario, table: UnitTable, n_envs: int, split: str):
        self.scenario = scenario
        n = scenario.max_team
        self.n_agents = self.n_enemies = n
        comps = scenario.compositions(split)
        every = set(comps) | set(scenario.compositions("test" if split == "train" else "train"))
        ids = sorted({table.index(u) for c in every for u in c})
        self.ally_types = self.enemy_types = np.array(ids, dtype=np.int64)
        self.max_reward = max(_max_reward(table, np.array([table.index(u) for u in c])) for c in every)
        self.comp_types = np.zeros((len(comps), n), dtype=np.int64)
        self.comp_present = np.zeros((len(comps), n), dtype=bool)
        self.comp_offsets = np.zeros((len(comps), n, 2))
        for i, comp in enumerate(comps):
            m = len(comp)
            self.comp_types[i, :m] = [table.index(u) for u in comp]
            self.comp_types[i, m:] = self.comp_types[i, 0]
            self.comp_present[i, :m] = True
            side = math.ceil(math.sqrt(m))
            cell = 2 * max(table.radius[table.index(u)] for u in comp) + SPAWN_GAP
            rows = math.ceil(m / side)
            for j in range(m):
                r, c = divmod(j, side)
                self.comp_offsets[i, j] = ((c - (side - 1) / 2) * cell, ((rows - 1) / 2 - r) * cell)
        x0, y0, x1, y1 = scenario.playable
        self.centre = np.array([(x0 + x1) / 2, (y0 + y1) / 2])
        self.radius = table.radius
        self.healer = table.healer
        self.playable = scenario.playable
        self.types = np.zeros((n_envs, 2 * n), dtype=np.int64)
        self.present = np.zeros((n_envs, 2 * n), dtype=bool)
        self.pos = np.zeros((n_envs, 2 * n, 2))
        self.attack_point = np.zeros((n_envs, 2))

    def draw(self, rngs: list[np.random.Generator], env_ids: np.ndarray):
        n, s = self.n_agents, self.scenario
        k = len(env_ids)
        for i, e in enumerate(env_ids):
            rng = rngs[e]
            c = rng.integers(len(self.comp_types))
            angle = rng.uniform(0, 2 * np.pi)
            half = 0.5 * s.separation * np.array([np.cos(angle), np.sin(angle)])
            for side, centre in ((0, self.centre - half), (1, self.centre + half)):
                slots = rng.permutation(n)
                sl = slice(side * n, (side + 1) * n)
                self.types[i, sl][slots] = self.comp_types[c]
                self.present[i, sl][slots] = self.comp_present[c]
                jitter = rng.uniform(-s.jitter, s.jitter, size=(n, 2)) if s.jitter > 0 else 0.0
                self.pos[i, sl][slots] = centre + self.comp_offsets[c] + jitter
            self.attack_point[i] = self.centre - half
            if s.enemy_handicap:
                self._handicap(rng, i)
        r = self.radius[self.types[:k]]
        x0, y0, x1, y1 = self.playable
        self.pos[:k, :, 0] = np.clip(self.pos[:k, :, 0], x0 + r, x1 - r)
        self.pos[:k, :, 1] = np.clip(self.pos[:k, :, 1], y0 + r, y1 - r)
        return self.types[:k], self.present[:k], self.pos[:k], self.attack_point[:k]

    def _handicap(self, rng: np.random.Generator, i: int) -> None:
        """Take `enemy_handicap` random units out of row i's scripted side, keeping one attacker."""
        n = self.n_agents
        present = np.flatnonzero(self.present[i, n:])
        attackers = present[~self.healer[self.types[i, n + present]]]
        keep = rng.choice(attackers)
        out = rng.choice(present[present != keep], size=self.scenario.enemy_handicap, replace=False)
        self.present[i, n + out] = False
