"""The observation function Z(s, n, d), the state and the action masks of combat maps, in SMAC's
layouts, for all agents of all envs in one numba pass each. `sight` is (E, A): one range per agent.

Observation of an agent (SMAC's `get_obs_agent`): move features, then one row per enemy, one row per
other ally (ids in order, own id skipped), then its own features. A unit is visible when alive and at
distance < its own d; distances and offsets are divided by 9 (SMAC's sight range) whatever d is, so the
layout and scale never depend on d. Rows of hidden units, and the whole observation of a dead agent,
are zero. Feature names come from `FeatureLayout`; the kernels write them in that order.

Every kernel takes the world's `BattleState`, the unit types' `TypeArrays` and the env's `MapConstants`
as three struct arguments.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from smaclite_dsr.sim.kernel import kernel
from smaclite_dsr.sim.unit_types import C_COOLDOWN_NORM, C_HEAL, C_HP, C_SHIELD

OBS_DISTANCE_SCALE = 9.0
"""SMAC divides distances and offsets by its sight range 9; we keep 9 for every d."""
SHOOT_RANGE = 6.0
"""An enemy (or, for a healer, an ally) is targetable within 6 of the agent's centre (SMAC)."""
MOVE_CHECK = 1.0
"""A move is available when the point MOVE_CHECK ahead is inside the playable area (SMAC: move_amount/2)."""
N_FIXED_ACTIONS = 6
"""0 no-op (dead agents only), 1 stop, 2-5 move north, south, east, west; targets start at 6."""


class MapConstants(NamedTuple):
    """What the observation, state, mask and order kernels read besides the world and the unit types,
    fixed for an env's life: the slot counts, the feature switches and the map's geometry."""

    n_agents: int
    n_enemies: int
    n_actions: int
    onehot: np.ndarray
    """(n_types,) int64: a type's bit in the scenario's unit-type one-hot, -1 when it has none."""
    n_bits: int
    """Length of the unit-type one-hot (0 when the scenario lists no unit types)."""
    ally_shields: int
    enemy_shields: int
    shields: int
    """The entity view's shield feature: any side has shields."""
    playable: np.ndarray
    """(x0, y0, x1, y1) float64."""
    centre: np.ndarray
    """(2,) float64: the map's centre, the origin of the state's positions."""
    extent: np.ndarray
    """(2,) float64: the playable area's size, the scale of the state's positions."""


@dataclass(frozen=True)
class FeatureLayout:
    """Names (and so sizes) of every feature of observation and state."""

    type_names: tuple[str, ...]
    ally_shields: bool
    enemy_shields: bool
    n_agents: int
    n_enemies: int
    n_actions: int

    def _types(self) -> list[str]:
        return [f"type_{t}" for t in self.type_names]

    @property
    def move(self) -> list[str]:
        return ["move_north", "move_south", "move_east", "move_west"]

    @property
    def enemy(self) -> list[str]:
        return (["attackable", "distance", "rel_x", "rel_y", "health"] + ["shield"] * self.enemy_shields
                + self._types())

    @property
    def ally(self) -> list[str]:
        return ["visible", "distance", "rel_x", "rel_y", "health"] + ["shield"] * self.ally_shields + self._types()

    @property
    def own(self) -> list[str]:
        return ["health"] + ["shield"] * self.ally_shields + self._types()

    @property
    def obs_dim(self) -> int:
        return (len(self.move) + self.n_enemies * len(self.enemy) + (self.n_agents - 1) * len(self.ally)
                + len(self.own))

    def obs_names(self) -> list[str]:
        names = list(self.move)
        names += [f"enemy_{j}_{n}" for j in range(self.n_enemies) for n in self.enemy]
        names += [f"ally_{j}_{n}" for j in range(self.n_agents - 1) for n in self.ally]
        names += [f"own_{n}" for n in self.own]
        return names

    @property
    def state_ally(self) -> list[str]:
        return ["health", "cooldown", "rel_x", "rel_y"] + ["shield"] * self.ally_shields + self._types()

    @property
    def state_enemy(self) -> list[str]:
        return ["health", "rel_x", "rel_y"] + ["shield"] * self.enemy_shields + self._types()

    @property
    def global_state_dim(self) -> int:
        return (self.n_agents * len(self.state_ally) + self.n_enemies * len(self.state_enemy)
                + self.n_agents * self.n_actions)


