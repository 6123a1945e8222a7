"""Training speed of the PPO family: env steps per second of the full loop (collection plus learning).

    python benchmarks/bench_ppo.py                          # MAPPO, paper settings, LBF 10x10-4p-2f-coop and 8m_vs_9m
    python benchmarks/bench_ppo.py --trainer ippo --scenario lbf-8x8-2p-2f-coop --steps 20000
    python benchmarks/bench_ppo.py --dsr 2,4,6,8,10 --scenario lbf-10x10-4p-2f-coop
    python benchmarks/bench_ppo.py --set overlap_collection=true     # rounds collected while the learner updates

The paper's settings (tables C.4 / C.5 via trainers/<trainer>.yaml): 10 envs in lock-step (EPyMARL's
parallel runner), one PPO update (4 full-batch epochs) per round of 10 episodes, GRU actor 64 wide.
Each measurement runs one warm-up round, then times `--steps` more env steps of the loop (acting, env
steps, recording, updates; testing, logging and checkpoints off), and reports the learner's share from
the time spent in updates (with `overlap_collection` the updates run while the next round is
collected, so that share no longer adds up with collection to the whole). It also times the env alone
(10 envs, uniform random actions). Not a test: numbers depend on the machine and its load (on a
shared machine, the per-CPU-second rate moves less).
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from smaclite_dsr.envs import make_vec_env  # noqa: E402
from smaclite_dsr.sight import spec_from_cli  # noqa: E402
from smaclite_dsr.train.config import parse_set, resolve_config  # noqa: E402
from smaclite_dsr.train.loop import Run, resolve_sight  # noqa: E402


def env_only(scenario: str, n_envs: int, steps: int, seed: int = 0) -> float:
    """Env steps per second (summed over envs) with uniform random available actions."""
    env = make_vec_env(scenario, n_envs, seed=seed)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    for _ in range(max(1, steps // n_envs)):
        avail = env.get_avail_actions()
        env.get_obs(), env.get_state()
        env.step((rng.random(avail.shape) * (avail > 0)).argmax(-1))
    rate = max(1, steps // n_envs) * n_envs / (time.perf_counter() - t0)
    env.close()
    return rate


def train_speed(scenario: str, trainer: str, steps: int, sets: list[str], threads: int, dsr: str | None) -> dict:
    overrides = parse_set(["test_interval=1000000000", "log_interval=1000000000", "save_interval=1000000000",
                           "test_episodes=1", "test_parallel_envs=1", *sets])
    cfg = resolve_config(scenario, trainer, overrides, {"torch_threads": threads})
    if dsr:
        cfg = dataclasses.replace(cfg, sight=spec_from_cli(None, dsr, None, None, None, base=cfg.sight))
    cfg = resolve_sight(cfg)
    with tempfile.TemporaryDirectory() as tmp:
        run = Run(dataclasses.replace(cfg, t_max=10**12), Path(tmp) / "run", tensorboard=False)
        learn_time = [0.0]
        original_learn = run.learn

        def timed_learn() -> None:
            t = time.perf_counter()
            original_learn()
            learn_time[0] += time.perf_counter() - t

        run.learn = timed_learn  # type: ignore[method-assign]
        run.cfg = dataclasses.replace(cfg, t_max=1)  # warm-up: one round and its update
        run.train(progress=False)
        t_start, updates_start = run.counters.t_env, run.counters.updates
        learn_time[0] = 0.0
        run.cfg = dataclasses.replace(cfg, t_max=t_start + steps)
        t0, cpu0 = time.perf_counter(), time.process_time()
        run.train(progress=False)
        dt, cpu = time.perf_counter() - t0, time.process_time() - cpu0
        done = run.counters.t_env - t_start
        updates = run.counters.updates - updates_start
        episodes = run.counters.episodes
        run.close()
    return {"steps_per_s": done / dt, "steps_per_cpu_s": done / cpu, "updates": updates, "seconds": dt,
            "learn_s": learn_time[0],
            "episodes": episodes, "steps": done}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenario", action="append", help="scenario(s) (default: lbf-10x10-4p-2f-coop and 8m_vs_9m)")
    p.add_argument("--trainer", default="mappo")
    p.add_argument("--steps", type=int, default=10000, help="timed env steps per scenario")
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    p.add_argument("--dsr", metavar="D1,D2,..", help="train under DSR with these ranges")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override (repeatable)")
    args = p.parse_args()
    scenarios = args.scenario or ["lbf-10x10-4p-2f-coop", "8m_vs_9m"]
    print(f"{args.trainer} training speed, paper settings (trainers/{args.trainer}.yaml: 10 envs in lock-step, "
          f"4 epochs per 10 episodes), torch threads {args.threads}, {args.steps} timed steps"
          + (f", DSR {args.dsr}" if args.dsr else "") + (f", --set {' '.join(args.set)}" if args.set else ""))
    for scenario in scenarios:
        env_rate = env_only(scenario, 10, min(args.steps, 5000))
        r = train_speed(scenario, args.trainer, args.steps, args.set, args.threads, args.dsr)
        share = r["learn_s"] / r["seconds"]
        print(f"  {scenario:<24} training {r['steps_per_s']:8.1f} env-steps/s "
              f"({r['steps_per_cpu_s']:.1f} per CPU-second"
              f" of this process)  ({r['steps']} steps, {r['updates']} "
              f"updates in {r['seconds']:.1f} s; updates {100 * share:.0f}% of it, "
              f"{1000 * r['learn_s'] / max(r['updates'], 1):.0f} ms each)  |  env alone (10 envs) {env_rate:8.1f} "
              f"steps/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
