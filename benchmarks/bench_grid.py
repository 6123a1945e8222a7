"""Steps/s of the grid worlds: the raw package (`lbforaging` / `rware`) against our env, for one env and
a VecEnv of 16, with random actions; prints the wrapper's overhead over the raw package's step time.

    python benchmarks/bench_grid.py [--steps 2000] [--repeats 3] [--tasks lbf-8x8-2p-2f-coop ...]

Both sides step the same package envs in one process (raw: N package envs in a Python loop, reset when
done; ours: `make_vec_env`, autoreset) and both draw their random actions from pre-generated numbers.
Our side also reads what a trainer reads each step (`get_obs`, `get_state`, `get_avail_actions`) and
replaces an unavailable action by 0 (NONE / NOOP), as the package does, so both sides follow the same
trajectories. LBF runs at d = 6 (raw: `sight=6`); RWARE at d = 3 on an env
built at the scenario's range R = 5 (raw: `sensor_range=5`), so the sight masking is on the clock.
Timings are the best of `--repeats` interleaved runs.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from smaclite_dsr import load_scenario, make_vec_env
from smaclite_dsr.envs.gridworld import env_seeds

TASKS = ("lbf-10x10-4p-2f-coop", "lbf-10x10-4p-2f", "lbf-10x10-4p-4f-coop", "lbf-8x8-2p-2f-coop",
         "rware-tiny-2ag", "rware-small-2ag")
SIGHT = {"lbf": 6, "rware": 3}


def raw_envs(scenario, n: int, sight: int):
    if scenario.kind == "lbf":
        from lbforaging.foraging.environment import ForagingEnv

        return [ForagingEnv(**scenario.package_kwargs(sight=sight)) for _ in range(n)]
    from rware.warehouse import Warehouse

    return [Warehouse(**scenario.package_kwargs(sensor_range=int(scenario.sight_range))) for _ in range(n)]


def time_raw(scenario, n: int, steps: int, sight: int, seed: int = 0) -> float:
    envs = raw_envs(scenario, n, sight)
    for env, s in zip(envs, env_seeds(seed, n)):
        env.reset(seed=s)
    n_actions = envs[0].action_space[0].n
    acts = np.random.default_rng(seed).integers(0, n_actions, (steps, n, scenario.n_agents)).tolist()
    start = time.perf_counter()
    for t in range(steps):
        for env, a in zip(envs, acts[t]):
            _, _, done, _, _ = env.step(a)
            if done:
                env.reset()
    return time.perf_counter() - start


def time_ours(name: str, n: int, steps: int, sight: int, seed: int = 0) -> float:
    env = make_vec_env(name, n, sight_range=sight, seed=seed)
    env.reset()
    acts = np.random.default_rng(seed).integers(0, env.n_actions, (steps, n, env.n_agents))
    flat = np.arange(n * env.n_agents).reshape(n, env.n_agents) * env.n_actions
    start = time.perf_counter()
    for t in range(steps):
        avail = env.get_avail_actions()
        # the raw side's actions, with an unavailable one replaced by 0 (NONE / NOOP), as the package
        # itself does: both sides follow the same trajectories
        env.step(acts[t] * avail.reshape(-1)[flat + acts[t]])
        env.get_obs()
        env.get_state()
    elapsed = time.perf_counter() - start
    env.close()
    return elapsed


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2000, help="env steps per run for one env (VecEnv(16): steps/8)")
    ap.add_argument("--repeats", type=int, default=3, help="interleaved runs; the best time counts")
    ap.add_argument("--tasks", nargs="*", default=list(TASKS))
    args = ap.parse_args()
    print(f"{'task':<22} {'envs':>4} {'d':>3} {'raw steps/s':>12} {'ours steps/s':>13} {'overhead':>9}")
    for name in args.tasks:
        scenario = load_scenario(name)
        sight = SIGHT[scenario.kind]
        for n in (1, 16):
            steps = args.steps if n == 1 else max(1, args.steps // 8)
            raw, ours = [], []
            for _ in range(args.repeats):
                raw.append(time_raw(scenario, n, steps, sight))
                ours.append(time_ours(name, n, steps, sight))
            t_raw, t_ours = min(raw), min(ours)
            print(f"{name:<22} {n:>4} {sight:>3} {n * steps / t_raw:>12,.0f} {n * steps / t_ours:>13,.0f} "
                  f"{100 * (t_ours / t_raw - 1):>8.1f}%", flush=True)


if __name__ == "__main__":
    main()