@kernel
def compute_avail(s, types, m, sight, attack_requires_sight, out):
    """(E, A, n_actions) int8 masks: dead -> no-op only; alive -> stop, moves inside the playable area,
    attacks on live enemies within SHOOT_RANGE (healers: heals on live non-healer allies)."""
    pos, alive, type_id, stats, playable = s.pos, s.alive, s.type_id, types.stats, m.playable
    n_agents, n_enemies = m.n_agents, m.n_enemies
    n_envs = pos.shape[0]
    out[:] = 0
    x0, y0, x1, y1 = playable[0], playable[1], playable[2], playable[3]
    for e in range(n_envs):
        for a in range(n_agents):
            if not alive[e, a]:
                out[e, a, 0] = 1
                continue
            out[e, a, 1] = 1
            px, py = pos[e, a, 0], pos[e, a, 1]
            out[e, a, 2] = 1 if py + MOVE_CHECK < y1 else 0
            out[e, a, 3] = 1 if py - MOVE_CHECK > y0 else 0
            out[e, a, 4] = 1 if px + MOVE_CHECK < x1 else 0
            out[e, a, 5] = 1 if px - MOVE_CHECK > x0 else 0
            reach = SHOOT_RANGE
            if attack_requires_sight and sight[e, a] < reach:
                reach = sight[e, a] - 1e-9
            if stats[type_id[e, a], C_HEAL] > 0:  # a healer
                for j in range(n_agents):
                    if j == a or not alive[e, j] or stats[type_id[e, j], C_HEAL] > 0:
                        continue
                    dx, dy = pos[e, j, 0] - px, pos[e, j, 1] - py
                    if dx * dx + dy * dy <= reach * reach:
                        out[e, a, N_FIXED_ACTIONS + j] = 1
            else:
                for j in range(n_enemies):
                    u = n_agents + j
                    if not alive[e, u]:
                        continue
                    dx, dy = pos[e, u, 0] - px, pos[e, u, 1] - py
                    if dx * dx + dy * dy <= reach * reach:
                        out[e, a, N_FIXED_ACTIONS + j] = 1


@kernel
def compute_obs(s, types, m, avail, sight, out):
    """Z(s, n, d) for every agent of every env into `out` (E, A, obs_dim) float32."""
    pos, alive, type_id, hp, shield = s.pos, s.alive, s.type_id, s.hp, s.shield
    hp_max, shield_max, onehot, n_bits = types.stats[:, C_HP], types.stats[:, C_SHIELD], m.onehot, m.n_bits
    ally_shields, enemy_shields, n_agents, n_enemies = m.ally_shields, m.enemy_shields, m.n_agents, m.n_enemies
    n_envs = pos.shape[0]
    fe = 5 + enemy_shields + n_bits
    fa = 5 + ally_shields + n_bits
    enemy_at = 4
    ally_at = enemy_at + n_enemies * fe
    own_at = ally_at + (n_agents - 1) * fa
    out[:] = 0.0
    for e in range(n_envs):
        for a in range(n_agents):
            if not alive[e, a]:
                continue
            d2 = sight[e, a] * sight[e, a]
            px, py = pos[e, a, 0], pos[e, a, 1]
            for k in range(4):
                out[e, a, k] = avail[e, a, 2 + k]
            for j in range(n_enemies):
                u = n_agents + j
                if not alive[e, u]:
                    continue
                dx, dy = pos[e, u, 0] - px, pos[e, u, 1] - py
                r2 = dx * dx + dy * dy
                if r2 >= d2:
                    continue
                o = enemy_at + j * fe
                t = type_id[e, u]
                out[e, a, o] = avail[e, a, N_FIXED_ACTIONS + j]
                out[e, a, o + 1] = np.sqrt(r2) / OBS_DISTANCE_SCALE
                out[e, a, o + 2] = dx / OBS_DISTANCE_SCALE
                out[e, a, o + 3] = dy / OBS_DISTANCE_SCALE
                out[e, a, o + 4] = hp[e, u] / hp_max[t]
                k = o + 5
                if enemy_shields:
                    out[e, a, k] = shield[e, u] / shield_max[t] if shield_max[t] > 0 else 0.0
                    k += 1
                if n_bits and onehot[t] >= 0:
                    out[e, a, k + onehot[t]] = 1.0
            for j in range(n_agents):
                if j == a or not alive[e, j]:
                    continue
                dx, dy = pos[e, j, 0] - px, pos[e, j, 1] - py
                r2 = dx * dx + dy * dy
                if r2 >= d2:
                    continue
                o = ally_at + (j - (j > a)) * fa
                t = type_id[e, j]
                out[e, a, o] = 1.0
                out[e, a, o + 1] = np.sqrt(r2) / OBS_DISTANCE_SCALE
                out[e, a, o + 2] = dx / OBS_DISTANCE_SCALE
                out[e, a, o + 3] = dy / OBS_DISTANCE_SCALE
                out[e, a, o + 4] = hp[e, j] / hp_max[t]
                k = o + 5
                if ally_shields:
                    out[e, a, k] = shield[e, j] / shield_max[t] if shield_max[t] > 0 else 0.0
                    k += 1
                if n_bits and onehot[t] >= 0:
                    out[e, a, k + onehot[t]] = 1.0
            t = type_id[e, a]
            out[e, a, own_at] = hp[e, a] / hp_max[t]
            k = own_at + 1
            if ally_shields:
                out[e, a, k] = shield[e, a] / shield_max[t] if shield_max[t] > 0 else 0.0
                k += 1
            if n_bits and onehot[t] >= 0:
                out[e, a, k + onehot[t]] = 1.0


