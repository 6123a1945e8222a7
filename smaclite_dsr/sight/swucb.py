"""`SlidingWindowUCB`: DSR's meta-controller, equation (3) of the paper.

At episode e (counted by the returns recorded so far), for each range d_i:

    UCB_e(d_i) = X_e(d_i) + c * sqrt(log(min(e, w)) / N_e(d_i, w))

where X_e(d_i) is the mean scaled return (return / return_scale) of the episodes that used d_i among
the last w recorded episodes and N_e(d_i, w) is their number. The choice is the argmax; ties go to the
range given first. A range with no episode in the window has an infinite score: it is tried first.

Parallel envs: several episodes can start before any of them reports. When several ranges are untried,
the one selected least recently goes first (then the one given first), so N envs starting together
spread over the untried ranges instead of all picking the same one. With all ranges tried, episodes
that start before new returns arrive get the same argmax, as in any batched bandit.

Evaluation (`best`, section 3.3): the range with the best window mean.
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from smaclite_dsr.sight.base import ReturnWindow, best_range, check_ranges, range_index, window_stats


class SlidingWindowUCB:
    def __init__(self, ranges: Sequence[float], c: float = 2.0, window: int = 5000, return_scale: float = 1.0):
        self.ranges = check_ranges(ranges)
        if not math.isfinite(c) or c < 0:
            raise ValueError(f"the exploration constant c must be >= 0, got {c!r}")
        if not math.isfinite(return_scale) or return_scale <= 0:
            raise ValueError(f"return_scale must be positive, got {return_scale!r}")
        self.c = float(c)
        self.return_scale = float(return_scale)
        self.window = ReturnWindow(len(self.ranges), window)
        self.n_selected = 0
        self.last_selected = np.full(len(self.ranges), -1, dtype=np.int64)
        """Selection counter value at each range's latest selection (-1: never selected)."""

    def scores(self) -> np.ndarray:
        """UCB score of every range at the current episode; +inf for ranges untried in the window."""
        counts = self.window.counts()
        e = len(self.window)  # min(e, w): the number of recorded episodes in the window
        bonus = self.c * np.sqrt(math.log(e) / np.maximum(counts, 1)) if e > 0 else np.zeros(len(self.ranges))
        return np.where(counts > 0, self.window.means() + bonus, np.inf)

    def select(self, t_env: int = 0) -> float:
        scores = self.scores()
        untried = np.flatnonzero(np.isinf(scores))
        if untried.size:
            # least recently selected first; np.argmin keeps the first of equals (order given)
            i = int(untried[np.argmin(self.last_selected[untried])])
        else:
            i = int(np.argmax(scores))
        self.last_selected[i] = self.n_selected
        self.n_selected += 1
        return self.ranges[i]

    def update(self, d: float, episode_return: float) -> None:
        self.window.add(range_index(self.ranges, d), float(episode_return) / self.return_scale)

    def best(self) -> float:
        return best_range(self.ranges, self.window.means())

    def stats(self) -> dict[float, tuple[float, int]]:
        return window_stats(self.ranges, self.window)

    def state_dict(self) -> dict[str, Any]:
        return {"kind": "dsr", "ranges": list(self.ranges), "c": self.c, "return_scale": self.return_scale,
                "window": self.window.state_dict(), "n_selected": self.n_selected,
                "last_selected": self.last_selected.tolist()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state.get("kind") != "dsr" or tuple(state["ranges"]) != self.ranges:
            raise ValueError(f"saved controller {state.get('kind')} {state.get('ranges')} does not match {self!r}")
        self.window.load_state_dict(state["window"])
        self.n_selected = int(state["n_selected"])
        self.last_selected = np.asarray(state["last_selected"], dtype=np.int64)

    def __repr__(self) -> str:
        ranges = ",".join(f"{d:g}" for d in self.ranges)
        return (f"SlidingWindowUCB([{ranges}], c={self.c:g}, window={self.window.size}, "
                f"return_scale={self.return_scale:g})")
