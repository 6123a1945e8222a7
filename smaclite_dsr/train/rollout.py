"""Playing a run's training envs, the pieces the loop (in its process) and the overlap collector (in
its own) share: the envs built from the run's config, the step fields read from an env, one step of
every env under the learner's policy, and the record of an ended episode."""
from __future__ import annotations

from typing import Any

import numpy as np

from smaclite_dsr.envs import make_vec_env
from smaclite_dsr.train.buffer import EpisodeRecorder
from smaclite_dsr.train.config import TrainConfig


def make_envs(cfg: TrainConfig, n_envs: int, seed: int, autoreset: bool = True, **options: Any):
    """An env of the run's scenario, built at the largest range of its set (so the env checks that it
    serves them all; `resolve_sight` has checked the set against the scenario before); `options`
    override the run's env_args (the generalisation test's split)."""
    return make_vec_env(cfg.scenario, n_envs, sight_range=max(cfg.sight.ranges), seed=seed, autoreset=autoreset,
                        **{**cfg.env_args, **options})


def step_values(env: Any, names: tuple[str, ...]) -> dict[str, np.ndarray]:
    """The env's current values of the named step fields (`env.get_<name>()`)."""
    return {name: getattr(env, f"get_{name}")() for name in names}


def play_step(env: Any, learner: Any, recorder: EpisodeRecorder, acting: Any, fields: tuple[str, ...], t_env: int,
              rng: np.random.Generator, timeout_as_terminal: bool) -> tuple[np.ndarray, list[dict]]:
    """One step of every env under the learner's policy, recorded; returns (terminated [n_envs], infos)."""
    values, avail = step_values(env, fields), env.get_avail_actions()
    recorder.observe(values, avail)
    actions = learner.act(acting, values, avail, t_env, False, rng)
    rewards, terminated, infos = env.step(actions)
    timeout = np.array([bool(terminated[i] and infos[i].get("episode_limit", False)) for i in range(env.n_envs)])
    if timeout_as_terminal:  # EPyMARL's (and so the paper's) treatment of time limits
        timeout[:] = False
    recorder.act(actions, rewards, terminated & ~timeout)  # a timeout is not a terminal: bootstrap
    return terminated, infos


def finished_episode(recorder: EpisodeRecorder, fields: tuple[str, ...], env: int, info: dict) -> dict:
    """The record of env's ended episode (views into the recorder: copy before the env steps again)."""
    final = {name: info[f"final_{name}"] for name in fields}
    return recorder.finish(env, final, info["final_avail_actions"])
