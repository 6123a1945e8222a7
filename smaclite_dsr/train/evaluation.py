"""Test episodes: a learner's policy with its evaluation epsilon, at one sight range, on a VecEnv.

The episodes of a test point are fixed by `seed` (env episodes and exploration draws both), so a test
point does not depend on what training did to any generator, and a resumed run tests identically.
Each env of the VecEnv plays its share of the episodes; results are ordered by env, then episode.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from smaclite_dsr.train.rollout import step_values


def run_test_episodes(learner: Any, env: Any, n_episodes: int, sight_range: Any, seed: int) -> dict[str, Any]:
    """Play `n_episodes`; returns return mean/std, episode length mean, win rate (combat) and the returns.

    `sight_range` is one d for every episode, or a function `(env, env_ids)` that sets the ranges of
    the episodes starting in those envs (per-type DSR: each agent its group's range)."""
    n_envs = env.n_envs
    quota = np.full(n_envs, n_episodes // n_envs)
    quota[: n_episodes % n_envs] += 1
    rng = np.random.default_rng(seed)
    per_episode = callable(sight_range)
    env.reset(seed=seed, sight_range=None if per_episode else sight_range)
    if per_episode:
        sight_range(env, np.arange(n_envs))
    acting = learner.start_acting(n_envs)
    results: list[list[dict]] = [[] for _ in range(n_envs)]
    while any(len(r) < q for r, q in zip(results, quota)):
        actions = learner.act(acting, step_values(env, learner.STEP_FIELDS), env.get_avail_actions(), 0, True, rng)
        _, terminated, infos = env.step(actions)
        done = np.flatnonzero(terminated)
        for i in done:
            if len(results[i]) < quota[i]:
                results[i].append(infos[i]["episode"])
        if per_episode and done.size:
            sight_range(env, done)
        learner.reset_acting(acting, done)
    episodes = [ep for per_env in results for ep in per_env]
    returns = np.array([ep["return"] for ep in episodes], dtype=np.float64)
    lengths = np.array([ep["length"] for ep in episodes], dtype=np.float64)
    out: dict[str, Any] = {
        "return_mean": float(returns.mean()), "return_std": float(returns.std()),
        "ep_length_mean": float(lengths.mean()), "episodes": len(episodes), "returns": returns.tolist(),
    }
    if episodes and all("battle_won" in ep for ep in episodes):
        out["win_rate"] = float(np.mean([bool(ep["battle_won"]) for ep in episodes]))
    return out


def record_episode(learner: Any, env: Any, sight_range: Any, seed: int) -> tuple[list[np.ndarray], dict]:
    """One test episode on env 0 of `env`, with a rendered frame before each step (and of the final
    state when the env does not reset itself); `sight_range` as in `run_test_episodes`."""
    rng = np.random.default_rng(seed)
    env.reset(seed=seed, sight_range=None if callable(sight_range) else sight_range)
    if callable(sight_range):
        sight_range(env, np.arange(env.n_envs))
    acting = learner.start_acting(env.n_envs)
    frames = []
    while True:
        frames.append(env.render(0))
        actions = learner.act(acting, step_values(env, learner.STEP_FIELDS), env.get_avail_actions(), 0, True, rng)
        _, terminated, infos = env.step(actions)
        if terminated[0]:
            if not env.autoreset:  # the env still shows the final state
                frames.append(env.render(0))
            return frames, infos[0]["episode"]
