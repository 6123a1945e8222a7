"""A difficulty fingerprint of every combat map: scripted policies against the built-in AI.

    python benchmarks/map_fingerprint.py                        # every combat map, 200 episodes each
    python benchmarks/map_fingerprint.py --episodes 50 --maps 3m 3s_vs_5z --workers 1

Per map and policy (`smaclite_dsr.envs.policies`: random, stop, attack_nearest, focus_fire, and kite on
the maps of `KITE_MAPS`): the win rate with its 95% Wilson interval, the mean return, the episode
length, hp + shield dealt and taken per agent, and the share of episodes cut by the limit. Every env
of a map plays the same number of episodes (so short episodes are not over-counted); seeds fix the
spawns, the random policy and so every number. A change to the simulator shows in this table within
minutes: run it before and after. Prints a markdown table and how many processes it used.
"""
from __future__ import annotations

import argparse
import os
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

DEFAULT_MAPS = ["3m", "5m_vs_6m", "8m_vs_9m", "10m_vs_11m", "3s_vs_5z", "3s5z", "MMM2", "dt-sz", "dt-MMM", "dt-csz"]
DEFAULT_POLICIES = ["random", "stop", "attack_nearest", "focus_fire", "kite"]
KITE_MAPS = {"3s_vs_5z"}
"""Kiting is a stalkers-against-melee policy; the fingerprint plays it where that is the map's point."""
MAX_ENVS = 50


@dataclass(frozen=True)
class Row:
    scenario: str
    policy: str
    episodes: int
    wins: int
    mean_return: float
    mean_length: float
    dealt_per_agent: float
    taken_per_agent: float
    timeouts: int
    seconds: float


def wilson(wins: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (95% by default)."""
    if n == 0:
        return 0.0, 1.0
    p = wins / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def fingerprint(scenario: str, policy_name: str, episodes: int, seed: int = 0) -> Row:
    """Play `episodes` episodes of `policy_name` on `scenario`, every env the same number of them."""
    from smaclite_dsr.envs import make_vec_env
    from smaclite_dsr.envs.policies import POLICIES, RandomPolicy

    t0 = time.perf_counter()
    n_envs = min(episodes, MAX_ENVS)
    quota = np.full(n_envs, episodes // n_envs)
    quota[: episodes % n_envs] += 1
    env = make_vec_env(scenario, n_envs, seed=seed)
    cls = POLICIES[policy_name]
    policy = cls(seed) if cls is RandomPolicy else cls()
    env.reset()
    A = env.n_agents
    done = np.zeros(n_envs, dtype=np.int64)
    dealt, taken = np.zeros(n_envs), np.zeros(n_envs)
    agents = (env.agent_type_ids() >= 0).sum(axis=1)
    records: list[tuple[dict, float, float]] = []
    while (done < quota).any():
        before = env.get_health().copy()
        _, terminated, infos = env.step(policy(env))
        after = env.get_health().copy()
        for e in np.flatnonzero(terminated):
            after[e] = infos[e]["final_health"]
        drop = np.maximum(before - after, 0.0)
        dealt += drop[:, A:].sum(axis=1)
        taken += drop[:, :A].sum(axis=1)
        for e in np.flatnonzero(terminated):
            if done[e] < quota[e]:
                records.append((infos[e]["episode"], dealt[e] / agents[e], taken[e] / agents[e]))
                done[e] += 1
            dealt[e] = taken[e] = 0.0
        if terminated.any():  # the new episodes' team sizes (dynamic teams draw them)
            agents = np.where(terminated, (env.agent_type_ids() >= 0).sum(axis=1), agents)
    env.close()
    eps = [r[0] for r in records]
    return Row(scenario, policy_name, len(eps), sum(bool(ep["battle_won"]) for ep in eps),
               float(np.mean([ep["return"] for ep in eps])), float(np.mean([ep["length"] for ep in eps])),
               float(np.mean([r[1] for r in records])), float(np.mean([r[2] for r in records])),
               sum(bool(ep["episode_limit"]) for ep in eps), time.perf_counter() - t0)


def _task(args: tuple[str, str, int, int]) -> Row:
    return fingerprint(*args)


def markdown(rows: list[Row]) -> str:
    lines = ["| map | policy | win (95% CI) | return | length | dealt / agent | taken / agent | timeouts |",
             "|---|---|---|--:|--:|--:|--:|--:|"]
    for r in rows:
        lo, hi = wilson(r.wins, r.episodes)
        lines.append(f"| {r.scenario} | {r.policy} | {r.wins / r.episodes:.2f} ({lo:.2f}-{hi:.2f}) | "
                     f"{r.mean_return:.2f} | {r.mean_length:.1f} | {r.dealt_per_agent:.0f} | "
                     f"{r.taken_per_agent:.0f} | {r.timeouts / r.episodes:.2f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--maps", nargs="*", default=DEFAULT_MAPS, help="scenario names (default: every combat map)")
    p.add_argument("--policies", nargs="*", default=DEFAULT_POLICIES,
                   help="policies to play (kite only on %s)" % ", ".join(sorted(KITE_MAPS)))
    p.add_argument("--episodes", type=int, default=200, help="episodes per map and policy (default: 200)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1), help="processes (default: 2)")
    a = p.parse_args(argv)
    from smaclite_dsr.envs.policies import POLICIES

    bad = [x for x in a.policies if x not in POLICIES]
    if bad:
        p.error(f"--policies: unknown {bad}; known: {', '.join(POLICIES)}")
    if a.episodes < 1:
        p.error(f"--episodes must be at least 1, got {a.episodes}")
    tasks = [(m, pol, a.episodes, a.seed) for m in a.maps for pol in a.policies
             if pol != "kite" or m in KITE_MAPS]
    t0 = time.perf_counter()
    if a.workers > 1:
        with ProcessPoolExecutor(a.workers) as pool:
            rows = list(pool.map(_task, tasks))
    else:
        rows = [_task(t) for t in tasks]
    print(markdown(rows))
    print(f"\n{a.episodes} episodes per row, seed {a.seed}; {a.workers} process(es), "
          f"{time.perf_counter() - t0:.0f} s wall, {sum(r.seconds for r in rows):.0f} s of play")


if __name__ == "__main__":
    main()
