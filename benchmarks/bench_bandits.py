"""Regret of every sight-range controller on the synthetic return streams of `smaclite_dsr.sight.streams`
(stationary, drifting, abrupt switch, and the rising streams where a range's return grows with its own
plays and more weakly with every play; three ranges; Gaussian noise 0.1), beside the paper's SW-UCB and
the fixed schedule 3, 6, 9 over equal thirds. Pure numpy: a few minutes on one core.
Usage: python benchmarks/bench_bandits.py [--episodes 5000] [--seeds 10] [--batch 1] [--noise 0.1]
[--only NAME,...]

Regret is the sum over episodes of (best range's mean - chosen range's mean), mean ± std over seeds;
on a rising stream it is the best phase schedule's total mean return minus the controller's (the
answer depends on the plays; `streams.oracle`), and can be negative for a controller that interleaves
better than any phase schedule. "best share" is the share of the last quarter's episodes that chose
that episode's best range (rising streams: the best phase schedule's range).
Constants: the paper's SW-UCB (c = 2, w = 5000) and the package defaults of the others, plus variants
with a memory of a few hundred episodes (the streams are a few thousand episodes long). The defaults
of progress (K = 400, eps = 0.1) and rising (eps = 0.5, sigma = 0.003) were chosen on the rising
streams with --batch 10 (experiments/rising-controllers.yaml says how); rising with the authors'
window share 1/4 and sigma = 0.1 is shown beside them.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from smaclite_dsr.sight import (
    EXP3,
    DiscountedUCB,
    LearningProgress,
    RisingUCB,
    Schedule,
    SlidingWindowThompson,
    SlidingWindowUCB,
    SuccessiveHalving,
)
from smaclite_dsr.sight.streams import RANGES, RISING_STREAMS, STREAMS, best_share, means, oracle, play

CONTROLLERS = {
    "SW-UCB (paper: c=2, w=5000)": lambda s, n: SlidingWindowUCB(RANGES, c=2.0, window=5000),
    "SW-UCB (c=0.5, w=300)": lambda s, n: SlidingWindowUCB(RANGES, c=0.5, window=300),
    "D-UCB (gamma=0.999, c=2)": lambda s, n: DiscountedUCB(RANGES, gamma=0.999, c=2.0),
    "D-UCB (gamma=0.995, c=0.5)": lambda s, n: DiscountedUCB(RANGES, gamma=0.995, c=0.5),
    "SW-TS (sigma=0.3, w=5000)": lambda s, n: SlidingWindowThompson(RANGES, sigma=0.3, window=5000, seed=s),
    "SW-TS (sigma=0.1, w=300)": lambda s, n: SlidingWindowThompson(RANGES, sigma=0.1, window=300, seed=s),
    "EXP3 (gamma=0.1)": lambda s, n: EXP3(RANGES, gamma=0.1, seed=s),
    "EXP3.S (gamma=0.1, alpha=0.001)": lambda s, n: EXP3(RANGES, gamma=0.1, alpha=0.001, seed=s),
    "halving (budget 1000)": lambda s, n: SuccessiveHalving(RANGES, budget=1000),
    "halving (budget 150)": lambda s, n: SuccessiveHalving(RANGES, budget=150),
    "schedule (3, 6, 9 in thirds)": lambda s, n: Schedule(RANGES, n),
    "progress (K=400, eps=0.1)": lambda s, n: LearningProgress(RANGES, window=400, epsilon=0.1, seed=s),
    "progress (K=100, eps=0.05)": lambda s, n: LearningProgress(RANGES, window=100, epsilon=0.05, seed=s),
    "rising (eps=0.5, sigma=0.003)": lambda s, n: RisingUCB(RANGES, epsilon=0.5, sigma=0.003),
    "rising (eps=0.25, sigma=0.1)": lambda s, n: RisingUCB(RANGES, epsilon=0.25, sigma=0.1),
}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--episodes", type=int, default=5000, help="episodes per stream")
    p.add_argument("--seeds", type=int, default=10)
    p.add_argument("--batch", type=int, default=1, help="episodes selected together (parallel envs)")
    p.add_argument("--noise", type=float, default=0.1, help="standard deviation of one episode's scaled return")
    p.add_argument("--only", help="comma-separated substrings of the controllers' names to run")
    a = p.parse_args()
    t0 = time.perf_counter()
    streams = STREAMS + RISING_STREAMS
    uniform = {s: float((means(s, a.episodes).max(1) - means(s, a.episodes).mean(1)).sum()) for s in STREAMS}
    print(f"{a.episodes} episodes per stream, {a.seeds} seeds, batch {a.batch}, noise {a.noise:g}; "
          "regret of a uniform choice: "
          + ", ".join(f"{s} {uniform[s]:.0f}" for s in STREAMS))
    for s in RISING_STREAMS:
        total, order, (s1, s2) = oracle(s, a.episodes)
        blocks = [(RANGES[i], b, e) for i, b, e in zip(order, (0, s1, s2), (s1, s2, a.episodes)) if e > b]
        print(f"{s}: best phase schedule " + ", then ".join(f"{d:g} for episodes {b}-{e}" for d, b, e in blocks)
              + f" (total mean return {total:.0f})")
    head = f"{'controller':34s}" + "".join(f"{s + ' regret':>18s}{'best share':>11s}" for s in streams)
    print(head)
    print("-" * len(head))
    only = [w.strip() for w in a.only.split(",")] if a.only else None
    for name, make in CONTROLLERS.items():
        if only and not any(w in name for w in only):
            continue
        cells = []
        for stream in streams:
            regrets, shares = [], []
            for seed in range(a.seeds):
                chosen, regret = play(make(seed, a.episodes), stream, a.episodes, seed=seed, batch=a.batch,
                                      noise=a.noise)
                regrets.append(regret)
                shares.append(best_share(chosen, stream))
            cells.append(f"{np.mean(regrets):10.1f} ± {np.std(regrets):5.1f}{np.mean(shares):11.2f}")
        print(f"{name:34s}" + "".join(cells), flush=True)
    print(f"({time.perf_counter() - t0:.1f} s)")


if __name__ == "__main__":
    main()
