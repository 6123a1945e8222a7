"""`EXP3`: the adversarial bandit of Auer, Cesa-Bianchi, Freund & Schapire (2002), for returns that
need not follow any distribution (a learning team's returns drift with its policy); with alpha > 0,
the same paper's EXP3.S, which tracks a best range that changes.

With K ranges, weights w_i and exploration share gamma, range i is drawn with probability

    p_i = (1 - gamma) w_i / sum_j w_j + gamma / K

and an episode with scaled return x (clipped to [0, 1], the algorithm's reward range) updates its
range's weight by w_i <- w_i exp(gamma (x / p_i) / K); EXP3.S then adds (e alpha / K) sum_j w_j to
every weight, so no range's weight falls so far behind that it could not come back. Plain EXP3
(alpha = 0) competes with the best *fixed* range: once one range has led for long, it no longer
follows a switch (see benchmarks/bench_bandits.py). Weights are kept as logarithms (no overflow).
With parallel envs a return may arrive after other updates: it is weighted by its range's probability
at update time (the probabilities move by at most a factor exp(gamma / p_i K) per update).
Evaluation: the range of largest weight.
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from smaclite_dsr.sight.base import ReturnWindow, check_ranges, range_index, window_stats


class EXP3:
    def __init__(self, ranges: Sequence[float], gamma: float = 0.1, alpha: float = 0.0, return_scale: float = 1.0,
                 seed: int = 0, window: int = 5000):
        self.ranges = check_ranges(ranges)
        if not 0 < gamma <= 1:
            raise ValueError(f"the exploration share gamma must be in (0, 1], got {gamma!r}")
        if not 0 <= alpha < 1:
            raise ValueError(f"EXP3.S's share alpha must be in [0, 1), got {alpha!r}")
        self.gamma, self.alpha, self.return_scale = float(gamma), float(alpha), float(return_scale)
        self.log_w = np.zeros(len(self.ranges))
        self.rng = np.random.default_rng(seed)
        self.window = ReturnWindow(len(self.ranges), window)
        """Only for the per-range statistics of the logs."""

    def probabilities(self) -> np.ndarray:
        w = np.exp(self.log_w - self.log_w.max())
        k = len(self.ranges)
        return (1 - self.gamma) * w / w.sum() + self.gamma / k

    def select(self, t_env: int = 0) -> float:
        return self.ranges[int(self.rng.choice(len(self.ranges), p=self.probabilities()))]

    def update(self, d: float, episode_return: float) -> None:
        i = range_index(self.ranges, d)
        x = float(episode_return) / self.return_scale
        p = self.probabilities()[i]
        k = len(self.ranges)
        self.log_w[i] += self.gamma * (min(max(x, 0.0), 1.0) / p) / k
        self.log_w -= self.log_w.max()  # keep the largest at 0: only ratios matter
        if self.alpha > 0:
            w = np.exp(self.log_w)
            self.log_w = np.log(w + math.e * self.alpha / k * w.sum())
        self.window.add(i, x)

    def best(self) -> float:
        return self.ranges[int(np.argmax(self.log_w))]

    def stats(self) -> dict[float, tuple[float, int]]:
        return window_stats(self.ranges, self.window)

    def state_dict(self) -> dict[str, Any]:
        return {"kind": "exp3", "ranges": list(self.ranges), "log_w": self.log_w.tolist(),
                "rng": self.rng.bit_generator.state, "window": self.window.state_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state.get("kind") != "exp3" or tuple(state["ranges"]) != self.ranges:
            raise ValueError(f"saved controller {state.get('kind')} {state.get('ranges')} does not match {self!r}")
        self.log_w = np.asarray(state["log_w"], dtype=np.float64)
        self.rng.bit_generator.state = state["rng"]
        self.window.load_state_dict(state["window"])

    def __repr__(self) -> str:
        return f"EXP3([{','.join(f'{d:g}' for d in self.ranges)}], gamma={self.gamma:g}, alpha={self.alpha:g})"
