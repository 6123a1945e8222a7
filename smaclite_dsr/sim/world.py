"""`BattleWorld`: the state of N battles as (envs, units) arrays, and the fixed pipeline of an env step.

An env step is `LOOPS_PER_STEP` game loops. Every loop runs the rules (scripted orders, desired
velocities, volleys, heals, regeneration, deaths); every `PHYSICS_LOOPS` loops the physics
(`PhysicsWorld.step`) moves the units over that span.
Physics time never depends on the number of units or envs: dt and loops per step are fixed.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from smaclite_dsr.sim.clock import LOOP_SECONDS, LOOPS_PER_STEP, PHYSICS_LOOPS
from smaclite_dsr.sim.dispatch import FixedTypes
from smaclite_dsr.sim.game_loop import tick
from smaclite_dsr.sim.kernel import kernel
from smaclite_dsr.sim.orders import STOP, Order
from smaclite_dsr.sim.physics import PhysicsWorld
from smaclite_dsr.sim.unit_types import C_HP, C_SHIELD, C_START_ENERGY, UnitTable

__all__ = ["BattleState", "BattleWorld", "Order"]


class BattleState(NamedTuple):
    """The world's arrays as every numba kernel takes them: one struct (SMAX's `State`), built once per
    world. Unit arrays are (n_envs, n_units), positions and vectors (n_envs, n_units, 2); the kernels
    write them in place, so `BattleWorld`'s attributes of the same names are these very arrays."""

    pos: np.ndarray
    vel: np.ndarray
    """Velocity of the next physics step (the rules' wanted velocity, or the solver's while unchanged)."""
    cmd_vel: np.ndarray
    """The velocity the rules last wanted."""
    alive: np.ndarray
    team: np.ndarray
    type_id: np.ndarray
    hp: np.ndarray
    shield: np.ndarray
    energy: np.ndarray
    cooldown: np.ndarray
    """Game loops until the next volley."""
    shield_delay: np.ndarray
    """Game loops until shields regenerate."""
    heal_active: np.ndarray
    order: np.ndarray
    target: np.ndarray
    goal: np.ndarray
    last_attacker: np.ndarray
    killed: np.ndarray
    """Units that died in the current physics step (cleared once pymunk is told)."""
    attack_point: np.ndarray
    """(n_envs, 2): where the scripted side attack-moves."""
    search_range: np.ndarray
    """(n_envs,): how far an idle scripted unit looks for an opponent to walk to (0: it waits)."""

    @classmethod
    def empty(cls, n_envs: int, team: np.ndarray) -> "BattleState":
        shape = (n_envs, len(team))
        return cls(
            pos=np.zeros(shape + (2,)), vel=np.zeros(shape + (2,)), cmd_vel=np.zeros(shape + (2,)),
            alive=np.zeros(shape, dtype=np.bool_),
            team=np.broadcast_to(np.asarray(team, dtype=np.int64), shape).copy(),
            type_id=np.zeros(shape, dtype=np.int64), hp=np.zeros(shape), shield=np.zeros(shape),
            energy=np.zeros(shape), cooldown=np.zeros(shape), shield_delay=np.zeros(shape),
            heal_active=np.zeros(shape, dtype=np.bool_), order=np.zeros(shape, dtype=np.int64),
            target=np.full(shape, -1, dtype=np.int64), goal=np.zeros(shape + (2,)),
            last_attacker=np.full(shape, -1, dtype=np.int64), killed=np.zeros(shape, dtype=np.bool_),
            attack_point=np.zeros((n_envs, 2)), search_range=np.zeros(n_envs))


class BattleWorld:
    """N envs of `n_units` unit slots each; `team[u]` is 0 for the controlled side, 1 for the scripted.

    Every unit attribute is an (n_envs, n_units) array (positions (n_envs, n_units, 2)); slots that an
    episode does not use are dead from its start (dynamic teams pad to the largest team). `state` holds
    the same arrays as one `BattleState` and `types` the unit types as one `TypeArrays`: the kernels'
    two struct arguments, built once.
    """

    def __init__(self, n_envs: int, team: np.ndarray, table: UnitTable,
                 playable: tuple[float, float, float, float], scripted_team: int = 1, search_range: float = 0.0):
        n_units = len(team)
        self.n_envs, self.n_units = n_envs, n_units
        self.table = table
        self.types = table.arrays
        self.scripted_team = scripted_team
        self.playable = playable
        self._playable = np.array(playable, dtype=np.float64)
        self.state = BattleState.empty(n_envs, team)
        self.state.search_range[:] = search_range
        vars(self).update(self.state._asdict())  # world.hp is world.state.hp: one set of arrays, never rebound
        self._tick = FixedTypes(tick)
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
        reset_units(self.state, self.types, ids, type_id, pos, present, attack_point)
        self.loops[ids] = 0
        self.physics.place(ids, t.radius[type_id], t.air[type_id], present, self.pos, self.vel)

    def step(self, n_loops: int = LOOPS_PER_STEP) -> None:
        """Advance every env by `n_loops` game loops (a multiple of PHYSICS_LOOPS)."""
        if n_loops % PHYSICS_LOOPS:
            raise ValueError(f"n_loops must be a multiple of {PHYSICS_LOOPS}, got {n_loops}")
        dt = PHYSICS_LOOPS * LOOP_SECONDS
        for _ in range(n_loops // PHYSICS_LOOPS):
            n_killed = self._tick(self.state, self.types, self._playable, self.scripted_team, PHYSICS_LOOPS, dt)
            if n_killed:
                for e, u in np.argwhere(self.killed):
                    self.physics.kill(int(e), int(u))
                self.killed[:] = False
            self.physics.step(self.vel, dt, self.pos, self.vel)
        self._physics_used = True
        self.loops += n_loops


@kernel
def reset_units(s, types, ids, type_id, pos, present, attack_point):
    """Full health, idle units at their spawn, for the envs `ids` (row k of the inputs is env ids[k])."""
    stats = types.stats
    for k in range(ids.shape[0]):
        e = ids[k]
        s.attack_point[e, 0] = attack_point[k, 0]
        s.attack_point[e, 1] = attack_point[k, 1]
        for u in range(type_id.shape[1]):
            t = type_id[k, u]
            on = present[k, u]
            s.type_id[e, u] = t
            for c in range(2):
                s.pos[e, u, c] = pos[k, u, c]
                s.goal[e, u, c] = pos[k, u, c]
                s.vel[e, u, c] = 0.0
                s.cmd_vel[e, u, c] = 0.0
            s.alive[e, u] = on
            s.hp[e, u] = stats[t, C_HP] if on else 0.0
            s.shield[e, u] = stats[t, C_SHIELD] if on else 0.0
            s.energy[e, u] = stats[t, C_START_ENERGY] if on else 0.0
            s.cooldown[e, u] = 0.0
            s.shield_delay[e, u] = 0.0
            s.heal_active[e, u] = False
            s.order[e, u] = STOP
            s.target[e, u] = -1
            s.last_attacker[e, u] = -1
            s.killed[e, u] = False
