"""`BattleWorld`: the state of N battles as (envs, units) arrays, and the fixed pipeline of an env step.

An env step is `LOOPS_PER_STEP` game loops. Every loop runs the rules (scripted orders, desired
velocities, volleys, heals, regeneration, deaths); every `PHYSICS_LOOPS` loops the physics
(`PhysicsWorld.step`) moves the units over that span.
Physics time never depends on the number of units or envs: dt and loops per step are fixed.
"""
from __future__ import annotations

import numpy as np

from smaclite_dsr.sim.clock import LOOP_SECONDS, LOOPS_PER_STEP, PHYSICS_LOOPS
from smaclite_dsr.sim.combat import tick
from numba import njit

from smaclite_dsr.sim.orders import STOP, Order
from smaclite_dsr.sim.physics import PhysicsWorld
from smaclite_dsr.sim.units import C_HP, C_SHIELD, UnitTable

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
        self._playable = np.array(playable, dtype=np.float64)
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
        self._physics_used = False

    def fresh_physics(self) -> None:
        """New pymunk spaces, so that what follows cannot depend on what these envs played before.

        A space carries history that the unit arrays do not: cached contact arbiters with their
        accumulated impulses (the solver's warm start), the spatial index's tree (which orders the
        collision pairs) and the contact graph. Battles started after this equal a fresh env's
        exactly; a seeded reset calls it (`CombatVecEnv._seed`). A few milliseconds, once per seed.
        """
        if self._physics_used:
            self.physics = PhysicsWorld(self.n_envs, self.n_units, self.playable)
            self._physics_used = False

    def reset_envs(self, env_ids: np.ndarray, type_id: np.ndarray, pos: np.ndarray, present: np.ndarray,
                   attack_point: np.ndarray) -> None:
        """Start battles in `env_ids`: units of type `type_id` at `pos`, full health, idle."""
        ids = np.asarray(env_ids, dtype=np.int64)
        t = self.table
        reset_units(ids, type_id, pos, present, attack_point, self.stats, self.type_id, self.pos, self.vel,
                    self.cmd_vel, self.alive, self.hp, self.shield, self.energy, self.cooldown, self.shield_delay,
                    self.heal_active, self.order, self.target, self.goal, self.last_attacker, self.killed,
                    self.attack_point, t.start_energy)
        self.loops[ids] = 0
        self.physics.place(ids, t.radius[type_id], t.air[type_id], present, self.pos, self.vel)

    def step(self, n_loops: int = LOOPS_PER_STEP) -> None:
        """Advance every env by `n_loops` game loops (a multiple of PHYSICS_LOOPS)."""
        if n_loops % PHYSICS_LOOPS:
            raise ValueError(f"n_loops must be a multiple of {PHYSICS_LOOPS}, got {n_loops}")
        dt = PHYSICS_LOOPS * LOOP_SECONDS
        for _ in range(n_loops // PHYSICS_LOOPS):
            n_killed = tick(self.pos, self.vel, self.alive, self.team, self.type_id, self.hp, self.shield,
                            self.energy, self.cooldown, self.shield_delay, self.heal_active, self.order,
                            self.target, self.goal, self.last_attacker, self.cmd_vel, self.killed, self.stats,
                            self.bonus, self.attack_point, self.scripted_team, PHYSICS_LOOPS, dt,
                            self._playable)
            if n_killed:
                for e, u in np.argwhere(self.killed):
                    self.physics.kill(int(e), int(u))
                self.killed[:] = False
            self.physics.step(self.vel, dt, self.pos, self.vel)
        self._physics_used = True
        self.loops += n_loops


@njit(cache=True)
def reset_units(ids, type_id, pos, present, attack_point, stats, w_type, w_pos, w_vel, w_cmd, w_alive, w_hp,
                w_shield, w_energy, w_cooldown, w_shield_delay, w_heal_active, w_order, w_target, w_goal,
                w_last_attacker, w_killed, w_attack_point, start_energy):
    """Full health, idle units at their spawn, for the envs `ids` (row k of the inputs is env ids[k])."""
    for k in range(ids.shape[0]):
        e = ids[k]
        w_attack_point[e, 0] = attack_point[k, 0]
        w_attack_point[e, 1] = attack_point[k, 1]
        for u in range(type_id.shape[1]):
            t = type_id[k, u]
            on = present[k, u]
            w_type[e, u] = t
            for c in range(2):
                w_pos[e, u, c] = pos[k, u, c]
                w_goal[e, u, c] = pos[k, u, c]
                w_vel[e, u, c] = 0.0
                w_cmd[e, u, c] = 0.0
            w_alive[e, u] = on
            w_hp[e, u] = stats[t, C_HP] if on else 0.0
            w_shield[e, u] = stats[t, C_SHIELD] if on else 0.0
            w_energy[e, u] = start_energy[t] if on else 0.0
            w_cooldown[e, u] = 0.0
            w_shield_delay[e, u] = 0.0
            w_heal_active[e, u] = False
            w_order[e, u] = STOP
            w_target[e, u] = -1
            w_last_attacker[e, u] = -1
            w_killed[e, u] = False
