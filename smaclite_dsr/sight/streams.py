"""Synthetic return streams with known answers, to test and compare controllers without training.

A stream gives, for each episode t of T, every range's mean scaled return; an episode's return is
its range's mean plus Gaussian noise. The answer at t is the range of highest mean. Three shapes
(means over three ranges, best last at the end in each):

    stationary   0.3, 0.5, 0.7 throughout
    drifting     range 1 falls linearly from 0.7 to 0.2 while range 3 rises from 0.2 to 0.7
                 (a policy that learns to use more sight)
    switch       0.8, 0.5, 0.3 until T/2, then 0.3, 0.5, 0.8 (an abrupt change of what pays)

`play` runs a controller on a stream (one episode at a time, or `batch` episodes selected together
before their returns arrive, as with parallel envs) and returns its choices and its regret: the sum
over episodes of (best mean - chosen range's mean).
"""
from __future__ import annotations

from typing import Any

import numpy as np

RANGES = (3.0, 6.0, 9.0)
STREAMS = ("stationary", "drifting", "switch")


def means(stream: str, n_episodes: int) -> np.ndarray:
    """(T, 3) mean scaled return of each range at each episode."""
    t = np.arange(n_episodes) / max(n_episodes - 1, 1)
    if stream == "stationary":
        return np.tile([0.3, 0.5, 0.7], (n_episodes, 1))
    if stream == "drifting":
        return np.stack([0.7 - 0.5 * t, np.full(n_episodes, 0.45), 0.2 + 0.5 * t], axis=1)
    if stream == "switch":
        late = np.arange(n_episodes) >= n_episodes // 2
        return np.where(late[:, None], [0.3, 0.5, 0.8], [0.8, 0.5, 0.3])
    raise ValueError(f"unknown stream {stream!r}; streams: {', '.join(STREAMS)}")


def play(controller: Any, stream: str, n_episodes: int, seed: int = 0, noise: float = 0.1, batch: int = 1,
         return_scale: float = 1.0) -> tuple[np.ndarray, float]:
    """(index of the range chosen at each episode, regret) of `controller` (over `RANGES`) on a stream."""
    mu = means(stream, n_episodes)
    rng = np.random.default_rng(seed)
    chosen = np.zeros(n_episodes, dtype=np.int64)
    index = {d: i for i, d in enumerate(RANGES)}
    for start in range(0, n_episodes, batch):
        ts = range(start, min(start + batch, n_episodes))
        picks = [controller.select(t) for t in ts]
        for t, d in zip(ts, picks):
            chosen[t] = index[float(d)]
        for t, d in zip(ts, picks):
            controller.update(d, (mu[t, chosen[t]] + noise * rng.standard_normal()) * return_scale)
    regret = float((mu.max(axis=1) - mu[np.arange(n_episodes), chosen]).sum())
    return chosen, regret


def best_share(chosen: np.ndarray, stream: str, start: float = 0.75) -> float:
    """Share of the episodes from `start` (a fraction of T) on that chose that episode's best range."""
    mu = means(stream, len(chosen))
    t0 = int(len(chosen) * start)
    return float(np.mean(chosen[t0:] == mu[t0:].argmax(axis=1)))


