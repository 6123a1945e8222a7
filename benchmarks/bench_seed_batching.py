"""Would K seeds in one process (weights stacked along a seed axis, one batched product for all seeds)
train a cell faster than solo runs, one a core? The two parts of a recurrent Q-learning update, timed
both ways on this machine, at the shapes of the flagship QMIX update (lbf-10x10-4p-4f-coop, paper
settings: 32 episodes x 4 agents = 128 rows, 51 steps, inputs 34, GRU hidden 64, 6 actions):

1. Its matrix products alone: one seed's `mm` at one thread, against the K seeds' `bmm` at one thread
   and at every core, each as a share of that thread count's float32 matmul peak. This is the most
   batching can give: the per-call cost it saves is what separates a product's rate from the peak.
2. The agents' forward and backward as the update runs it (fc1, GRU over the steps, fc2; online with
   gradients, target without): K solo `nn.GRU` calls (torch's own recurrence) against one stacked
   recurrence written with batched products (`torch.baddbmm` a step, autograd through the gates).

    python benchmarks/bench_seed_batching.py                  # K = 5, every thread count up to the cores
    python benchmarks/bench_seed_batching.py --seeds 3 --rows 96 --steps 61
    python benchmarks/bench_seed_batching.py --device cuda    # where a GPU is lent

A stacked update pays only if (2) runs K seeds in less time than K solo recurrences on one thread
each take on 1/threads of the cores: "solo runs, one a core" below is K solo recurrences' time divided
by the group's thread count (solo processes side by side on the cores the group takes, each on its
own; with one thread, groups run side by side, one a core, as `sweep --workers` arranges them). The
last line puts the products' own time (4 passes of each: online forward, its backward twice, target
forward, at the batched rates of part 1) beside what a 1.8x faster cell would leave the whole
recurrence. Not a test: numbers depend on the machine and its load; it prints what it used.
"""
from __future__ import annotations

import argparse
import os
import time
from typing import Callable

import torch
from torch import nn
from torch.nn import functional as F


def best_ms(fn: Callable[[], object], reps: int, sync: Callable[[], None]) -> float:
    """Best of `reps` calls, in milliseconds, after two warm-ups."""
    for _ in range(2):
        fn()
    sync()
    best = float("inf")
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        sync()
        best = min(best, time.perf_counter() - t0)
    return best * 1000


def peak_gflops(device: str, sync: Callable[[], None]) -> float:
    a, b = torch.randn(1024, 1024, device=device), torch.randn(1024, 1024, device=device)
    return 2 * 1024 ** 3 / best_ms(lambda: a @ b, 10, sync) * 1000 / 1e9


def products(rows: int, steps: int, d_in: int, hidden: int, actions: int) -> list[tuple[str, int, int, int]]:
    """The update's products as (name, M, K, N): fc1 and the GRU's input projection over every step at
    once, the recurrence's hidden projection once a step, fc2 over every step."""
    return [("fc1", rows * steps, d_in, hidden), ("gru input", rows * steps, hidden, 3 * hidden),
            ("gru hidden (a step)", rows, hidden, 3 * hidden), ("fc2", rows * steps, hidden, actions)]


def solo_recurrence(k: int, rows: int, steps: int, d_in: int, hidden: int, actions: int, device: str):
    fc1, gru, fc2 = nn.Linear(d_in, hidden), nn.GRU(hidden, hidden, batch_first=True), nn.Linear(hidden, actions)
    for m in (fc1, gru, fc2):
        m.to(device)
    x = torch.randn(rows, steps, d_in, device=device)

    def run() -> None:
        for _ in range(k):
            q = fc2(gru(F.relu(fc1(x)))[0])
            with torch.no_grad():
                fc2(gru(F.relu(fc1(x)))[0])
            q.square().mean().backward()
    return run


