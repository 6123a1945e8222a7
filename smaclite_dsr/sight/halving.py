"""`SuccessiveHalving`: sequential halving (Karnin, Koren & Somekh 2013) for large sets, e.g. an
interval such as [1, 21] discretised finely (`--dsr 1:21:0.5`, 41 ranges).

A pass spends a budget of B episodes on best-range identification: in round r the surviving set S_r
(all K ranges at first) gets floor(B / (|S_r| ceil(log2 K))) episodes per range (at least one), then
the better half by the round's mean scaled return survives (ties: the range given first). After
ceil(log2 K) rounds one range is left: it is played for B episodes, then a new pass starts over every
range, so a policy that changes which range suits it is followed. Episodes are handed out to the
surviving range with the fewest this round (then the one given first), so N envs starting together
spread over the round; a return of a range eliminated while its episode was running counts only in
the statistics. Evaluation: the committed range, or during a pass the best survivor so far.
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from smaclite_dsr.sight.base import ReturnWindow, check_ranges, range_index, window_stats


class SuccessiveHalving:
    def __init__(self, ranges: Sequence[float], budget: int = 1000, return_scale: float = 1.0, window: int = 5000):
        self.ranges = check_ranges(ranges)
        if isinstance(budget, bool) or not isinstance(budget, (int, np.integer)) or budget < 1:
            raise ValueError(f"the budget of a pass must be a positive number of episodes, got {budget!r}")
        self.budget, self.return_scale = int(budget), float(return_scale)
        self.n_rounds = max(1, math.ceil(math.log2(len(self.ranges))))
        self.window = ReturnWindow(len(self.ranges), window)
        """Only for the per-range statistics of the logs."""
        self.passes = 0
        self._start_pass()

    def _start_pass(self) -> None:
        self.survivors = np.arange(len(self.ranges))
        self.committed = -1
        """The range index of the pass's winner while it is played; -1 during the rounds."""
        self.commit_left = 0
        self._start_round()

    def _start_round(self) -> None:
        k = len(self.ranges)
        self.per_range = max(1, self.budget // (len(self.survivors) * self.n_rounds))
        self.handed = np.zeros(k, dtype=np.int64)
        self.round_n = np.zeros(k, dtype=np.int64)
        self.round_sum = np.zeros(k)

    def select(self, t_env: int = 0) -> float:
        if self.committed >= 0:
            return self.ranges[self.committed]
        s = self.survivors
        i = int(s[np.argmin(self.handed[s])])
        self.handed[i] += 1
        return self.ranges[i]

    def update(self, d: float, episode_return: float) -> None:
        i = range_index(self.ranges, d)
        x = float(episode_return) / self.return_scale
        self.window.add(i, x)
        if self.committed >= 0:
            if i == self.committed:
                self.commit_left -= 1
                if self.commit_left <= 0:
                    self.passes += 1
                    self._start_pass()
            return
        if i not in self.survivors:
            return
        self.round_n[i] += 1
        self.round_sum[i] += x
        s = self.survivors
        if np.all(self.round_n[s] >= self.per_range):
            means = self.round_sum[s] / self.round_n[s]
            keep = max(1, math.ceil(len(s) / 2))
            order = np.argsort(-means, kind="stable")  # stable: ties keep the order given
            self.survivors = np.sort(s[order[:keep]])
            if len(self.survivors) == 1:
                self.committed = int(self.survivors[0])
                self.commit_left = self.budget
            else:
                self._start_round()

    def best(self) -> float:
        if self.committed >= 0:
            return self.ranges[self.committed]
        s = self.survivors
        played = self.round_n[s] > 0
        if not played.any():
            return self.ranges[int(s[0])]
        means = np.where(played, self.round_sum[s] / np.maximum(self.round_n[s], 1), -np.inf)
        return self.ranges[int(s[np.argmax(means)])]

    def stats(self) -> dict[float, tuple[float, int]]:
        return window_stats(self.ranges, self.window)

    def state_dict(self) -> dict[str, Any]:
        return {"kind": "halving", "ranges": list(self.ranges), "budget": self.budget, "passes": self.passes,
                "survivors": self.survivors.tolist(), "committed": self.committed, "commit_left": self.commit_left,
                "per_range": self.per_range, "handed": self.handed.tolist(), "round_n": self.round_n.tolist(),
                "round_sum": self.round_sum.tolist(), "window": self.window.state_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state.get("kind") != "halving" or tuple(state["ranges"]) != self.ranges or state["budget"] != self.budget:
            raise ValueError(f"saved controller {state.get('kind')} {state.get('ranges')} does not match {self!r}")
        self.passes = int(state["passes"])
        self.survivors = np.asarray(state["survivors"], dtype=np.int64)
        self.committed, self.commit_left = int(state["committed"]), int(state["commit_left"])
        self.per_range = int(state["per_range"])
        self.handed = np.asarray(state["handed"], dtype=np.int64)
        self.round_n = np.asarray(state["round_n"], dtype=np.int64)
        self.round_sum = np.asarray(state["round_sum"], dtype=np.float64)
        self.window.load_state_dict(state["window"])

    def __repr__(self) -> str:
        return (f"SuccessiveHalving({len(self.ranges)} ranges {self.ranges[0]:g}..{self.ranges[-1]:g}, "
                f"budget={self.budget})")
