"""Regret of every sight-range controller on the synthetic return streams of `smaclite_dsr.sight.streams`
(stationary, drifting, abrupt switch; three ranges; Gaussian noise 0.1), beside the paper's SW-UCB.
Pure numpy: about a minute on one core. Usage: python benchmarks/bench_bandits.py [--episodes 5000] [--seeds 10]
[--batch 1]

Regret is the sum over episodes of (best range's mean - chosen range's mean), mean ± std over seeds;
"best share" is the share of the last quarter's episodes that chose that episode's best range.
Constants: the paper's SW-UCB (c = 2, w = 5000) and the package defaults of the others, plus tuned
variants with a memory of a few hundred episodes (the streams are a few thousand episodes long).
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from smaclite_dsr.sight import EXP3, DiscountedUCB, SlidingWindowThompson, SlidingWindowUCB, SuccessiveHalving
from smaclite_dsr.sight.streams import RANGES, STREAMS, best_share, means, play

CONTROLLERS = {
    "SW-UCB (paper: c=2, w=5000)": lambda s: SlidingWindowUCB(RANGES, c=2.0, window=5000),
    "SW-UCB (c=0.5, w=300)": lambda s: SlidingWindowUCB(RANGES, c=0.5, window=300),
    "D-UCB (gamma=0.999, c=2)": lambda s: DiscountedUCB(RANGES, gamma=0.999, c=2.0),
    "D-UCB (gamma=0.995, c=0.5)": lambda s: DiscountedUCB(RANGES, gamma=0.995, c=0.5),
    "SW-TS (sigma=0.3, w=5000)": lambda s: SlidingWindowThompson(RANGES, sigma=0.3, window=5000, seed=s),
    "SW-TS (sigma=0.1, w=300)": lambda s: SlidingWindowThompson(RANGES, sigma=0.1, window=300, seed=s),
    "EXP3 (gamma=0.1)": lambda s: EXP3(RANGES, gamma=0.1, seed=s),
    "EXP3.S (gamma=0.1, alpha=0.001)": lambda s: EXP3(RANGES, gamma=0.1, alpha=0.001, seed=s),
    "halving (budget 1000)": lambda s: SuccessiveHalving(RANGES, budget=1000),
    "halving (budget 150)": lambda s: SuccessiveHalving(RANGES, budget=150),
}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--episodes", type=int, default=5000, help="episodes per stream")
    p.add_argument("--seeds", type=int, default=10)
    p.add_argument("--batch", type=int, default=1, help="episodes selected together (parallel envs)")
    a = p.parse_args()
    t0 = time.perf_counter()
    uniform = {s: float((means(s, a.episodes).max(1) - means(s, a.episodes).mean(1)).sum()) for s in STREAMS}
    print(f"{a.episodes} episodes per stream, {a.seeds} seeds, batch {a.batch}; regret of a uniform choice: "
          + ", ".join(f"{s} {uniform[s]:.0f}" for s in STREAMS))
    head = f"{'controller':34s}" + "".join(f"{s + ' regret':>18s}{'best share':>11s}" for s in STREAMS)
    print(head)
    print("-" * len(head))
    for name, make in CONTROLLERS.items():
        cells = []
        for stream in STREAMS:
            regrets, shares = [], []
            for seed in range(a.seeds):
                chosen, regret = play(make(seed), stream, a.episodes, seed=seed, batch=a.batch)
                regrets.append(regret)
                shares.append(best_share(chosen, stream))
            cells.append(f"{np.mean(regrets):10.1f} ± {np.std(regrets):5.1f}{np.mean(shares):11.2f}")
        print(f"{name:34s}" + "".join(cells))
    print(f"({time.perf_counter() - t0:.1f} s)")


if __name__ == "__main__":
    main()
