"""Synthetic return streams with known answers, to test and compare controllers without training.

A stream gives each episode's mean scaled return for every range; an episode's return is its range's
mean plus Gaussian noise. Three ranges (`RANGES`). Stationary and drifting streams are functions of
the episode t alone; the answer at t is the range of highest mean:

    stationary   0.3, 0.5, 0.7 throughout
    drifting     range 1 falls linearly from 0.7 to 0.2 while range 3 rises from 0.2 to 0.7
                 (a policy that learns to use more sight)
    switch       0.8, 0.5, 0.3 until T/2, then 0.3, 0.5, 0.8 (an abrupt change of what pays)

Rising streams model training, where a range's return rises with the episodes played at it and, more
weakly, with every episode (one shared policy): with n_i the episodes played at range i so far and
n = sum_j n_j, range i's experience is e_i = n_i + beta (n - n_i) and its mean is
a_i (1 - exp(-e_i / tau_i)) (small ranges: low a, small tau, they learn fast and end low):

    rising       a = 0.6, 0.75, 0.95; tau = 80, 400, 1200 (x T / 5000); beta = 0.7: the best
                 schedule plays 3, then 6, then 9 (the best range changes from small to large)
    late         a = 0.7, 0.8, 0.95; tau = 100, 500, 2500; beta = 0.5: the large range's curve
                 overtakes the middle one's only at 92% of the run; the best schedule never plays it

There the answer depends on the controller's own plays, so the known answer is the best phase
schedule (each range played in one block, any order, switch points on a grid of T/100), found
exactly by summing each block's means in closed form (`oracle`). The regret of a controller on a
rising stream is the oracle's total mean return minus the total mean of the episodes it chose.

`play` runs a controller on a stream (one episode at a time, or `batch` episodes selected together
before their returns arrive, as with parallel envs) and returns its choices and its regret: on the
stationary and drifting streams the sum over episodes of (best mean - chosen range's mean).
"""
from __future__ import annotations

import functools
import itertools
from typing import Any

import numpy as np

RANGES = (3.0, 6.0, 9.0)
STREAMS = ("stationary", "drifting", "switch")
RISING_STREAMS = ("rising", "late")
RISING = {"rising": ((0.6, 0.75, 0.95), (80.0, 400.0, 1200.0), 0.7),
          "late": ((0.7, 0.8, 0.95), (100.0, 500.0, 2500.0), 0.5)}
"""(a, tau at T = 5000, beta) of each rising stream."""


def means(stream: str, n_episodes: int) -> np.ndarray:
    """(T, 3) mean scaled return of each range at each episode (stationary and drifting streams)."""
    t = np.arange(n_episodes) / max(n_episodes - 1, 1)
    if stream == "stationary":
        return np.tile([0.3, 0.5, 0.7], (n_episodes, 1))
    if stream == "drifting":
        return np.stack([0.7 - 0.5 * t, np.full(n_episodes, 0.45), 0.2 + 0.5 * t], axis=1)
    if stream == "switch":
        late = np.arange(n_episodes) >= n_episodes // 2
        return np.where(late[:, None], [0.3, 0.5, 0.8], [0.8, 0.5, 0.3])
    raise ValueError(f"unknown stream {stream!r}; streams: {', '.join(STREAMS + RISING_STREAMS)}")


def _rising(stream: str, n_episodes: int) -> tuple[np.ndarray, np.ndarray, float]:
    if stream not in RISING:
        raise ValueError(f"unknown rising stream {stream!r}; rising streams: {', '.join(RISING_STREAMS)}")
    a, tau, beta = RISING[stream]
    return np.asarray(a), np.asarray(tau) * n_episodes / 5000, beta


def rising_means(stream: str, plays: np.ndarray, n_episodes: int) -> np.ndarray:
    """Every range's mean scaled return after `plays[i]` episodes at range i (a run of `n_episodes`)."""
    a, tau, beta = _rising(stream, n_episodes)
    plays = np.asarray(plays, dtype=np.float64)
    experience = plays + beta * (plays.sum() - plays)
    return a * (1 - np.exp(-experience / tau))


def _block_sum(a: float, tau: float, length: int, head_start: float) -> float:
    """sum_{u < length} a (1 - exp(-(u + head_start) / tau)): one block of plays, in closed form."""
    if length <= 0:
        return 0.0
    q = np.exp(-1.0 / tau)
    return float(a * (length - np.exp(-head_start / tau) * (1 - q ** length) / (1 - q)))


@functools.lru_cache(maxsize=None)
def oracle(stream: str, n_episodes: int) -> tuple[float, tuple[int, ...], tuple[int, int]]:
    """(total mean return, order of ranges, the two switch episodes) of the best phase schedule."""
    a, tau, beta = _rising(stream, n_episodes)
    grid = range(0, n_episodes + 1, max(1, n_episodes // 100))
    best: tuple[float, tuple[int, ...], tuple[int, int]] = (-np.inf, (), (0, 0))
    for order in itertools.permutations(range(len(a))):
        for s1 in grid:
            for s2 in (s for s in grid if s >= s1):
                starts, ends = (0, s1, s2), (s1, s2, n_episodes)
                # a range's first block starts after `start` episodes of the others: e = u + beta start
                total = sum(_block_sum(a[j], tau[j], e - s, beta * s) for j, s, e in zip(order, starts, ends))
                if total > best[0]:
                    best = (total, order, (s1, s2))
    return best


def oracle_choices(stream: str, n_episodes: int) -> np.ndarray:
    """The best phase schedule's range index at each episode."""
    _, order, (s1, s2) = oracle(stream, n_episodes)
    t = np.arange(n_episodes)
    return np.asarray(order)[(t >= s1).astype(int) + (t >= s2).astype(int)]


def play(controller: Any, stream: str, n_episodes: int, seed: int = 0, noise: float = 0.1, batch: int = 1,
         return_scale: float = 1.0) -> tuple[np.ndarray, float]:
    """(index of the range chosen at each episode, regret) of `controller` (over `RANGES`) on a stream."""
    rising = stream in RISING_STREAMS
    mu = None if rising else means(stream, n_episodes)
    rng = np.random.default_rng(seed)
    chosen = np.zeros(n_episodes, dtype=np.int64)
    earned = np.zeros(n_episodes)
    plays = np.zeros(len(RANGES), dtype=np.int64)
    index = {d: i for i, d in enumerate(RANGES)}
    for start in range(0, n_episodes, batch):
        ts = range(start, min(start + batch, n_episodes))
        picks = [controller.select(t) for t in ts]
        for t, d in zip(ts, picks):
            chosen[t] = index[float(d)]
        for t, d in zip(ts, picks):
            i = chosen[t]
            earned[t] = rising_means(stream, plays, n_episodes)[i] if rising else mu[t, i]
            plays[i] += 1
            controller.update(d, (earned[t] + noise * rng.standard_normal()) * return_scale)
    best = oracle(stream, n_episodes)[0] if rising else float(mu.max(axis=1).sum())
    return chosen, float(best - earned.sum())


def best_share(chosen: np.ndarray, stream: str, start: float = 0.75) -> float:
    """Share of the episodes from `start` (a fraction of T) on that chose that episode's best range
    (on a rising stream: the best phase schedule's range)."""
    n = len(chosen)
    answer = oracle_choices(stream, n) if stream in RISING_STREAMS else means(stream, n).argmax(axis=1)
    t0 = int(n * start)
    return float(np.mean(chosen[t0:] == answer[t0:]))
