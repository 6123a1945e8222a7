"""`SlidingWindowThompson`: Gaussian Thompson sampling over a sliding window (Thompson 1933; the
sliding-window form for switching bandits, Trovo et al. 2020).

At each episode start, each range's score is a draw from N(X_i, sigma^2 / N_i), X_i and N_i being
its mean scaled return and count among the last w episodes; the choice is the argmax. Ranges untried
in the window go first, as in SW-UCB. sigma is the assumed spread of one episode's scaled return
(`ts_sigma`): larger explores longer. The draws come from the controller's own seeded generator,
whose state is saved with it. Evaluation: the best window mean.
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from smaclite_dsr.sight.base import ReturnWindow, best_range, check_ranges, range_index, window_stats
from smaclite_dsr.sight.untried import SelectionOrder


class SlidingWindowThompson:
    def __init__(self, ranges: Sequence[float], sigma: float = 0.3, window: int = 5000, return_scale: float = 1.0,
                 seed: int = 0):
        self.ranges = check_ranges(ranges)
        if not math.isfinite(sigma) or sigma <= 0:
            raise ValueError(f"sigma must be positive, got {sigma!r}")
        self.sigma, self.return_scale = float(sigma), float(return_scale)
        self.window = ReturnWindow(len(self.ranges), window)
        self.order = SelectionOrder(len(self.ranges))
        self.rng = np.random.default_rng(seed)

    def select(self, t_env: int = 0) -> float:
        counts = self.window.counts()
        untried = np.flatnonzero(counts == 0)
        if untried.size:
            i = self.order.pick_untried(untried)
        else:
            draws = self.rng.normal(self.window.means(), self.sigma / np.sqrt(counts))
            i = int(np.argmax(draws))
        return self.ranges[self.order.chosen(i)]

    def update(self, d: float, episode_return: float) -> None:
        self.window.add(range_index(self.ranges, d), float(episode_return) / self.return_scale)

    def best(self) -> float:
        return best_range(self.ranges, self.window.means())

    def stats(self) -> dict[float, tuple[float, int]]:
        return window_stats(self.ranges, self.window)

    def state_dict(self) -> dict[str, Any]:
        return {"kind": "swts", "ranges": list(self.ranges), "window": self.window.state_dict(),
                "order": self.order.state_dict(), "rng": self.rng.bit_generator.state}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state.get("kind") != "swts" or tuple(state["ranges"]) != self.ranges:
            raise ValueError(f"saved controller {state.get('kind')} {state.get('ranges')} does not match {self!r}")
        self.window.load_state_dict(state["window"])
        self.order.load_state_dict(state["order"])
        self.rng.bit_generator.state = state["rng"]

    def __repr__(self) -> str:
        return (f"SlidingWindowThompson([{','.join(f'{d:g}' for d in self.ranges)}], sigma={self.sigma:g}, "
                f"window={self.window.size})")