def stacked_recurrence(k: int, rows: int, steps: int, d_in: int, hidden: int, actions: int, device: str):
    def weight(*shape: int) -> torch.Tensor:
        return (torch.randn(k, *shape, device=device) / shape[0] ** 0.5).requires_grad_()

    w1, b1, w_ih, b_ih = weight(d_in, hidden), weight(1, hidden), weight(hidden, 3 * hidden), weight(1, 3 * hidden)
    w_hh, b_hh, w2, b2 = weight(hidden, 3 * hidden), weight(1, 3 * hidden), weight(hidden, actions), weight(1, actions)
    x = torch.randn(k, steps, rows, d_in, device=device)  # time-major within each seed

    def net() -> torch.Tensor:
        gi = torch.baddbmm(b_ih, F.relu(torch.baddbmm(b1, x.view(k, -1, d_in), w1)), w_ih).view(k, steps, rows, -1)
        h, out = torch.zeros(k, rows, hidden, device=device), []
        for t in range(steps):
            gh, g = torch.baddbmm(b_hh, h, w_hh), gi[:, t]
            rz = torch.sigmoid(g[..., :2 * hidden] + gh[..., :2 * hidden])
            n = torch.tanh(g[..., 2 * hidden:] + rz[..., :hidden] * gh[..., 2 * hidden:])
            h = n + rz[..., hidden:] * (h - n)
            out.append(h)
        return torch.baddbmm(b2, torch.stack(out, 1).view(k, -1, hidden), w2)

    def run() -> None:
        q = net()
        with torch.no_grad():
            net()
        q.square().mean().backward()
    return run


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seeds", type=int, default=5, help="K, the seeds of a cell (default 5)")
    p.add_argument("--rows", type=int, default=128, help="episodes x agents a batch (default 32 x 4)")
    p.add_argument("--steps", type=int, default=51, help="steps a batch (default 51: 50 and the last state)")
    p.add_argument("--inputs", type=int, default=34, help="agent inputs (default: the flagship's 34)")
    p.add_argument("--hidden", type=int, default=64)
    p.add_argument("--actions", type=int, default=6)
    p.add_argument("--device", default="cpu")
    p.add_argument("--reps", type=int, default=5, help="timed calls of the recurrence, best of (default 5)")
    a = p.parse_args()
    k, cores = a.seeds, os.cpu_count() or 1
    cuda = a.device.startswith("cuda")
    sync = torch.cuda.synchronize if cuda else (lambda: None)
    counts = [1] if cuda else sorted({1, cores})
    print(f"seeds in one process, K = {k}, on {a.device} ({cores} cores; thread counts {counts}): "
          f"{a.rows} rows x {a.steps} steps, inputs {a.inputs}, hidden {a.hidden}, actions {a.actions}")
    shapes = products(a.rows, a.steps, a.inputs, a.hidden, a.actions)
    solo_ms: dict[int, float] = {}
    for threads in counts:
        torch.set_num_threads(threads)
        peak = peak_gflops(a.device, sync)
        print(f"  {threads} thread(s): matmul peak {peak:.1f} GFLOP/s")
        products_ms = 0.0  # the K seeds' products of the agents' forward and backward at the batched rates
        for name, m, inner, n in shapes:
            flop = 2 * m * inner * n
            row = []
            for seeds in (1, k):
                if seeds == 1 and threads != 1:
                    continue
                x, w = torch.randn(seeds, m, inner, device=a.device), torch.randn(seeds, inner, n, device=a.device)
                reps = max(20, int(2e9 / (flop * seeds)))
                ms = best_ms(lambda: torch.bmm(x, w), min(reps, 2000), sync)
                rate = flop * seeds / ms / 1e6
                if seeds == k:  # a step's product once a step; online forward, its backward (2x), target forward
                    products_ms += 4 * ms * (a.steps if name.endswith("(a step)") else 1)
                who = "one seed" if seeds == 1 else f"{k} seeds"
                row.append(f"{who} {rate:.1f} GFLOP/s = {100 * rate / peak:.0f}%")
            print(f"    {name:<20} [{m} x {inner}] x [{inner} x {n}]: " + ", ".join(row))
        solo_ms[threads] = best_ms(solo_recurrence(k, a.rows, a.steps, a.inputs, a.hidden, a.actions, a.device),
                                   a.reps, sync)
        stacked = best_ms(stacked_recurrence(k, a.rows, a.steps, a.inputs, a.hidden, a.actions, a.device),
                          a.reps, sync)
        print(f"    agents' forward and backward: {k} solo nn.GRU calls {solo_ms[threads]:.1f} ms, "
              f"one stacked recurrence {stacked:.1f} ms ({solo_ms[threads] / stacked:.2f}x)")
        if not cuda:
            one_a_core = solo_ms[1] / threads  # what solo runs on the group's cores, one a core, take for K seeds
            print(f"    against solo runs one a core ({k} solo calls at 1 thread / {threads} core(s) = "
                  f"{one_a_core:.1f} ms): "
                  f"the stacked recurrence on {threads} thread(s) is {one_a_core / stacked:.2f}x; 1.8x would "
                  f"leave it {one_a_core / 1.8:.1f} ms, and its products alone, batched, take {products_ms:.1f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
