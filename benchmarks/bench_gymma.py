"""Env steps per second through EPyMARL's gymma path beside the package's own env, one env, one core.

    python benchmarks/bench_gymma.py [--steps 3000] [--maps 8m_vs_9m lbf-10x10-4p-2f-coop] [--repeats 2]

Three ways to step the same scenario with uniformly random actions:
  native   `make_env` (SMAC's API), random available actions
  gym      `gymnasium.make(id)` (gymnasium's own checker and TimeLimit wrappers), random actions from the
           action space, the unavailable ones replaced by the env
  gymma    what EPyMARL adds on top of that, per step (written from its src/envs/gymma.py and
           src/runners/episode_runner.py): its TimeLimit, each agent's observation through
           spaces.flatten and zero-padding, the state built by concatenating them, every action
           reported available as lists, and the runner's get_state / get_avail_actions / get_obs calls
Learners are not run: this measures what the env interface costs a framework. The ways run in turn,
`--repeats` times, so a slow spell of a shared host hits all of them.
"""
from __future__ import annotations

import argparse
import time

import gymnasium
import numpy as np
from gymnasium.spaces import flatten
from gymnasium.wrappers import TimeLimit

import smaclite_dsr


def native(name: str, steps: int) -> float:
    env, rng = smaclite_dsr.make_env(name, seed=0), np.random.default_rng(0)
    env.reset()
    t0 = time.perf_counter()
    for _ in range(steps):
        avail = env.get_avail_actions()
        _, done, _ = env.step((rng.random(avail.shape) * avail).argmax(-1))
        env.get_obs(), env.get_state()
        if done:
            env.reset()
    return steps / (time.perf_counter() - t0)


def gym(name: str, steps: int) -> float:
    env = gymnasium.make(f"smaclite_dsr/{name}-v0")
    env.action_space.seed(0)
    env.reset(seed=0)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - t0)


def gymma(name: str, steps: int) -> float:
    inner = gymnasium.make(f"smaclite_dsr/{name}-v0")
    env = TimeLimit(inner, max_episode_steps=inner.spec.max_episode_steps)
    spaces, n_actions = env.observation_space, [s.n for s in env.action_space]
    width, most = max(s.shape[0] for s in spaces), max(n_actions)
    rng = np.random.default_rng(0)

    def keep(obs):
        return [np.pad(o, (0, width - len(o))) for o in (flatten(s, x) for s, x in zip(spaces, obs))]

    env.unwrapped.seed(0)
    obs = keep(env.reset()[0])
    t0 = time.perf_counter()
    for _ in range(steps):
        np.concatenate(obs).astype(np.float32)  # the runner's get_state
        [[1] * n + [0] * (most - n) for n in n_actions]  # its get_avail_actions
        actions = [int(rng.integers(n)) for n in n_actions]
        o, _, terminated, truncated, _ = env.step([int(a) for a in actions])
        obs = keep(o)
        if terminated or truncated:
            obs = keep(env.reset()[0])
    return steps / (time.perf_counter() - t0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--maps", nargs="+", default=["8m_vs_9m", "lbf-10x10-4p-2f-coop"])
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    ways = {"native": native, "gym": gym, "gymma": gymma}
    for name in args.maps:
        for way in ways.values():
            way(name, 100)  # warm up: kernels, caches
        rates = {k: [] for k in ways}
        for _ in range(args.repeats):
            for key, way in ways.items():
                rates[key].append(way(name, args.steps))
        print(f"{name}: " + ", ".join(f"{k} {', '.join(f'{r:,.0f}' for r in v)}" for k, v in rates.items())
              + " steps/s")


if __name__ == "__main__":
    main()
