"""Epsilon-greedy over available actions, and its linear epsilon schedule (EPyMARL's
`EpsilonGreedyActionSelector` and `DecayThenFlatSchedule`). numpy, with the caller's generator."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LinearSchedule:
    start: float
    finish: float
    anneal_time: int
    """Env steps from start to finish; flat afterwards."""

    def __call__(self, t: int) -> float:
        if t >= self.anneal_time:
            return self.finish
        frac = min(1.0, max(0, t) / self.anneal_time)
        return self.start + frac * (self.finish - self.start)


def epsilon_greedy(q: np.ndarray, avail: np.ndarray, epsilon: float, rng: np.random.Generator) -> np.ndarray:
    """q, avail [..., n_actions] -> actions [...]: greedy among available actions, or with probability
    epsilon uniform among them. Draws the same random numbers whatever epsilon is (reproducible)."""
    ok = avail > 0
    greedy = np.where(ok, q, -np.inf).argmax(-1)
    explore = rng.random(q.shape[:-1]) < epsilon
    random = (rng.random(q.shape) * ok).argmax(-1)
    return np.where(explore, random, greedy)
