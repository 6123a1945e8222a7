"""SMAC's action semantics, reward and end-of-battle rules, as numba kernels over all envs.

Reward (SMAC's default, `reward_only_positive`): per step, the absolute value of the damage dealt to
enemies (hp + shield lost by enemies alive at the step's start) plus 10 per kill, plus 200 on a win,
divided by max_reward / 20, where max_reward = 10 n_enemies + 200 + sum of enemies' hp + shield.
End (SMAC's `update_units`): lost when no ally that can fight is left (no allies, or only medivacs),
won when allies can fight and no enemy can (no enemies, or only medivacs); at the episode limit the
battle is over and lost, a truncation.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from smaclite_dsr.envs.combat.features import N_FIXED_ACTIONS
from smaclite_dsr.sim.kernel import kernel
from smaclite_dsr.sim.orders import ATTACK, HEAL, MOVE, STOP
from smaclite_dsr.sim.unit_types import C_HEAL

MOVE_AMOUNT = 2.0
"""A move order walks 2 units (SMAC's move_amount)."""
REWARD_DEATH = 10.0
REWARD_WIN = 200.0
REWARD_SCALE_RATE = 20.0
"""SMAC scales rewards so that the best possible episode return is 20."""


class StepOutcome(NamedTuple):
    """Per-env results of one step, written by `battle_outcome`."""

    reward: np.ndarray
    """(n_envs,) float32, scaled."""
    won: np.ndarray
    terminated: np.ndarray
    """Won, lost, or at the episode limit."""
    timeout: np.ndarray
    """At the episode limit with the battle still on: a truncation."""
    dead_allies: np.ndarray
    dead_enemies: np.ndarray

    @classmethod
    def empty(cls, n_envs: int) -> "StepOutcome":
        return cls(np.zeros(n_envs, dtype=np.float32), *(np.zeros(n_envs, dtype=np.bool_) for _ in range(3)),
                   np.zeros(n_envs, dtype=np.int64), np.zeros(n_envs, dtype=np.int64))


@kernel
def issue_orders(s, types, m, actions):
    """1 stop, 2-5 move north/south/east/west by MOVE_AMOUNT, 6+j attack enemy j (healers: heal ally j);
    0 (the dead's no-op) leaves the order as it is. Allied units never act on their own."""
    alive, type_id, stats, pos, n_agents = s.alive, s.type_id, types.stats, s.pos, m.n_agents
    order, target, goal = s.order, s.target, s.goal
    n_envs = actions.shape[0]
    for e in range(n_envs):
        for a in range(n_agents):
            act = actions[e, a]
            if not alive[e, a] or act == 0:
                continue
            if act == 1:
                order[e, a] = STOP
            elif act < N_FIXED_ACTIONS:
                k = act - 2
                dx = 0.0 if k < 2 else (1.0 if k == 2 else -1.0)
                dy = 0.0 if k >= 2 else (1.0 if k == 0 else -1.0)
                goal[e, a, 0] = pos[e, a, 0] + MOVE_AMOUNT * dx
                goal[e, a, 1] = pos[e, a, 1] + MOVE_AMOUNT * dy
                order[e, a] = MOVE
            elif stats[type_id[e, a], C_HEAL] > 0:  # a healer
                order[e, a] = HEAL
                target[e, a] = act - N_FIXED_ACTIONS
            else:
                order[e, a] = ATTACK
                target[e, a] = n_agents + act - N_FIXED_ACTIONS


@kernel
def battle_outcome(s, types, m, before, alive_before, steps, episode_limit, reward_scale, out):
    """Reward of the step just played and the end rules, per env, into the `StepOutcome` `out`; `before`
    is enemies' hp + shield and `alive_before` their liveness at the step's start."""
    hp, shield, alive, type_id, stats, n_agents = s.hp, s.shield, s.alive, s.type_id, types.stats, m.n_agents
    reward, won, terminated, timeout, dead_allies, dead_enemies = out
    n_envs, n_units = hp.shape
    for e in range(n_envs):
        delta = 0.0
        kills = 0
        for u in range(n_agents, n_units):
            j = u - n_agents
            if alive_before[e, j]:
                delta += before[e, j] - (hp[e, u] + shield[e, u])
                if not alive[e, u]:
                    kills += 1
        ally_fight = False
        enemy_fight = False
        da = 0
        de = 0
        for u in range(n_units):
            if alive[e, u]:
                if not stats[type_id[e, u], C_HEAL] > 0:  # not a healer
                    if u < n_agents:
                        ally_fight = True
                    else:
                        enemy_fight = True
            elif u < n_agents:
                da += 1
            else:
                de += 1
        w = ally_fight and not enemy_fight
        over = not (ally_fight and enemy_fight)
        won[e] = w
        timeout[e] = (not over) and steps[e] >= episode_limit
        terminated[e] = over or timeout[e]
        r = abs(delta + REWARD_DEATH * kills) + (REWARD_WIN if w else 0.0)
        reward[e] = r / reward_scale
        dead_allies[e] = da
        dead_enemies[e] = de
