"""The TorchRL env and BenchMARL against the package's own paths, on one machine, side by side.

    python benchmarks/bench_torchrl.py                         # env rates at 1, 8, 32 envs; MAPPO on 3m both ways
    python benchmarks/bench_torchrl.py --env-only --scenario 8m_vs_9m --n-envs 32
    python benchmarks/bench_torchrl.py --train-only --train-steps 12000

Needs the benchmarl extra (pip install torch==2.13.0 -e ".[benchmarl]").

1. Env steps per second (summed over envs) of `TorchRLEnv` against the `VecEnv` under it, same scenario,
   n_envs and seed, the same uniform random available actions drawn with numpy from each step's mask;
   the TorchRL loop goes through `step_and_maybe_reset`, the path of TorchRL's collectors (step, then
   the partial reset of finished envs). The goal: at 32 envs at least 0.7 of `VecEnv`'s rate.
2. MAPPO on 3m: BenchMARL's (its collector, GAE, PPO loss) against `smaclite-train 3m mappo`, settings
   matched where the two can be: 10 envs, gamma 0.99, lr 3e-4, clip 0.2, entropy 0.001, 4 epochs over
   the whole batch per update, a GRU actor 64 wide and a critic on the state. What cannot be matched:
   the package collects 10 whole episodes per update, BenchMARL a fixed 600 frames (10 envs x 60 steps,
   3m's episode limit); both critics are MLPs on the state (the package's with the agent's id), but
   BenchMARL estimates advantages by GAE (lambda 0.9), the package by 5-step returns (`q_nstep`). Both are timed
   from after their first update over the same number of env steps, testing, logging and checkpoints
   off; BenchMARL's rate is frames over its collection plus training time.

Prints the cores it used (torch threads, the process's CPU affinity) and CPU-seconds as well as wall
time: on a shared machine the per-CPU-second rate moves less. Not a test.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_ppo import train_speed  # noqa: E402
from benchmarl.algorithms import MappoConfig  # noqa: E402
from benchmarl.experiment import Experiment, ExperimentConfig  # noqa: E402
from benchmarl.experiment.callback import Callback  # noqa: E402
from benchmarl.models.gru import GruConfig  # noqa: E402
from benchmarl.models.mlp import MlpConfig  # noqa: E402

from smaclite_dsr.adapters.benchmarl_task import SmacliteTask  # noqa: E402
from smaclite_dsr.envs import make_vec_env  # noqa: E402
from smaclite_dsr.envs.torchrl_env import TorchRLEnv  # noqa: E402


def random_actions(avail: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    return (rng.random(avail.shape) * (avail > 0)).argmax(-1)


def vecenv_rate(scenario: str, n_envs: int, steps: int, seed: int = 0) -> tuple[float, float]:
    """(env steps per wall second, per CPU second) of the VecEnv alone."""
    env = make_vec_env(scenario, n_envs, seed=seed)
    env.reset()
    rng = np.random.default_rng(seed)
    n = max(1, steps // n_envs)
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(n):
        env.get_obs(), env.get_state()
        env.step(random_actions(env.get_avail_actions(), rng))
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    env.close()
    return n * n_envs / wall, n * n_envs / cpu


def torchrl_rate(scenario: str, n_envs: int, steps: int, seed: int = 0) -> tuple[float, float]:
    """(env steps per wall second, per CPU second) through TorchRLEnv.step_and_maybe_reset."""
    env = TorchRLEnv(scenario, n_envs=n_envs, seed=seed)
    td = env.reset()
    rng = np.random.default_rng(seed)
    n = max(1, steps // n_envs)
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(n):
        td.set(("agents", "action"), torch.from_numpy(random_actions(td.get(("agents", "action_mask")).numpy(), rng)))
        _, td = env.step_and_maybe_reset(td)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    env.close()
    return n * n_envs / wall, n * n_envs / cpu


class Marks(Callback):
    """(wall, CPU) times at every batch BenchMARL collects."""

    def __init__(self):
        super().__init__()
        self.marks: list[tuple[float, float]] = []

    def on_batch_collected(self, batch):
        self.marks.append((time.perf_counter(), time.process_time()))


def benchmarl_mappo(member: str, steps: int, threads: int) -> dict:
    """BenchMARL's MAPPO on a task: frames per second between the second and the last collected batch
    (so the first update, a warm-up, and the set-up are out), marked by a BenchMARL callback."""
    torch.set_num_threads(threads)
    frames = 600
    iters = 2 + max(1, steps // frames)
    cfg = ExperimentConfig.get_from_yaml()
    cfg.loggers, cfg.render, cfg.evaluation, cfg.create_json = [], False, False, False
    cfg.checkpoint_interval, cfg.checkpoint_at_end = 0, False
    cfg.max_n_frames, cfg.max_n_iters = None, iters
    cfg.on_policy_collected_frames_per_batch, cfg.on_policy_n_envs_per_worker = frames, 10
    cfg.on_policy_n_minibatch_iters, cfg.on_policy_minibatch_size = 4, frames
    cfg.lr, cfg.gamma, cfg.clip_grad_val = 3e-4, 0.99, 10.0
    algo = MappoConfig.get_from_yaml()
    algo.clip_epsilon, algo.entropy_coef = 0.2, 0.001
    actor = GruConfig.get_from_yaml()
    actor.hidden_size = 64
    critic = MlpConfig.get_from_yaml()
    critic.num_cells = [64, 64]
    marks = Marks()
    with tempfile.TemporaryDirectory() as tmp:
        cfg.save_folder = tmp
        exp = Experiment(task=SmacliteTask[member].get_task(), algorithm_config=algo, model_config=actor,
                         critic_model_config=critic, seed=0, config=cfg, callbacks=[marks])
        exp.run()
    (w1, c1), (w2, c2) = marks.marks[1], marks.marks[-1]
    timed = (len(marks.marks) - 2) * frames
    return {"rate": timed / (w2 - w1), "cpu_rate": timed / (c2 - c1), "timed": timed,
            "iters": len(marks.marks) - 2, "seconds": w2 - w1}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenario", action="append",
                   help="env-rate scenarios (default: 3m, 8m_vs_9m, lbf-10x10-4p-2f-coop)")
    p.add_argument("--n-envs", type=int, action="append", help="env counts (default: 1, 8, 32)")
    p.add_argument("--steps", type=int, default=6000, help="env steps per env-rate measurement (summed over envs)")
    p.add_argument("--repeats", type=int, default=3, help="alternating measurements of each env rate (best kept)")
    p.add_argument("--train-steps", type=int, default=6000, help="timed env steps of each MAPPO run")
    p.add_argument("--threads", type=int, default=1, help="torch threads of the MAPPO runs")
    p.add_argument("--env-only", action="store_true")
    p.add_argument("--train-only", action="store_true")
    args = p.parse_args()
    affinity = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    print(f"cores: {affinity} available to this process, torch threads {torch.get_num_threads()} (env rates), "
          f"{args.threads} (MAPPO runs); load average {os.getloadavg()[0]:.1f}")
    if not args.train_only:
        print(f"env steps/s (summed over envs), uniform random available actions, best of {args.repeats} alternating "
              "runs; wall | per CPU-second")
        for scenario in args.scenario or ["3m", "8m_vs_9m", "lbf-10x10-4p-2f-coop"]:
            for n in args.n_envs or [1, 8, 32]:
                steps = args.steps if n > 1 else max(500, args.steps // 6)
                runs = [(vecenv_rate(scenario, n, steps), torchrl_rate(scenario, n, steps))
                        for _ in range(args.repeats)]
                (v_w, v_c), (tr_w, tr_c) = (tuple(max(r[k][j] for r in runs) for j in (0, 1)) for k in (0, 1))
                print(f"  {scenario:<22} n_envs {n:>3}: VecEnv {v_w:8.0f} | {v_c:8.0f}   TorchRLEnv {tr_w:8.0f} | "
                      f"{tr_c:8.0f}   ratio {tr_w / v_w:.2f} | {tr_c / v_c:.2f}")
    if not args.env_only:
        print(f"MAPPO on 3m, {args.train_steps} timed env steps after the first update, torch threads {args.threads}")
        r = train_speed("3m", "mappo", args.train_steps, [], args.threads, None)
        print(f"  smaclite-train 3m mappo: {r['steps_per_s']:8.1f} env-steps/s ({r['steps_per_cpu_s']:.1f} per "
              f"CPU-second; {r['steps']} steps, {r['updates']} updates in {r['seconds']:.1f} s, updates "
              f"{100 * r['learn_s'] / r['seconds']:.0f}%)")
        b = benchmarl_mappo("MAP_3M", args.train_steps, args.threads)
        print(f"  BenchMARL MAPPO on SmacliteTask.MAP_3M: {b['rate']:8.1f} env-steps/s ({b['cpu_rate']:.1f} per "
              f"CPU-second; {b['timed']} frames, {b['iters']} iterations in {b['seconds']:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
