"""The combat rules of one game loop, for all units of all envs, as one numba kernel.

Pipeline of a loop (`_loop`): the scripted side picks its orders (`smaclite_dsr.sim.enemy_ai`); every
live unit turns its order into a desired velocity and, when in range and off cooldown, fires; all
volleys of the loop are then applied together (SMAX's simultaneous resolution: a unit killed this loop
still fires this loop), then heals, regeneration, cooldowns and deaths. pymunk moves the units
after every `PHYSICS_LOOPS` loops (`smaclite_dsr.sim.physics`); `tick` runs the loops of one such span.

Every kernel takes the world as one `BattleState` (`smaclite_dsr.sim.world`) and the unit types as one
`TypeArrays` (`smaclite_dsr.sim.unit_types`), SMAX's one `State`, rather than a positional array each.

Damage of one attack (SC2): `damage + bonus(target attributes)`; shields absorb it first; what passes
loses the target's armor, with SC2's minimum of 0.5. A volley is `attacks` such attacks (zealot 2).
"""
from __future__ import annotations

import numpy as np

from smaclite_dsr.sim.clock import (
    ENERGY_REGEN_PER_LOOP,
    HEAL_ENERGY_PER_HP,
    HEAL_START_ENERGY,
    SHIELD_REGEN_DELAY_LOOPS,
    SHIELD_REGEN_PER_LOOP,
)
from smaclite_dsr.sim.enemy_ai import choose_orders
from smaclite_dsr.sim.kernel import kernel
from smaclite_dsr.sim.orders import ATTACK, ATTACK_MOVE, HEAL, MOVE, STOP
from smaclite_dsr.sim.targeting import can_hit
from smaclite_dsr.sim.unit_types import (
    C_AIR,
    C_ARMOR,
    C_ATTACKS,
    C_BEAM_D,
    C_BEAM_W,
    C_COOLDOWN,
    C_DAMAGE,
    C_ENERGY,
    C_HEAL,
    C_HP,
    C_RADIUS,
    C_RANGE,
    C_SHIELD,
    C_SPEED,
)

ARRIVED = 0.05
"""A move order is complete within this distance of its goal."""


@kernel(inline="always")
def apply_attack(e, t, amount, armor, hp, shield, shield_delay):
    """One attack of `amount` on unit t: shields first, then armor on what passes (min 0.5).

    (The inlined helpers take the arrays they use, not the struct: an inlined call binds its
    arguments anew, and binding a struct takes a reference on each of its arrays.)"""
    rest = amount
    sh = shield[e, t]
    if sh > 0:
        if sh >= rest:
            shield[e, t] = sh - rest
            rest = 0.0
        else:
            rest -= sh
            shield[e, t] = 0.0
    if rest > 0:
        hp[e, t] -= max(rest - armor, 0.5)
    shield_delay[e, t] = SHIELD_REGEN_DELAY_LOOPS


@kernel
def tick(s, types, playable, scripted_team, n_loops, dt):
    """Run the rules for `n_loops` game loops, the span of the next physics step of length `dt`.

    Fills `s.vel` with the velocities for that physics step and `s.killed` with the units that died;
    returns their number."""
    vel, alive, cmd_vel = s.vel, s.alive, s.cmd_vel
    n_envs, n_units = s.hp.shape
    fire_src = np.empty(n_units, np.int64)
    fire_dst = np.empty(n_units, np.int64)
    desired = np.zeros((n_envs, n_units, 2))
    n_killed = 0
    for _ in range(n_loops):
        n_killed += _loop(s, types, scripted_team, dt, desired, fire_src, fire_dst)
    for e in range(n_envs):
        for u in range(n_units):
            if not alive[e, u]:
                vel[e, u, 0] = vel[e, u, 1] = 0.0
                cmd_vel[e, u, 0] = cmd_vel[e, u, 1] = 0.0
                continue
            # Keep the solver's velocity (and so its contact impulses) while the wanted velocity of a
            # moving unit has not changed; rewrite it when it has, and always hold still units still.
            ddx = desired[e, u, 0] - cmd_vel[e, u, 0]
            ddy = desired[e, u, 1] - cmd_vel[e, u, 1]
            moving = desired[e, u, 0] != 0.0 or desired[e, u, 1] != 0.0
            if not (moving and ddx * ddx + ddy * ddy < 1e-6):
                vel[e, u, 0] = desired[e, u, 0]
                vel[e, u, 1] = desired[e, u, 1]
            cmd_vel[e, u, 0] = desired[e, u, 0]
            cmd_vel[e, u, 1] = desired[e, u, 1]
            _keep_inside(e, u, s.pos, vel, types.stats[s.type_id[e, u], C_RADIUS], dt, playable)
    return n_killed


