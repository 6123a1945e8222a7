"""Training speed and the learner's arithmetic: env steps per second of the whole loop (collection plus
learning), and per learner update its counted FLOPs, achieved GFLOP/s and their share of this machine's
matmul peak, so "how far is the update from the limit" is a number, not a guess.

    python benchmarks/bench_train.py                         # QMIX, paper settings, LBF 10x10-4p-2f-coop and 8m_vs_9m
    python benchmarks/bench_train.py --trainer vdn --steps 5000 --scenario 5m_vs_6m
    python benchmarks/bench_train.py --trainer im_qatten --scenario dt-sz --steps 300  # combat/dynamic-team maps only
    python benchmarks/bench_train.py --trainer mappo --scenario lbf-10x10-4p-2f-coop --steps 2000
    python benchmarks/bench_train.py --trainer qmix --scenario 8m_vs_9m --flops-only --threads 2
    python benchmarks/bench_train.py --epymarl-defaults      # EPyMARL's qmix.yaml network (MLP, hidden 64)
    python benchmarks/bench_train.py --scenario 3s_vs_5z --compare-precision --flops-only   # float32 vs bfloat16

Every trainer works (qmix, vdn, iql, mappo, ippo, im_qatten), with its trainers/<trainer>.yaml. Each
measurement first runs until the replay buffer holds `batch_size` episodes (learning has started),
then times `--steps` more env steps of the full loop (acting, env steps, recording, learner updates as
the trainer schedules them; logging, testing and checkpoints off) and the time spent in its updates.
It also times the env alone (as many envs, uniform random actions), so the learner's share is visible.

Then, on the run's own buffer, it samples one batch exactly as the loop does and counts the FLOPs of
one `learner.train(batch, episode)` call (forward, backward, optimiser) with torch's FlopCounterMode,
which counts matmul-like ops only (mm, addmm, bmm, conv, sdpa; the GRU decomposes into mm/addmm on
CPU, einsum into bmm): elementwise work, softmaxes and the optimiser's own arithmetic are not in the
count but are in the time, so the GFLOP/s is a lower bound on the matmuls' own rate. It prints the
batch's padded T and mean episode length (the batch is cut to its longest episode; the update skips
most of the padding, `--set skip_padding=false` runs the plain padded one for comparison), then times
`--updates` calls on that batch after one warm-up. The peaks are square matmuls in float32 and in
bfloat16 (oneDNN's, which accumulates in float32), best of several, at one thread and at all cores,
measured once per invocation; the update's rate is given as a share of the float32 peak and, under
`--set precision=bfloat16` (its products in bfloat16, `learners/precision.py`), of the bfloat16 one too.
With `--compare-precision` it also builds the learner in float32 and in bfloat16 from the same weights
and times their updates on that batch alternately, `--updates` rounds, best of each: the speed-up of
`precision: bfloat16` measured where a host's slow spells hit both alike (separate invocations on a
shared host can differ by 1.5x).
Not a test: numbers depend on the machine and its load.
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np
import torch
from torch.utils.flop_counter import FlopCounterMode

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from smaclite_dsr.envs import make_vec_env  # noqa: E402
from smaclite_dsr.learners.registry import LEARNERS  # noqa: E402
from smaclite_dsr.train.config import parse_set, resolve_config  # noqa: E402
from smaclite_dsr.train.loop import Run, resolve_sight  # noqa: E402


def count_flops(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> tuple[int, Any]:
    """(FLOPs counted by FlopCounterMode while `fn(*args, **kwargs)` runs, including any backward it
    calls; its result). A multiply-add counts 2."""
    with FlopCounterMode(display=False) as counter:
        out = fn(*args, **kwargs)
    return int(counter.get_total_flops()), out


PEAK_N, PEAK_REPS = 1024, 10
"""The peak's matmul: PEAK_N x PEAK_N, best of PEAK_REPS (float32: about 25 ms each at one thread here)."""


def matmul_peak(n: int = PEAK_N, reps: int = PEAK_REPS, dtype: torch.dtype = torch.float32) -> dict[int, float]:
    """GFLOP/s of an n x n matmul in `dtype` (best of `reps`), at 1 thread and at os.cpu_count() threads.
    Leaves torch's thread count as it found it."""
    threads0 = torch.get_num_threads()
    a, b = torch.randn(n, n).to(dtype), torch.randn(n, n).to(dtype)
    out = torch.empty(n, n, dtype=dtype)
    peak = {}
    for threads in sorted({1, os.cpu_count() or 1}):
        torch.set_num_threads(threads)
        torch.mm(a, b, out=out)  # warm-up
        best = float("inf")
        for _ in range(reps):
            t0 = time.perf_counter()
            torch.mm(a, b, out=out)
            best = min(best, time.perf_counter() - t0)
        peak[threads] = 2 * n ** 3 / best / 1e9
    torch.set_num_threads(threads0)
    return peak