@kernel
def compute_global_state(s, types, m, last_action, out):
    """SMAC's global state: ally rows, enemy rows, last actions one-hot; dead units are zero rows."""
    pos, alive, type_id, hp, shield, cooldown, energy = s.pos, s.alive, s.type_id, s.hp, s.shield, s.cooldown, s.energy
    stats = types.stats
    hp_max, shield_max, cd_norm = stats[:, C_HP], stats[:, C_SHIELD], stats[:, C_COOLDOWN_NORM]
    onehot, n_bits, ally_shields, enemy_shields = m.onehot, m.n_bits, m.ally_shields, m.enemy_shields
    centre, extent, n_agents, n_enemies, n_actions = m.centre, m.extent, m.n_agents, m.n_enemies, m.n_actions
    n_envs = pos.shape[0]
    fa = 4 + ally_shields + n_bits
    fe = 3 + enemy_shields + n_bits
    enemy_at = n_agents * fa
    act_at = enemy_at + n_enemies * fe
    out[:] = 0.0
    for e in range(n_envs):
        for a in range(n_agents):
            if last_action[e, a] >= 0:
                out[e, act_at + a * n_actions + last_action[e, a]] = 1.0
            if not alive[e, a]:
                continue
            t = type_id[e, a]
            o = a * fa
            out[e, o] = hp[e, a] / hp_max[t]
            out[e, o + 1] = (energy[e, a] if stats[t, C_HEAL] > 0 else cooldown[e, a]) / cd_norm[t]
            out[e, o + 2] = (pos[e, a, 0] - centre[0]) / extent[0]
            out[e, o + 3] = (pos[e, a, 1] - centre[1]) / extent[1]
            k = o + 4
            if ally_shields:
                out[e, k] = shield[e, a] / shield_max[t] if shield_max[t] > 0 else 0.0
                k += 1
            if n_bits and onehot[t] >= 0:
                out[e, k + onehot[t]] = 1.0
        for j in range(n_enemies):
            u = n_agents + j
            if not alive[e, u]:
                continue
            t = type_id[e, u]
            o = enemy_at + j * fe
            out[e, o] = hp[e, u] / hp_max[t]
            out[e, o + 1] = (pos[e, u, 0] - centre[0]) / extent[0]
            out[e, o + 2] = (pos[e, u, 1] - centre[1]) / extent[1]
            k = o + 3
            if enemy_shields:
                out[e, k] = shield[e, u] / shield_max[t] if shield_max[t] > 0 else 0.0
                k += 1
            if n_bits and onehot[t] >= 0:
                out[e, k + onehot[t]] = 1.0
