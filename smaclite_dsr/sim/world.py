"""`BattleWorld`: the state of N battles as (envs, units) arrays, and the fixed pipeline of an env step.

An env step is `LOOPS_PER_STEP` game loops; each loop runs the rules (`combat.tick`: scripted orders,
desired velocities, volleys, heals, regeneration, deaths) and then the physics (`PhysicsWorld.step`).
Physics time never depends on the number of units or envs: dt and loops per step are fixed.
"""
from __future__ import annotations

import numpy as np

from smaclite_dsr.sim.clock import LOOP_SECONDS, LOOPS_PER_STEP
from smaclite_dsr.sim.combat import tick
from smaclite_dsr.sim.orders import Order
from smaclite_dsr.sim.physics import PhysicsWorld
from smaclite_dsr.sim.units import UnitTable

__all__ = ["BattleWorld", "Order"]


class BattleWorld:
    """N envs of `n_units` unit slots each; `team[u]` is 0 for the controlled side, 1 for the scripted.

    Every unit attribute is an (n_envs, n_units) array (positions (n_envs, n_units, 2)); slots that an
    episode does not use are dead from its start (dynamic teams pad to the largest team).
    """

    def __init__(self, n_envs: int, team: np.ndarray, table: UnitTable,
                 playable: tuple[float, float, float, float], scripted_team: int = 1):
        n_units = len(team)
        self.n_envs, self.n_units = n_envs, n_units
        self.table = table
        self.stats = table.stats_matrix()
        self.bonus = np.ascontiguousarray(table.bonus)
        self.scripted_team = scripted_team
        self.playable = playable
        shape = (n_envs, n_units)
        self.team = np.broadcast_to(np.asarray(team, dtype=np.int64), shape).copy()
        self.type_id = np.zeros(shape, dtype=np.int64)
        self.pos = np.zeros(shape + (2,))
        self.vel = np.zeros(shape + (2,))
        self.cmd_vel = np.zeros(shape + (2,))
        self.alive = np.zeros(shape, dtype=np.bool_)
        self.hp = np.zeros(shape)
        self.shield = np.zeros(shape)
        self.energy = np.zeros(shape)
        self.cooldown = np.zeros(shape)
        self.shield_delay = np.zeros(shape)
        self.heal_active = np.zeros(shape, dtype=np.bool_)
        self.order = np.zeros(shape, dtype=np.int64)
        self.target = np.full(shape, -1, dtype=np.int64)
        self.goal = np.zeros(shape + (2,))
        self.last_attacker = np.full(shape, -1, dtype=np.int64)
        self.killed = np.zeros(shape, dtype=np.bool_)
        self.attack_point = np.zeros((n_envs, 2))
        self.loops = np.zeros(n_envs, dtype=np.int64)
        self.physics = PhysicsWorld(n_envs, n_units, playable)

    def reset_envs(self, env_ids: np.ndarray, type_id: np.ndarray, pos: np.ndarray, present: np.ndarray,
                   attack_point: np.ndarray) -> None:
        """Start battles in `env_ids`: units of type `type_id` at `pos`, full health, idle."""
        ids = np.asarray(env_ids, dtype=np.int64)
        t = self.table
        self.type_id[ids] = type_id
        self.pos[ids] = pos
        self.vel[ids] = 0.0
        self.cmd_vel[ids] = 0.0
        self.alive[ids] = present
        self.hp[ids] = np.where(present, t.hp[type_id], 0.0)
        self.shield[ids] = np.where(present, t.shield[type_id], 0.0)
        self.energy[ids] = np.where(present, t.start_energy[type_id], 0.0)
        self.cooldown[ids] = 0.0
        self.shield_delay[ids] = 0.0
        self.heal_active[ids] = False
        self.order[ids] = Order.STOP
        self.target[ids] = -1
        self.goal[ids] = pos
        self.last_attacker[ids] = -1
        self.killed[ids] = False
        self.attack_point[ids] = attack_point
        self.loops[ids] = 0
        self.physics.place(ids, pos, t.radius[type_id], t.air[type_id], present, self.pos)

    def step(self, n_loops: int = LOOPS_PER_STEP) -> None:
        """Advance every env by `n_loops` game loops."""
        for _ in range(n_loops):
            n_killed = tick(self.pos, self.vel, self.alive, self.team, self.type_id, self.hp, self.shield,
                            self.energy, self.cooldown, self.shield_delay, self.heal_active, self.order,
                            self.target, self.goal, self.last_attacker, self.cmd_vel, self.killed, self.stats,
                            self.bonus, self.attack_point, self.scripted_team)
            if n_killed:
                for e, u in np.argwhere(self.killed):
                    self.physics.kill(int(e), int(u))
                self.killed[:] = False
            self.physics.step(self.vel, LOOP_SECONDS, self.pos, self.vel)
        self.loops += n_loops
