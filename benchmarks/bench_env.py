"""Env steps per second of the combat maps with random valid actions, one env and a VecEnv, on one
core, plus peak memory. Usage: python benchmarks/bench_env.py [--steps N] [--envs 32] [--maps ...]

Figures are printed, not asserted; the issue's targets are one env 8m_vs_9m >= 2,000 steps/s,
VecEnv(32) >= 20,000 env-steps/s on 5m_vs_6m and >= 5,000 on MMM2, peak memory of VecEnv(32) < 300 MB.
"""
from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import time

import numpy as np

MAPS = ["5m_vs_6m", "8m_vs_9m", "10m_vs_11m", "3s_vs_5z", "3s5z", "MMM2"]


def random_actions(avail: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """One uniformly random available action per agent, vectorised over envs and agents."""
    u = rng.random(avail.shape) * avail
    return u.argmax(axis=-1)


def measure(scenario: str, n_envs: int, steps: int) -> float:
    import smaclite_dsr

    env = smaclite_dsr.make_vec_env(scenario, n_envs, seed=0)
    rng = np.random.default_rng(0)
    env.reset()
    for _ in range(20):  # warm up (numba caches, pymunk arbiters)
        env.step(random_actions(env.get_avail_actions(), rng))
        env.get_obs(), env.get_state()
    t = time.perf_counter()
    for _ in range(steps):
        env.step(random_actions(env.get_avail_actions(), rng))
        env.get_obs(), env.get_state()
    return steps * n_envs / (time.perf_counter() - t)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps", type=int, default=2000, help="vector steps per measurement")
    p.add_argument("--envs", type=int, default=32)
    p.add_argument("--maps", nargs="*", default=MAPS)
    p.add_argument("--one", nargs=2, metavar=("MAP", "N_ENVS"), help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.one:  # child process: one measurement, with its own peak memory
        rate = measure(a.one[0], int(a.one[1]), a.steps if int(a.one[1]) == 1 else max(a.steps // 8, 100))
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(f"{rate:.0f} {peak:.0f}")
        return
    print(f"{'map':<12}{'1 env steps/s':>16}{f'VecEnv({a.envs}) env-steps/s':>28}{'peak MB':>10}")
    for m in a.maps:
        row = []
        for n in (1, a.envs):
            out = subprocess.run([sys.executable, __file__, "--steps", str(a.steps), "--one", m, str(n)],
                                 capture_output=True, text=True, check=True, env={**os.environ, "OMP_NUM_THREADS": "1"})
            row.append(out.stdout.split())
        print(f"{m:<12}{row[0][0]:>16}{row[1][0]:>28}{row[1][1]:>10}")


if __name__ == "__main__":
    main()
