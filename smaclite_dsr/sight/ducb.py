"""`DiscountedUCB`: D-UCB (Garivier & Moulines 2011), forgetting by a discount instead of a window.

After each recorded episode every range's discounted count and sum are multiplied by gamma, then the
episode's scaled return is added to its range. With N_i the discounted count, X_i the discounted
mean and n = sum_i N_i:

    D-UCB(d_i) = X_i + c * sqrt(log(n) / N_i)

(Garivier & Moulines' 2B sqrt(xi log n / N) with B = 1 for returns in [0, 1] and c = 2 sqrt(xi)).
The effective memory is about 1 / (1 - gamma) episodes (gamma = 0.999: about 1000). A range never
tried has an infinite score; a tried one's N_i decays but never reaches 0, so it is not retried
merely for having been forgotten (unlike SW-UCB's window). Evaluation: the best discounted mean.
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from smaclite_dsr.sight.base import ReturnWindow, check_ranges, range_index, window_stats
from smaclite_dsr.sight.untried import SelectionOrder


class DiscountedUCB:
    def __init__(self, ranges: Sequence[float], gamma: float = 0.999, c: float = 2.0, return_scale: float = 1.0,
                 window: int = 5000):
        self.ranges = check_ranges(ranges)
        if not 0 < gamma <= 1:
            raise ValueError(f"the discount gamma must be in (0, 1], got {gamma!r}")
        if not math.isfinite(c) or c < 0:
            raise ValueError(f"the exploration constant c must be >= 0, got {c!r}")
        self.gamma, self.c, self.return_scale = float(gamma), float(c), float(return_scale)
        self.counts = np.zeros(len(self.ranges))
        self.sums = np.zeros(len(self.ranges))
        self.order = SelectionOrder(len(self.ranges))
        self.window = ReturnWindow(len(self.ranges), window)
        """Only for the per-range statistics of the logs."""

    def scores(self) -> np.ndarray:
        n = self.counts.sum()
        tried = self.counts > 0
        with np.errstate(divide="ignore", invalid="ignore"):
            bonus = self.c * np.sqrt(math.log(max(n, 1.0)) / self.counts) if n > 0 else 0.0
            return np.where(tried, self.sums / np.where(tried, self.counts, 1) + bonus, np.inf)

    def select(self, t_env: int = 0) -> float:
        return self.ranges[self.order.highest(self.scores())]

    def update(self, d: float, episode_return: float) -> None:
        i = range_index(self.ranges, d)
        x = float(episode_return) / self.return_scale
        self.counts *= self.gamma
        self.sums *= self.gamma
        self.counts[i] += 1.0
        self.sums[i] += x
        self.window.add(i, x)

    def best(self) -> float:
        tried = self.counts > 0
        if not tried.any():
            return self.ranges[0]
        means = np.where(tried, self.sums / np.where(tried, self.counts, 1), -np.inf)
        return self.ranges[int(np.argmax(means))]

    def stats(self) -> dict[float, tuple[float, int]]:
        return window_stats(self.ranges, self.window)

    def state_dict(self) -> dict[str, Any]:
        return {"kind": "ducb", "ranges": list(self.ranges), "counts": self.counts.tolist(),
                "sums": self.sums.tolist(), "order": self.order.state_dict(), "window": self.window.state_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state.get("kind") != "ducb" or tuple(state["ranges"]) != self.ranges:
            raise ValueError(f"saved controller {state.get('kind')} {state.get('ranges')} does not match {self!r}")
        self.counts = np.asarray(state["counts"], dtype=np.float64)
        self.sums = np.asarray(state["sums"], dtype=np.float64)
        self.order.load_state_dict(state["order"])
        self.window.load_state_dict(state["window"])

    def __repr__(self) -> str:
        return f"DiscountedUCB([{','.join(f'{d:g}' for d in self.ranges)}], gamma={self.gamma:g}, c={self.c:g})"