@kernel(inline="always")
def _keep_inside(e, u, pos, vel, r, dt, playable):
    """The playable area's walls, as a pathing limit on velocities: a unit's step ends at the edge.

    (Static pymunk segments did the same at 7-10% of a whole env step's cost; a unit pushed a little
    past the edge by contacts is walked back in on the next physics step.)"""
    for k in range(2):
        lo = playable[k] + r
        hi = playable[k + 2] - r
        nxt = pos[e, u, k] + vel[e, u, k] * dt
        if nxt < lo:
            vel[e, u, k] = (lo - pos[e, u, k]) / dt
        elif nxt > hi:
            vel[e, u, k] = (hi - pos[e, u, k]) / dt


@kernel
def _loop(s, types, scripted_team, dt, desired, fire_src, fire_dst):
    """One game loop of every env: scripted orders, desired velocities, volleys together, heals, upkeep.

    (Once per loop for all envs, not once per env: a call takes and drops a reference on every array of
    its struct arguments. Measured on 5m_vs_6m with 32 envs: 2.6 us per env and loop when called per
    env, 0.56 us when called once for all, 1.7 us for the earlier per-env call with positional arrays.)"""
    pos, alive, type_id, hp, shield, energy = s.pos, s.alive, s.type_id, s.hp, s.shield, s.energy
    cooldown, shield_delay, heal_active, order, target, goal = (s.cooldown, s.shield_delay, s.heal_active,
                                                                 s.order, s.target, s.goal)
    stats, bonus = types.stats, types.bonus
    n_envs, n_units = hp.shape
    n_killed = 0
    choose_orders(s, stats, scripted_team)
    for e in range(n_envs):
        n_fire = 0
        for u in range(n_units):
            desired[e, u, 0] = 0.0
            desired[e, u, 1] = 0.0
            if not alive[e, u]:
                continue
            tu = type_id[e, u]
            speed = stats[tu, C_SPEED]
            o = order[e, u]
            if o == ATTACK or o == HEAL:
                t = target[e, u]
                if t < 0 or not alive[e, t]:
                    order[e, u] = STOP
                    heal_active[e, u] = False
                    continue
                dx = pos[e, t, 0] - pos[e, u, 0]
                dy = pos[e, t, 1] - pos[e, u, 1]
                d = np.sqrt(dx * dx + dy * dy)
                reach = stats[tu, C_RANGE] + stats[tu, C_RADIUS] + stats[type_id[e, t], C_RADIUS]
                if d > reach:
                    v = min(speed, (d - reach) / dt + 1e-3)
                    desired[e, u, 0] = dx / d * v
                    desired[e, u, 1] = dy / d * v
                    heal_active[e, u] = False
                elif o == ATTACK:
                    if cooldown[e, u] <= 0 and can_hit(stats, tu, type_id[e, t]):
                        fire_src[n_fire] = u
                        fire_dst[n_fire] = t
                        n_fire += 1
                else:
                    _heal(e, u, t, tu, stats, type_id, hp, energy, heal_active)
            elif o == MOVE or o == ATTACK_MOVE:
                dx = goal[e, u, 0] - pos[e, u, 0]
                dy = goal[e, u, 1] - pos[e, u, 1]
                d = np.sqrt(dx * dx + dy * dy)
                if d <= ARRIVED:
                    if o == MOVE:
                        order[e, u] = STOP
                else:
                    v = min(speed, d / dt)
                    desired[e, u, 0] = dx / d * v
                    desired[e, u, 1] = dy / d * v
        # volleys of this loop, applied together
        for k in range(n_fire):
            u = fire_src[k]
            t = fire_dst[k]
            tu = type_id[e, u]
            cooldown[e, u] = stats[tu, C_COOLDOWN]
            s.last_attacker[e, t] = u
            n_att = int(stats[tu, C_ATTACKS])
            amount = stats[tu, C_DAMAGE] + bonus[tu, type_id[e, t]]
            for _ in range(n_att):
                apply_attack(e, t, amount, stats[type_id[e, t], C_ARMOR], hp, shield, shield_delay)
            if stats[tu, C_BEAM_W] > 0:
                _beam(s, types, e, u, t, tu, n_att)
        # regeneration, cooldowns, deaths
        for u in range(n_units):
            if not alive[e, u]:
                continue
            tu = type_id[e, u]
            if cooldown[e, u] > 0:
                cooldown[e, u] = max(cooldown[e, u] - 1.0, 0.0)
            if shield_delay[e, u] > 0:
                shield_delay[e, u] -= 1
            elif shield[e, u] < stats[tu, C_SHIELD]:
                shield[e, u] = min(shield[e, u] + SHIELD_REGEN_PER_LOOP, stats[tu, C_SHIELD])
            if stats[tu, C_ENERGY] > 0:
                energy[e, u] = min(energy[e, u] + ENERGY_REGEN_PER_LOOP, stats[tu, C_ENERGY])
            if hp[e, u] <= 0:
                hp[e, u] = 0.0
                shield[e, u] = 0.0
                alive[e, u] = False
                s.killed[e, u] = True
                n_killed += 1
    return n_killed


