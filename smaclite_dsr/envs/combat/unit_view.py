"""`UnitView`: the unit state a scripted policy reads, by name, for all units of all envs.

Scripted policies (`smaclite_dsr.envs.policies`) are privileged baselines, not agents: they read the
units themselves rather than an agent's observation, and they read them through this record, never
through flat observation offsets or the world's arrays, so a test can hand-build the state they see.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np


class UnitView(NamedTuple):
    """Unit state of N battles: (n_envs, n_units) arrays unless noted, the agents' units first (unit
    a < n_agents is agent a; unit n_agents + j is enemy j, the target of action 6 + j)."""

    n_agents: int
    pos: np.ndarray
    """(n_envs, n_units, 2) map coordinates."""
    alive: np.ndarray
    hp: np.ndarray
    shield: np.ndarray
    max_hp: np.ndarray
    max_shield: np.ndarray
    cooldown: np.ndarray
    """Game loops until the unit's weapon can fire again (0: ready)."""
    attack_range: np.ndarray
    """Weapon (or heal) range, edge to edge: a target is in reach within attack_range + both radii."""
    radius: np.ndarray
    healer: np.ndarray
    """Units that heal allies instead of attacking (medivacs: their actions 6 + j heal ally j)."""
    avail: np.ndarray
    """(n_envs, n_agents, n_actions) int8: the agents' available actions."""

    @property
    def health(self) -> np.ndarray:
        """hp + shield."""
        return self.hp + self.shield

    @classmethod
    def of_world(cls, world, n_agents: int, avail: np.ndarray) -> "UnitView":
        """A copy of the battle world's unit state (a `sim.world.BattleWorld`), with the agents' masks."""
        t, ty = world.table, world.type_id
        return cls(n_agents=n_agents, pos=world.pos.copy(), alive=world.alive.copy(), hp=world.hp.copy(),
                   shield=world.shield.copy(), max_hp=t.hp[ty], max_shield=t.shield[ty],
                   cooldown=world.cooldown.copy(), attack_range=t.range[ty], radius=t.radius[ty],
                   healer=t.healer[ty], avail=np.asarray(avail).copy())
