"""`LearningProgress`: the teacher of teacher-student curriculum learning (Matiisen, Oliver, Cohen &
Schulman 2017, "Teacher-Student Curriculum Learning", the Window algorithm with epsilon-greedy
selection), with sight ranges as the tasks.

In training, a range's return rises while the policy is still learning at that range and flattens once
it has learned what that range allows; the teacher trains where the return moves fastest. For each
range it keeps the last K (episode index, scaled return) pairs, the episode index counting every
recorded episode of the run, and takes the slope of their least-squares line as the range's learning
progress Q_i (per episode of training):

    Q_i = sum_k (x_k - mean x)(y_k - mean y) / sum_k (x_k - mean x)^2

The next range is argmax_i |Q_i| (the absolute value: a return that falls, e.g. forgetting, is also
worth training on) with probability 1 - epsilon, and a uniformly drawn range otherwise, so that a range
whose slope is stale gets measured again. A range with fewer than two returns (or all at one episode
index) has no slope yet: it is tried first, the least recently selected of them first (parallel envs
spread over them). Ties go to the range given first. Evaluation (`best`): the range of the best mean
over its last K returns.
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from smaclite_dsr.sight.base import ReturnWindow, best_range, check_ranges, range_index, window_stats
from smaclite_dsr.sight.untried import SelectionOrder


class LearningProgress:
    def __init__(self, ranges: Sequence[float], window: int = 400, epsilon: float = 0.1, return_scale: float = 1.0,
                 seed: int = 0, stats_window: int = 5000):
        self.ranges = check_ranges(ranges)
        if isinstance(window, bool) or not isinstance(window, (int, np.integer)) or window < 2:
            raise ValueError(f"the progress window K must be an integer >= 2 (a slope needs two returns), "
                             f"got {window!r}")
        if not 0 <= epsilon <= 1:
            raise ValueError(f"the exploration share epsilon must be in [0, 1], got {epsilon!r}")
        if not math.isfinite(return_scale) or return_scale <= 0:
            raise ValueError(f"return_scale must be positive, got {return_scale!r}")
        self.k, self.epsilon, self.return_scale = int(window), float(epsilon), float(return_scale)
        k = len(self.ranges)
        self.x = np.zeros((k, self.k))
        self.y = np.zeros((k, self.k))
        self.count = np.zeros(k, dtype=np.int64)
        """Returns recorded per range since the start (its ring holds the last min(count, K))."""
        self.rng = np.random.default_rng(seed)
        self.order = SelectionOrder(k)
        self.window = ReturnWindow(k, stats_window)
        """Episodes recorded so far (the x of a new return), and the per-range statistics of the logs."""

    def progress(self) -> np.ndarray:
        """Q_i, the slope of each range's last K returns against the episode index; NaN without a slope."""
        out = np.full(len(self.ranges), np.nan)
        for i, n in enumerate(np.minimum(self.count, self.k)):
            if n < 2:
                continue
            x, y = self.x[i, :n], self.y[i, :n]
            dx = x - x.mean()
            sxx = float(dx @ dx)
            if sxx > 0:
                out[i] = float(dx @ (y - y.mean())) / sxx
        return out

    def recent_means(self) -> np.ndarray:
        n = np.minimum(self.count, self.k)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(n > 0, self.y.sum(axis=1) / np.maximum(n, 1), np.nan)

    def select(self, t_env: int = 0) -> float:
        q = self.progress()
        untried = np.flatnonzero(np.isnan(q))
        if untried.size:
            i = self.order.pick_untried(untried)
        elif self.rng.random() < self.epsilon:
            i = int(self.rng.integers(len(self.ranges)))
        else:
            i = int(np.argmax(np.abs(q)))
        return self.ranges[self.order.chosen(i)]

    def update(self, d: float, episode_return: float) -> None:
        i = range_index(self.ranges, d)
        value = float(episode_return) / self.return_scale
        slot = self.count[i] % self.k
        self.x[i, slot] = self.window.total
        self.y[i, slot] = value
        self.count[i] += 1
        self.window.add(i, value)

    def best(self) -> float:
        return best_range(self.ranges, self.recent_means())

    def stats(self) -> dict[float, tuple[float, int]]:
        return window_stats(self.ranges, self.window)

    def state_dict(self) -> dict[str, Any]:
        return {"kind": "progress", "ranges": list(self.ranges), "window": self.k, "epsilon": self.epsilon,
                "x": self.x.tolist(), "y": self.y.tolist(), "count": self.count.tolist(),
                "rng": self.rng.bit_generator.state, "order": self.order.state_dict(),
                "stats_window": self.window.state_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state.get("kind") != "progress" or tuple(state["ranges"]) != self.ranges or state["window"] != self.k:
            raise ValueError(f"saved controller {state.get('kind')} {state.get('ranges')} does not match {self!r}")
        self.x = np.asarray(state["x"], dtype=np.float64)
        self.y = np.asarray(state["y"], dtype=np.float64)
        self.count = np.asarray(state["count"], dtype=np.int64)
        self.rng.bit_generator.state = state["rng"]
        self.order.load_state_dict(state["order"])
        self.window.load_state_dict(state["stats_window"])

    def __repr__(self) -> str:
        ranges = ",".join(f"{d:g}" for d in self.ranges)
        return f"LearningProgress([{ranges}], window={self.k}, epsilon={self.epsilon:g})"
