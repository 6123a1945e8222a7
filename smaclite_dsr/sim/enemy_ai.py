"""The scripted side's orders (SMAC's built-in AI as SMAClite models it), read from unit state only.

Every loop, each live scripted unit:
- keeps its target while the target is alive, hittable and in attack range, or attacking it;
- otherwise acquires the nearest hittable opponent within its scan range (edge to edge), else
  retaliates against its last attacker (chasing it), else attack-moves to the attack point (or, with
  a search range, toward the nearest hittable opponent within it: JaxMARL SMAX's idle enemies; 0,
  the default, is SMAClite's rule: once there, it waits);
- a scripted healer heals the most damaged friendly ground unit within its scan range, else follows
  the nearest friendly fighter.
Departure from SMAClite: no preference for healers as targets (SC2's AI has none either).
"""
from __future__ import annotations

import numpy as np

from smaclite_dsr.sim.kernel import kernel
from smaclite_dsr.sim.orders import ATTACK, ATTACK_MOVE, HEAL, MOVE, STOP
from smaclite_dsr.sim.targeting import can_hit
from smaclite_dsr.sim.unit_types import C_AIR, C_HEAL, C_HP, C_RADIUS, C_RANGE, C_SCAN

FOLLOW_DISTANCE = 1.5


@kernel(inline="always")
def _gap(pos, e, u, v, stats, type_id):
    """Edge-to-edge distance of units u and v."""
    dx = pos[e, v, 0] - pos[e, u, 0]
    dy = pos[e, v, 1] - pos[e, u, 1]
    return np.sqrt(dx * dx + dy * dy) - stats[type_id[e, u], C_RADIUS] - stats[type_id[e, v], C_RADIUS]


@kernel(inline="always")
def _nearest_opponent(pos, alive, team, type_id, stats, scripted_team, e, u, limit):
    """The nearest live opponent that unit u can hit within `limit` (edge to edge; the first of equals), or -1.
    One rule for both acquiring a target (limit: scan range) and searching for one (limit: search range)."""
    best, best_d = -1, np.inf
    tu = type_id[e, u]
    for v in range(alive.shape[1]):
        if not alive[e, v] or team[e, v] == scripted_team or not can_hit(stats, tu, type_id[e, v]):
            continue
        d = _gap(pos, e, u, v, stats, type_id)
        if d <= limit and d < best_d:
            best, best_d = v, d
    return best


@kernel
def choose_orders(s, stats, scripted_team):
    """The scripted side's orders of every env for this loop, written into `s.order`, `s.target`, `s.goal`
    (`s` is the world's `BattleState`, `stats` the unit types' stats matrix)."""
    pos, alive, team, type_id, hp = s.pos, s.alive, s.team, s.type_id, s.hp
    order, target, goal, last_attacker, attack_point = s.order, s.target, s.goal, s.last_attacker, s.attack_point
    search_range = s.search_range
    n_envs, n_units = alive.shape
    for e in range(n_envs):
        for u in range(n_units):
            if not alive[e, u] or team[e, u] != scripted_team:
                continue
            tu = type_id[e, u]
            scan = stats[tu, C_SCAN]
            if stats[tu, C_HEAL] > 0:
                best, best_frac = -1, 1.0
                for v in range(n_units):
                    tv = type_id[e, v]
                    if (v == u or not alive[e, v] or team[e, v] != scripted_team or stats[tv, C_AIR] > 0
                            or stats[tv, C_HEAL] > 0):
                        continue
                    frac = hp[e, v] / stats[tv, C_HP]
                    if frac < best_frac and _gap(pos, e, u, v, stats, type_id) <= scan:
                        best, best_frac = v, frac
                if best >= 0:
                    order[e, u] = HEAL
                    target[e, u] = best
                    continue
                near, near_d = -1, np.inf
                for v in range(n_units):
                    if v == u or not alive[e, v] or team[e, v] != scripted_team or stats[type_id[e, v], C_HEAL] > 0:
                        continue
                    d = _gap(pos, e, u, v, stats, type_id)
                    if d < near_d:
                        near, near_d = v, d
                if near >= 0 and near_d > FOLLOW_DISTANCE:
                    order[e, u] = MOVE
                    goal[e, u, 0] = pos[e, near, 0]
                    goal[e, u, 1] = pos[e, near, 1]
                else:
                    order[e, u] = STOP
                continue
            t = target[e, u] if order[e, u] == ATTACK else -1
            keep = False
            if t >= 0 and alive[e, t] and can_hit(stats, tu, type_id[e, t]):
                keep = last_attacker[e, u] == t or _gap(pos, e, u, t, stats, type_id) <= stats[tu, C_RANGE]
            if not keep:
                t = _nearest_opponent(pos, alive, team, type_id, stats, scripted_team, e, u, scan)
                if t < 0:
                    a = last_attacker[e, u]
                    if a >= 0 and alive[e, a] and can_hit(stats, tu, type_id[e, a]):
                        t = a
            if t >= 0:
                order[e, u] = ATTACK
                target[e, u] = t
                continue
            order[e, u] = ATTACK_MOVE
            goal[e, u, 0] = attack_point[e, 0]
            goal[e, u, 1] = attack_point[e, 1]
            if search_range[e] > 0:
                near = _nearest_opponent(pos, alive, team, type_id, stats, scripted_team, e, u, search_range[e])
                if near >= 0:
                    goal[e, u, 0] = pos[e, near, 0]
                    goal[e, u, 1] = pos[e, near, 1]