def update_cost(run: Run, timed: int) -> dict:
    """Counted FLOPs and seconds of one learner update on a batch sampled as `Run.learn` samples it."""
    cfg, learner = run.cfg, run.learner
    batch = run.buffer.sample(cfg.algo.batch_size, run.rng, run.device)
    episode = run.counters.episodes
    flops, _ = count_flops(learner.train, batch, episode)
    learner.train(batch, episode)  # warm-up, outside the counter
    t0 = time.perf_counter()
    for _ in range(timed):
        learner.train(batch, episode)
    seconds = (time.perf_counter() - t0) / timed
    lengths = batch.filled.sum(1)
    return {"flops": flops, "update_s": seconds, "batch": batch.batch_size, "padded_t": batch.max_t,
            "mean_len": float(lengths.mean())}


def env_only(scenario: str, n_envs: int, steps: int, seed: int = 0) -> float:
    """Env steps per second (summed over the run's `n_envs` envs) with uniform random available actions."""
    env = make_vec_env(scenario, n_envs, seed=seed)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    rounds = max(1, steps // n_envs)
    t0 = time.perf_counter()
    for _ in range(rounds):
        avail = env.get_avail_actions()
        env.get_obs(), env.get_state()
        actions = (rng.random(avail.shape) * (avail > 0)).argmax(-1)
        env.step(actions)
    rate = rounds * n_envs / (time.perf_counter() - t0)
    env.close()
    return rate


def precision_race(run: Run, rounds: int) -> dict[str, float]:
    """Best seconds of one update in float32 and in bfloat16 on one batch, from the run's weights,
    alternating the two `rounds` times after a warm-up of each."""
    cfg = run.cfg
    batch = run.buffer.sample(cfg.algo.batch_size, run.rng, run.device)
    info, state = run.env.get_env_info(), run.learner.state_dict()
    learners = {}
    for precision in ("float32", "bfloat16"):
        learner = LEARNERS[cfg.learner].cls.from_env_info(cfg.algo, info, run.device, precision)
        learner.load_state_dict(state)
        learner.train(batch, run.counters.episodes)  # warm-up
        learners[precision] = learner
    best = {p: float("inf") for p in learners}
    for _ in range(rounds):
        for precision, learner in learners.items():
            t0 = time.perf_counter()
            learner.train(batch, run.counters.episodes)
            best[precision] = min(best[precision], time.perf_counter() - t0)
    return best


def train_speed(scenario: str, trainer: str, steps: int, sets: list[str], threads: int, updates: int,
                race: bool = False) -> dict:
    """Steps 0 skips the timed loop (only the warm-up that fills the buffer, then the update's cost)."""
    overrides = parse_set(["test_interval=1000000000", "log_interval=1000000000", "save_interval=1000000000",
                           "test_episodes=1", "test_parallel_envs=1", "save_buffer=false", *sets])
    cfg = resolve_sight(resolve_config(scenario, trainer, overrides, {"torch_threads": threads}))
    with tempfile.TemporaryDirectory() as tmp:
        run = Run(dataclasses.replace(cfg, t_max=10**12), Path(tmp) / "run", tensorboard=False)
        # each run.train call ends with a test and a checkpoint: not part of the loop's pace
        run.test, run.save = (lambda: {}), (lambda: None)  # type: ignore[method-assign]
        # warm-up: until the buffer can sample a batch (learner updates from then on)
        run.cfg = dataclasses.replace(cfg, t_max=1)
        while not run.buffer.can_sample(cfg.algo.batch_size):
            run.cfg = dataclasses.replace(cfg, t_max=run.counters.t_env + 50)
            run.train(progress=False)
        t_start, updates_start, episodes_start = run.counters.t_env, run.counters.updates, run.counters.episodes
        result: dict[str, Any] = {}
        if steps > 0:
            learn_s, learn = [0.0], run.learn

            def timed_learn() -> None:
                t = time.perf_counter()
                learn()
                learn_s[0] += time.perf_counter() - t

            run.learn = timed_learn  # type: ignore[method-assign]
            run.cfg = dataclasses.replace(cfg, t_max=t_start + steps)
            t0 = time.perf_counter()
            run.train(progress=False)
            dt = time.perf_counter() - t0
            run.learn = learn  # type: ignore[method-assign]
            result = {"steps_per_s": (run.counters.t_env - t_start) / dt,
                      "updates": run.counters.updates - updates_start, "seconds": dt,
                      "episodes": run.counters.episodes - episodes_start, "learn_s": learn_s[0]}
        result.update(update_cost(run, updates))
        if race:
            result["race"] = precision_race(run, updates)
        result["threads"], result["n_envs"] = torch.get_num_threads(), run.n_envs
        run.close()
    return result


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenario", action="append", help="scenario(s) (default: lbf-10x10-4p-2f-coop and 8m_vs_9m)")
    p.add_argument("--trainer", default="qmix", help="qmix, vdn, iql, mappo, ippo or im_qatten (combat maps)")
    p.add_argument("--steps", type=int, default=4000, help="timed env steps per scenario")
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    p.add_argument("--updates", type=int, default=3, help="timed learner updates for the GFLOP/s (after one warm-up)")
    p.add_argument("--compare-precision", action="store_true",
                   help="also time float32 and bfloat16 updates alternately on the same batch")
    p.add_argument("--flops-only", action="store_true",
                   help="only the update's FLOPs and GFLOP/s: skip the timed loop and the env-alone timing")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override (repeatable)")
    p.add_argument("--epymarl-defaults", action="store_true",
                   help="EPyMARL's qmix.yaml agent network instead of the paper's (agent mlp, hidden_dim 64)")
    args = p.parse_args()
    scenarios = args.scenario or ["lbf-10x10-4p-2f-coop", "8m_vs_9m"]
    sets = list(args.set) + (["agent=mlp", "hidden_dim=64"] if args.epymarl_defaults else [])
    label = ("EPyMARL qmix.yaml network (MLP 64)" if args.epymarl_defaults
             else f"paper settings (trainers/{args.trainer}.yaml)")
    print(f"{args.trainer} training speed, {label}, torch threads {args.threads} of {os.cpu_count()} cores"
          + ("" if args.flops_only else f", {args.steps} timed steps")
          + (f", --set {' '.join(args.set)}" if args.set else ""))
    peak, peak16 = matmul_peak(), matmul_peak(dtype=torch.bfloat16)
    all_cores = os.cpu_count() or 1
    for name, p in (("float32", peak), ("bfloat16", peak16)):
        print(f"  matmul peak ({name} {PEAK_N}x{PEAK_N}, best of {PEAK_REPS}): 1 thread {p[1]:.1f} GFLOP/s"
              + (f", {all_cores} threads {p[all_cores]:.1f} GFLOP/s" if all_cores > 1 else ""))
    bf16 = any(s.replace(" ", "") == "precision=bfloat16" for s in args.set)
    for scenario in scenarios:
        steps = 0 if args.flops_only else args.steps
        try:
            r = train_speed(scenario, args.trainer, steps, sets, args.threads, max(args.updates, 1),
                            args.compare_precision)
        except ValueError as exc:  # e.g. im_qatten on a map without the entity view
            sys.exit(f"bench_train: {args.trainer} on {scenario}: {exc}")
        threads = f"{r['threads']} thread" + ("s" if r["threads"] > 1 else "")
        if steps:
            env_rate = env_only(scenario, r["n_envs"], min(args.steps, 3000))
            share = r["learn_s"] / r["seconds"]
            envs = f"{r['n_envs']} env" + ("s" if r["n_envs"] > 1 else "")
            print(f"  {scenario:<24} training {r['steps_per_s']:8.1f} env-steps/s  ({r['updates']} updates, "
                  f"{r['episodes']} episodes in {r['seconds']:.1f} s, "
                  f"{1000 * r['seconds'] / max(r['episodes'], 1):.0f} ms per episode; updates {100 * share:.0f}% "
                  f"of it)  |  env alone {env_rate:8.1f} steps/s ({envs})  [{threads}]")
            if not r["updates"]:
                print(f"  {'':<24} (no learner update in the timed steps: raise --steps)")
        gflops = r["flops"] / r["update_s"] / 1e9
        ratio = f"{100 * gflops / peak[1]:.1f}% of the 1-thread float32 peak"
        if r["threads"] > 1:
            ratio += f", {100 * gflops / peak[all_cores]:.1f}% of the {all_cores}-thread float32 peak"
        if bf16:
            ratio += f"; {100 * gflops / peak16[1 if r['threads'] == 1 else all_cores]:.1f}% of the bfloat16 peak"
        print(f"  {scenario:<24} update {r['flops'] / 1e9:7.3f} GFLOP (batch {r['batch']}, padded T {r['padded_t']}, "
              f"mean length {r['mean_len']:.1f}: {100 * r['mean_len'] / r['padded_t']:.0f}% real steps), "
              f"{1000 * r['update_s']:.0f} ms -> {gflops:.2f} GFLOP/s = {ratio}  [{threads}]")
        if "race" in r:
            f32, b16 = r["race"]["float32"], r["race"]["bfloat16"]
            print(f"  {scenario:<24} update float32 {1000 * f32:.0f} ms, bfloat16 {1000 * b16:.0f} ms: "
                  f"{f32 / b16:.2f}x (best of {max(args.updates, 1)} alternations on one batch)  [{threads}]")
    return 0


if __name__ == "__main__":
    sys.exit(main())
