"""Scripted policies for combat maps: baselines for tests, benchmarks and replays.

Each policy maps a `CombatVecEnv` to actions (n_envs, n_agents). `FocusFire` reads unit state from the
simulator (it is privileged, not an agent: it needs no observation offsets)."""
from __future__ import annotations

import numpy as np

from smaclite_dsr.envs.combat.features import N_FIXED_ACTIONS


class RandomPolicy:
    """A uniformly random available action per agent."""

    def __init__(self, seed: int | None = None):
        self.rng = np.random.default_rng(seed)

    def __call__(self, env) -> np.ndarray:
        avail = env.get_avail_actions()
        return (self.rng.random(avail.shape) * avail).argmax(axis=-1)


class StopPolicy:
    """Every live agent holds still (stop); the dead take the no-op."""

    def __call__(self, env) -> np.ndarray:
        avail = env.get_avail_actions()
        return np.where(avail[..., 1] > 0, 1, 0)


class FocusFire:
    """SMAC's classic heuristic: every agent shoots the weakest (least hp + shield) available enemy
    already within its weapon's reach, else the nearest available one; healers heal the most damaged
    ally in reach; agents with no target walk toward the nearest live enemy."""

    def __call__(self, env) -> np.ndarray:
        w, A, t = env.world, env.n_agents, env.table
        avail = env.get_avail_actions()
        acts = np.where(avail[..., 1] > 0, 1, 0)
        hs = w.hp + w.shield
        for e in range(env.n_envs):
            enemy_alive = w.alive[e, A:]
            for a in range(A):
                if not w.alive[e, a]:
                    continue
                ta = w.type_id[e, a]
                targets = np.flatnonzero(avail[e, a, N_FIXED_ACTIONS:])
                if targets.size:
                    units = targets if t.healer[ta] else A + targets
                    if t.healer[ta]:
                        choice = targets[np.argmax(t.hp[w.type_id[e, units]] - w.hp[e, units])]
                    else:
                        dist = np.linalg.norm(w.pos[e, units] - w.pos[e, a], axis=1)
                        reach = t.range[ta] + t.radius[ta] + t.radius[w.type_id[e, units]]
                        inside = dist <= reach
                        choice = (targets[inside][np.argmin(hs[e, units[inside]])] if inside.any()
                                  else targets[np.argmin(dist)])
                    acts[e, a] = N_FIXED_ACTIONS + choice
                elif enemy_alive.any():
                    d = w.pos[e, A:][enemy_alive] - w.pos[e, a]
                    near = d[np.argmin((d ** 2).sum(axis=1))]
                    move = (2 if near[1] > 0 else 3) if abs(near[1]) > abs(near[0]) else (4 if near[0] > 0 else 5)
                    if avail[e, a, move]:
                        acts[e, a] = move
        return acts


POLICIES = {"random": RandomPolicy, "stop": StopPolicy, "focus_fire": FocusFire}


def play_episodes(env, policy, n: int) -> list[dict]:
    """Reset `env` (a self-resetting VecEnv), play `policy` until `n` episodes have ended; their
    `info["episode"]` records, in the order they ended."""
    env.reset()
    done: list[dict] = []
    while len(done) < n:
        _, terminated, infos = env.step(policy(env))
        done += [infos[e]["episode"] for e in np.flatnonzero(terminated)]
    return done[:n]
