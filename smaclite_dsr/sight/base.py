"""What every sight-range controller is: asked for d at an episode start, told the return at its end.

A controller never sees networks or environments (docs/architecture.md, "The one idea"): the training
loop calls `select(t_env)` when an episode starts, `update(d, episode_return)` when it ends, and
`best()` for evaluation. `ReturnWindow` keeps the last `window` (range, scaled return) pairs; SW-UCB
decides from it, and the other controllers keep one only to report the same per-range statistics.
"""
from __future__ import annotations

import math
from typing import Any, Protocol, Sequence, runtime_checkable

import numpy as np


@runtime_checkable
class SightController(Protocol):
    ranges: tuple[float, ...]
    """The sight ranges this controller can choose from, in the order given."""

    def select(self, t_env: int = 0) -> float:
        """The sight range d of an episode that starts now (after `t_env` training env steps)."""

    def update(self, d: float, episode_return: float) -> None:
        """An episode played with range d ended with this (unscaled) return."""

    def best(self) -> float:
        """The range to evaluate with."""

    def stats(self) -> dict[float, tuple[float, int]]:
        """Per range: (mean scaled return, count) over the controller's window."""

    def state_dict(self) -> dict[str, Any]: ...

    def load_state_dict(self, state: dict[str, Any]) -> None: ...


MAX_RANGES = 1024
"""The most ranges a sight-range set may hold: every integer range up to the largest combat sight range
(1,024). A bandit over more arms cannot try each even once in a run's window of episodes."""


def check_ranges(ranges: Sequence[float], where: str = "", *, named: float | None = None,
                 servable: float | None = None, scenario: str = "this environment") -> tuple[float, ...]:
    """The one check of a set of sight ranges, whoever gives it (a flag, a method string, a config's
    `sight:` block, a controller's constructor): at least one range, each a positive finite number,
    no range twice; with `named` (the `--sight D` / `sight=D` that names a DSR or schedule setting,
    the paper's "d = 21 with DSR over {3, ..., 21}") that D is the set's largest range; with
    `servable` (the env's maximum sight range) that no range is above it. Errors start with `where`
    (the flag or field) when given."""
    lead = f"{where}: " if where else ""
    try:
        values = tuple(float(d) for d in ranges)
    except (TypeError, ValueError):
        raise ValueError(f"{lead}sight ranges must be numbers, got {list(ranges)!r}") from None
    if not values:
        raise ValueError(f"{lead}a sight-range set needs at least one range")
    if len(values) > MAX_RANGES:
        raise ValueError(f"{lead}a sight-range set holds at most {MAX_RANGES:,} ranges, got {len(values):,}")
    if any(not np.isfinite(d) or d <= 0 for d in values):
        raise ValueError(f"{lead}sight ranges must be positive and finite, got {list(ranges)}")
    if len(set(values)) != len(values):
        raise ValueError(f"{lead}sight ranges must be distinct, got {list(ranges)}")
    if named is not None and float(named) != max(values):
        raise ValueError(f"{lead}the setting's sight {float(named):g} must be the set's largest range "
                         f"({max(values):g}); leave it out otherwise")
    if servable is not None:
        too_big = [d for d in values if d > servable + 1e-9]
        if too_big:
            raise ValueError(f"{lead}sight range(s) {', '.join(f'{d:g}' for d in too_big)} are above the "
                             f"maximum sight range {servable:g} of {scenario}")
    return values


class ReturnWindow:
    """The last `size` episodes as (range index, scaled return), in a ring buffer.

    Sums are recomputed from the ring (`np.bincount`) rather than kept incrementally, so they never
    drift, and the raw ring is what gets saved, so a resumed run sums in exactly the same order.
    """

    def __init__(self, n_ranges: int, size: int):
        if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 1:
            raise ValueError(f"window size must be a positive integer, got {size!r}")
        self.n_ranges = n_ranges
        self.size = int(size)
        self.index = np.zeros(self.size, dtype=np.int64)
        self.value = np.zeros(self.size, dtype=np.float64)
        self.total = 0
        """Episodes recorded since the start (e in equation (3))."""

    def add(self, i: int, value: float) -> None:
        """Record a (scaled) return of range `i`; a NaN or an infinity is refused (one would poison the range's
        mean, and so its UCB, for a whole window)."""
        if not math.isfinite(value):
            raise ValueError(f"sight controller: the scaled return of an episode at range #{i} is {value!r}, not "
                             "a finite number (an env's reward, or a return_scale, out of range)")
        slot = self.total % self.size
        self.index[slot] = i
        self.value[slot] = value
        self.total += 1

    def __len__(self) -> int:
        return min(self.total, self.size)

    def counts(self) -> np.ndarray:
        n = len(self)
        return np.bincount(self.index[:n], minlength=self.n_ranges)

    def sums(self) -> np.ndarray:
        n = len(self)
        return np.bincount(self.index[:n], weights=self.value[:n], minlength=self.n_ranges)

    def means(self) -> np.ndarray:
        """Mean per range; NaN for a range with no episode in the window."""
        counts = self.counts()
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(counts > 0, self.sums() / np.maximum(counts, 1), np.nan)

    def state_dict(self) -> dict[str, Any]:
        return {"size": self.size, "index": self.index.tolist(), "value": self.value.tolist(), "total": self.total}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if int(state["size"]) != self.size or len(state["index"]) != self.size:
            raise ValueError(f"saved window has size {state['size']}, this controller's is {self.size}")
        self.index = np.asarray(state["index"], dtype=np.int64)
        self.value = np.asarray(state["value"], dtype=np.float64)
        self.total = int(state["total"])


def best_range(ranges: tuple[float, ...], means: np.ndarray) -> float:
    """The evaluation range of a controller that tracks means: the highest mean's range (the first
    range while none has been played)."""
    return ranges[0] if np.all(np.isnan(means)) else ranges[int(np.nanargmax(means))]


def range_index(ranges: tuple[float, ...], d: float) -> int:
    try:
        return ranges.index(float(d))
    except ValueError:
        raise ValueError(f"sight range {d!r} is not one of this controller's ranges {list(ranges)}") from None


def window_stats(ranges: tuple[float, ...], window: ReturnWindow) -> dict[float, tuple[float, int]]:
    means, counts = window.means(), window.counts()
    return {d: (float(m), int(n)) for d, m, n in zip(ranges, means, counts)}
