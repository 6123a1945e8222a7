"""`RisingUCB`: R-ed-UCB, the optimistic index for rested rising bandits of Metelli, Trovo, Pirola &
Restelli 2022 ("Stochastic Rising Bandits", ICML; the rested-case algorithm, whose regret is
O~(T^(2/3)) under conditions on the arms' curves), with sight ranges as the arms.

A rising bandit's arms have expected rewards that do not decrease as they are played: in training, a
range's return rises with the episodes trained at it. A constant-mean bandit (SW-UCB) then
reinforces the range it has trained most; R-ed-UCB instead asks how high each range's return could
be by now had it kept being trained, projecting its recent slope forward. For range i after N of its
own episodes, with X_l its l-th scaled return, window h = floor(epsilon N) and t the episode being
chosen (returns recorded so far + 1):

    mu_i(t)   = (1/h) sum_{l=N-h+1}^{N} [ X_l + (t - l) (X_l - X_{l-h}) / h ]
    beta_i(t) = sigma (t - N + h - 1) sqrt(10 log(1/delta_t) / h^3),   delta_t = t^-4

and the choice is argmax_i mu_i(t) + beta_i(t): the mean of the last h returns plus their slope per
play (the difference of the last two windows of h, over h) projected over the t - l plays to come,
plus a bonus for the noise of that projection. epsilon <= 1/2 trades the estimate's bias (a short,
recent window) against its variance; sigma is the sub-Gaussian scale of one episode's scaled return.
delta_t = t^-4 as in the authors' experiments; mu_i and beta_i as in their code
(github.com/albertometelli/stochastic-rising-bandits, src/algorithms/R_ed_UCB.py), the paper's
equation numbers not checked here.
A range with h = 0 (fewer than 1 / epsilon episodes) has an infinite index: it is tried first, the
least recently selected of them first (parallel envs spread over them); ties go to the range given
first. Evaluation (`best`): the range of the best mean over its last max(h, 1) returns.
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from smaclite_dsr.sight.base import ReturnWindow, best_range, check_ranges, range_index, window_stats
from smaclite_dsr.sight.untried import SelectionOrder

DELTA_EXPONENT = 4
"""delta_t = t^-DELTA_EXPONENT, the confidence schedule of the authors' experiments."""


class RisingUCB:
    def __init__(self, ranges: Sequence[float], epsilon: float = 0.5, sigma: float = 0.003, return_scale: float = 1.0,
                 window: int = 5000):
        self.ranges = check_ranges(ranges)
        if not 0 < epsilon <= 0.5:
            raise ValueError(f"the window share epsilon must be in (0, 1/2] (two windows of epsilon N), "
                             f"got {epsilon!r}")
        if not math.isfinite(sigma) or sigma < 0:
            raise ValueError(f"the noise scale sigma must be >= 0, got {sigma!r}")
        if not math.isfinite(return_scale) or return_scale <= 0:
            raise ValueError(f"return_scale must be positive, got {return_scale!r}")
        self.epsilon, self.sigma, self.return_scale = float(epsilon), float(sigma), float(return_scale)
        self.history: list[list[float]] = [[] for _ in self.ranges]
        """Each range's scaled returns in the order recorded (its X_1, ..., X_N)."""
        self.order = SelectionOrder(len(self.ranges))
        self.window = ReturnWindow(len(self.ranges), window)
        """Only for the per-range statistics of the logs."""

    def _h(self, n: int) -> int:
        return int(math.floor(self.epsilon * n + 1e-9))

    def scores(self) -> np.ndarray:
        """mu_i(t) + beta_i(t) of every range for the next episode; +inf while h = 0."""
        t = self.window.total + 1
        out = np.full(len(self.ranges), np.inf)
        for i, xs in enumerate(self.history):
            n, h = len(xs), self._h(len(xs))
            if h == 0:
                continue
            x = np.asarray(xs[n - 2 * h:])
            last, prev = x[h:], x[:h]
            ls = np.arange(n - h + 1, n + 1)
            mu = float(np.mean(last + (t - ls) * (last - prev) / h))
            beta = self.sigma * (t - n + h - 1) * math.sqrt(10 * DELTA_EXPONENT * math.log(t) / h ** 3)
            out[i] = mu + beta
        return out

    def select(self, t_env: int = 0) -> float:
        return self.ranges[self.order.highest(self.scores())]

    def update(self, d: float, episode_return: float) -> None:
        i = range_index(self.ranges, d)
        x = float(episode_return) / self.return_scale
        self.history[i].append(x)
        self.window.add(i, x)

    def recent_means(self) -> np.ndarray:
        """Each range's mean over its last max(h, 1) returns; NaN for a range never played."""
        return np.array([np.mean(xs[-max(self._h(len(xs)), 1):]) if xs else np.nan for xs in self.history])

    def best(self) -> float:
        return best_range(self.ranges, self.recent_means())

    def stats(self) -> dict[float, tuple[float, int]]:
        return window_stats(self.ranges, self.window)

    def state_dict(self) -> dict[str, Any]:
        return {"kind": "rising", "ranges": list(self.ranges), "epsilon": self.epsilon, "sigma": self.sigma,
                "history": [list(xs) for xs in self.history], "order": self.order.state_dict(),
                "window": self.window.state_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state.get("kind") != "rising" or tuple(state["ranges"]) != self.ranges:
            raise ValueError(f"saved controller {state.get('kind')} {state.get('ranges')} does not match {self!r}")
        self.history = [[float(x) for x in xs] for xs in state["history"]]
        self.order.load_state_dict(state["order"])
        self.window.load_state_dict(state["window"])

    def __repr__(self) -> str:
        ranges = ",".join(f"{d:g}" for d in self.ranges)
        return f"RisingUCB([{ranges}], epsilon={self.epsilon:g}, sigma={self.sigma:g})"