@kernel
def _heal(e, u, t, tu, stats, type_id, hp, energy, heal_active):
    """Medivac heal: stats[C_HEAL] hp per loop for 1 energy per 3 hp; 5 energy to start on a target."""
    tt = type_id[e, t]
    missing = stats[tt, C_HP] - hp[e, t]
    if missing <= 0 or stats[tt, C_AIR] > 0 or stats[tt, C_HEAL] > 0:
        heal_active[e, u] = False
        return
    if not heal_active[e, u] and energy[e, u] < HEAL_START_ENERGY:
        return
    amount = min(stats[tu, C_HEAL], missing, energy[e, u] / HEAL_ENERGY_PER_HP)
    if amount <= 0:
        heal_active[e, u] = False
        return
    hp[e, t] += amount
    energy[e, u] -= amount * HEAL_ENERGY_PER_HP
    heal_active[e, u] = True


@kernel
def _beam(s, types, e, u, t, tu, n_att):
    """Colossus: the volley also hits every other enemy ground unit in a beam across the target."""
    pos, alive, team, type_id = s.pos, s.alive, s.team, s.type_id
    hp, shield, shield_delay = s.hp, s.shield, s.shield_delay
    stats, bonus = types.stats, types.bonus
    dx = pos[e, t, 0] - pos[e, u, 0]
    dy = pos[e, t, 1] - pos[e, u, 1]
    d = max(np.sqrt(dx * dx + dy * dy), 1e-9)
    fx, fy = dx / d, dy / d
    half_w = 0.5 * stats[tu, C_BEAM_W]
    half_d = 0.5 * stats[tu, C_BEAM_D]
    for v in range(pos.shape[1]):
        if v == t or not alive[e, v] or team[e, v] == team[e, u] or stats[type_id[e, v], C_AIR] > 0:
            continue
        rx = pos[e, v, 0] - pos[e, t, 0]
        ry = pos[e, v, 1] - pos[e, t, 1]
        r = stats[type_id[e, v], C_RADIUS]
        along = rx * fx + ry * fy
        across = -rx * fy + ry * fx
        if abs(across) <= half_w + r and abs(along) <= half_d + r:
            amount = stats[tu, C_DAMAGE] + bonus[tu, type_id[e, v]]
            for _ in range(n_att):
                apply_attack(e, v, amount, stats[type_id[e, v], C_ARMOR], hp, shield, shield_delay)
            s.last_attacker[e, v] = u
