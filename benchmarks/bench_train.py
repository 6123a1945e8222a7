"""Training speed: env steps per second of value-based training (collection plus learning).

    python benchmarks/bench_train.py                         # QMIX, paper settings, LBF 10x10-4p-2f-coop and 8m_vs_9m
    python benchmarks/bench_train.py --trainer vdn --steps 5000 --scenario 5m_vs_6m
    python benchmarks/bench_train.py --epymarl-defaults      # EPyMARL's qmix.yaml network (MLP, hidden 64)

Each measurement first runs until the replay buffer holds `batch_size` episodes (learning has
started: one update per episode from then on), then times `--steps` more env steps of the full loop
(acting, env steps, recording, one learner update per episode, logging off). It also times the env
alone with uniform random actions, so the learner's share is visible. Not a test: numbers depend
on the machine and its load.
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
from smaclite_dsr.train import parse_set, resolve_config, resolve_sight  # noqa: E402
from smaclite_dsr.train.loop import Run  # noqa: E402


def env_only(scenario: str, steps: int, seed: int = 0) -> float:
    env = make_vec_env(scenario, 1, seed=seed)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    for _ in range(steps):
        avail = env.get_avail_actions()
        env.get_obs(), env.get_state()
        actions = (rng.random(avail.shape) * (avail > 0)).argmax(-1)
        env.step(actions)
    rate = steps / (time.perf_counter() - t0)
    env.close()
    return rate


def train_speed(scenario: str, trainer: str, steps: int, sets: list[str], threads: int) -> dict:
    overrides = parse_set(["test_interval=1000000000", "log_interval=1000000000", "save_interval=1000000000",
                           "test_episodes=1", "test_parallel_envs=1", "save_buffer=false", *sets])
    cfg = resolve_sight(resolve_config(scenario, trainer, overrides, {"torch_threads": threads}))
    with tempfile.TemporaryDirectory() as tmp:
        run = Run(dataclasses.replace(cfg, t_max=10**12), Path(tmp) / "run", tensorboard=False)
        # warm-up: until the buffer can sample a batch (one learner update per episode from then on)
        run.cfg = dataclasses.replace(cfg, t_max=1)
        while not run.buffer.can_sample(cfg.algo.batch_size):
            run.cfg = dataclasses.replace(cfg, t_max=run.counters.t_env + 50)
            run.train(progress=False)
        t_start, updates_start = run.counters.t_env, run.counters.updates
        run.cfg = dataclasses.replace(cfg, t_max=t_start + steps)
        t0 = time.perf_counter()
        run.train(progress=False)
        dt = time.perf_counter() - t0
        done = run.counters.t_env - t_start
        updates = run.counters.updates - updates_start
        run.close()
    return {"steps_per_s": done / dt, "updates": updates, "seconds": dt, "episodes": updates}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenario", action="append", help="scenario(s) (default: lbf-10x10-4p-2f-coop and 8m_vs_9m)")
    p.add_argument("--trainer", default="qmix")
    p.add_argument("--steps", type=int, default=4000, help="timed env steps per scenario")
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override (repeatable)")
    p.add_argument("--epymarl-defaults", action="store_true",
                   help="EPyMARL's qmix.yaml agent network instead of the paper's (agent mlp, hidden_dim 64)")
    args = p.parse_args()
    scenarios = args.scenario or ["lbf-10x10-4p-2f-coop", "8m_vs_9m"]
    sets = list(args.set) + (["agent=mlp", "hidden_dim=64"] if args.epymarl_defaults else [])
    label = "EPyMARL qmix.yaml network (MLP 64)" if args.epymarl_defaults else "paper settings (GRU 128, table C.1)"
    print(f"{args.trainer} training speed, {label}, torch threads {args.threads}, {args.steps} timed steps"
          + (f", --set {' '.join(args.set)}" if args.set else ""))
    for scenario in scenarios:
        env_rate = env_only(scenario, min(args.steps, 3000))
        r = train_speed(scenario, args.trainer, args.steps, sets, args.threads)
        print(f"  {scenario:<24} training {r['steps_per_s']:8.1f} env-steps/s  ({r['updates']} updates in "
              f"{r['seconds']:.1f} s, {1000 * r['seconds'] / max(r['updates'], 1):.0f} ms per episode)  |  "
              f"env alone {env_rate:8.1f} steps/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
