"""Statistics of final results, with the field's library (`rliable`, Agarwal et al. 2021, "Deep RL at
the edge of the statistical precipice"): numbers only; `experiments.figures` draws them.

- the interquartile mean (IQM: the mean of the middle 50% of runs, scipy's 25% trimmed mean) of each
  method's final scores, with a stratified bootstrap 95% confidence interval (runs resampled with
  replacement within each task);
- the probability of improvement P(X > Y) of one method over another (the Mann-Whitney U statistic
  over pairs of runs, averaged over tasks), with its bootstrap 95% interval;
- performance profiles: the fraction of runs whose score exceeds tau, over a grid of tau, with bands;
- a plain mean with its bootstrap interval (the plateau check: a cell's mean slope at the end of training).

Scores are arrays `[runs, tasks]`; a method of one scenario is `[seeds, 1]`. With fewer than
`MIN_SEEDS` runs a bootstrap interval only restates the few values there are, so every result says
whether its intervals mean anything (`meaningful`), and the tables print that beside the numbers.
"""
from __future__ import annotations

import warnings
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Iterator, Mapping, Sequence

import numpy as np

MIN_SEEDS = 3
"""Fewest runs per method (and task) for which a bootstrap interval is reported as meaningful."""
REPS = 2000
"""Bootstrap replications (rliable's default for profiles; its 50,000 for intervals change the
third decimal of a 5-seed interval and cost 25x the time)."""
CONFIDENCE = 0.95


@dataclass(frozen=True)
class Interval:
    """A point estimate with its bootstrap confidence interval, over `runs` runs per task."""

    value: float
    low: float
    high: float
    runs: int

    @property
    def meaningful(self) -> bool:
        return self.runs >= MIN_SEEDS

    def text(self, digits: int = 3) -> str:
        """'0.812 [0.700, 0.900]', or with a marker when the interval means nothing."""
        if not np.isfinite(self.value):
            return "-"
        out = f"{self.value:.{digits}f} [{self.low:.{digits}f}, {self.high:.{digits}f}]"
        return out if self.meaningful else f"{out} (n={self.runs} < {MIN_SEEDS}: CI not meaningful)"


def _matrix(scores: np.ndarray | Sequence[float]) -> np.ndarray:
    """Scores as `[runs, tasks]` floats: a 1-D array is one task's runs."""
    a = np.asarray(scores, dtype=np.float64)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2:
        raise ValueError(f"scores must be [runs] or [runs, tasks], got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError("scores must be finite (a run without a test point has no score: leave it out)")
    return a


def _random_state(seed: int):
    return np.random.RandomState(seed)  # rliable's bootstrap (the `arch` package) takes a RandomState


@contextmanager
def _bootstrap(seed: int) -> Iterator[None]:
    """Seeded, quiet bootstraps. rliable's stratified bootstrap draws its resamples from numpy's global
    generator whatever `random_state` it is given, so the global generator is seeded for the call and
    its state put back afterwards (nothing else sees the change); and rliable hands `arch` a
    `random_state`, which arch 7 deprecates with a FutureWarning per call."""
    saved = np.random.get_state()
    np.random.seed(seed)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)
            yield
    finally:
        np.random.set_state(saved)


def _estimate(scores: np.ndarray | Sequence[float], aggregate, reps: int, seed: int) -> Interval:
    """`aggregate` (a [runs, tasks] matrix -> a scalar) of the scores with a stratified bootstrap 95%
    interval; one run gives its own value as the interval, none gives NaN."""
    from rliable import library

    a = _matrix(scores)
    if a.shape[0] == 0:
        return Interval(float("nan"), float("nan"), float("nan"), 0)
    if a.shape[0] == 1:
        v = float(aggregate(a))
        return Interval(v, v, v, 1)
    with _bootstrap(seed):
        point, ci = library.get_interval_estimates({"x": a}, lambda x: np.array([aggregate(x)]), reps=reps,
                                                   confidence_interval_size=CONFIDENCE,
                                                   random_state=_random_state(seed))
    return Interval(float(point["x"][0]), float(ci["x"][0, 0]), float(ci["x"][1, 0]), a.shape[0])


def iqm(scores: np.ndarray | Sequence[float], reps: int = REPS, seed: int = 0) -> Interval:
    """IQM of the scores with a stratified bootstrap 95% interval."""
    from rliable import metrics

    return _estimate(scores, metrics.aggregate_iqm, reps, seed)


def mean(scores: np.ndarray | Sequence[float], reps: int = REPS, seed: int = 0) -> Interval:
    """The mean of the scores with a stratified bootstrap 95% interval (a cell's mean slope, say)."""
    return _estimate(scores, np.mean, reps, seed)


def probability_of_improvement(x: np.ndarray | Sequence[float], y: np.ndarray | Sequence[float],
                               reps: int = REPS, seed: int = 0) -> Interval:
    """P(X > Y): the chance that a run of X beats a run of Y on a task (ties count half), averaged over
    tasks, with a bootstrap 95% interval (runs of X and of Y resampled independently, per task).
    `runs` is the smaller of the two run counts."""
    from rliable import library, metrics

    a, b = _matrix(x), _matrix(y)
    if a.shape[1] != b.shape[1]:
        raise ValueError(f"X and Y must have the same tasks, got {a.shape[1]} and {b.shape[1]}")
    runs = min(a.shape[0], b.shape[0])
    if runs == 0:
        return Interval(float("nan"), float("nan"), float("nan"), 0)
    value = float(metrics.probability_of_improvement(a, b))
    if runs == 1:
        return Interval(value, value, value, 1)
    with _bootstrap(seed):
        _, ci = library.get_interval_estimates({"xy": [a, b]},
                                               lambda s, t: np.array([metrics.probability_of_improvement(s, t)]),
                                               reps=reps, confidence_interval_size=CONFIDENCE,
                                               random_state=_random_state(seed))
    return Interval(value, float(ci["xy"][0, 0]), float(ci["xy"][1, 0]), runs)


@dataclass(frozen=True)
class Profile:
    """A performance profile: at each tau, the fraction of runs scoring above it, and its 95% band."""

    taus: np.ndarray
    fraction: np.ndarray
    low: np.ndarray
    high: np.ndarray
    runs: int


def performance_profiles(scores: Mapping[str, np.ndarray | Sequence[float]], taus: np.ndarray | None = None,
                         reps: int = REPS, seed: int = 0) -> dict[str, Profile]:
    """Score distributions of each method over a common tau grid (default: 101 points spanning every
    score), with stratified bootstrap bands."""
    from rliable import library

    mats = {k: _matrix(v) for k, v in scores.items() if np.size(v)}
    if not mats:
        return {}
    if taus is None:
        lo = min(float(m.min()) for m in mats.values())
        hi = max(float(m.max()) for m in mats.values())
        taus = np.linspace(lo, hi if hi > lo else lo + 1.0, 101)
    taus = np.asarray(taus, dtype=np.float64)
    out = {}
    for k, m in mats.items():  # rliable's own profile function, bootstrapped with a seeded state
        with _bootstrap(seed):
            point, ci = library.get_interval_estimates({k: m}, lambda s: library.score_distributions(s, taus),
                                                       reps=reps, confidence_interval_size=CONFIDENCE,
                                                       random_state=_random_state(seed))
        out[k] = Profile(taus, np.asarray(point[k]), np.asarray(ci[k][0]), np.asarray(ci[k][1]), m.shape[0])
    return out


# ----- records for reports: one row per method, one per compared pair ------------------------------
def method_rows(scores: Mapping[str, np.ndarray | Sequence[float]], reps: int = REPS, seed: int = 0) -> list[dict]:
    """Per method: IQM and its interval, the run count, and whether the interval is meaningful."""
    rows = []
    for method, values in scores.items():
        est = iqm(values, reps=reps, seed=seed) if np.size(values) else Interval(np.nan, np.nan, np.nan, 0)
        rows.append({"method": method, "iqm": est.value, "iqm_low": est.low, "iqm_high": est.high,
                     "seeds": est.runs, "meaningful": est.meaningful})
    return rows


def improvement_rows(scores: Mapping[str, np.ndarray | Sequence[float]], pairs: Sequence[tuple[str, str]],
                     reps: int = REPS, seed: int = 0) -> list[dict]:
    """Per pair (X, Y): P(X > Y) with its interval; pairs where either side has no run are left out."""
    rows = []
    for x, y in pairs:
        if not (np.size(scores.get(x, ())) and np.size(scores.get(y, ()))):
            continue
        est = probability_of_improvement(scores[x], scores[y], reps=reps, seed=seed)
        rows.append({"x": x, "y": y, "p": est.value, "p_low": est.low, "p_high": est.high, "seeds": est.runs,
                     "meaningful": est.meaningful})
    return rows
