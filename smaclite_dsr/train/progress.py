"""A one-line progress display on stderr (no dependency): steps, a status text, speed, time left.

On a terminal it redraws one line; otherwise (a log file) it prints a line every `every_s` seconds.

The time left is measured only from the steady part of a run: before the learner's first update an
env step costs a fraction of what it costs afterwards (Q-learning fills its buffer first), so a rate
taken from the start would promise a run 10x shorter than it is. The loop calls `steady()` once the
learner updates; until then (and for `warmup_s` at least) the line says `eta ...`; from then on the
rate is the steps per second since that point, which includes the test episodes as they come.
`measure_s` seconds into the steady part the whole run's time is estimated once (`estimate_s`), and
a run that needs more than `long_s` more says so on a line of its own, so a long run is never left
running unawares.
"""
from __future__ import annotations

import sys
import time

LONG_RUN_S = 3600.0
"""A run whose estimated time left is above this is announced as long."""


def duration(seconds: float) -> str:
    """'45s', '12m30s', '3h05m'; '?' for an unknown (infinite or NaN) time."""
    if seconds != seconds or seconds == float("inf"):
        return "?"
    s = int(round(seconds))
    if s >= 3600:
        return f"{s // 3600}h{s % 3600 // 60:02d}m"
    if s >= 60:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s}s"


class Progress:
    def __init__(self, total: int, start: int = 0, enabled: bool = True, every_s: float = 30.0,
                 warmup_s: float = 10.0, measure_s: float = 30.0, long_s: float = LONG_RUN_S):
        self.total, self.enabled = total, enabled
        self.tty = enabled and sys.stderr.isatty()
        self.every_s = 0.25 if self.tty else every_s
        self.t0, self.n0 = time.perf_counter(), start
        self.warmup_s, self.measure_s, self.long_s = warmup_s, measure_s, long_s
        self.steady_t: float | None = None
        self.steady_n = start
        self.last = 0.0
        self.estimate_s: float | None = None
        """Seconds the whole run takes at the steady speed (None until measured)."""

    def steady(self, n: int) -> None:
        """The run has reached its steady pace (the learner updates): measure the time left from here
        (or from the end of the warm-up, if that is later)."""
        if self.steady_t is None:
            now = time.perf_counter()
            if now - self.t0 >= self.warmup_s:
                self.steady_t, self.steady_n = now, n

    def eta_seconds(self, n: int, now: float | None = None) -> float:
        """Seconds left at step n, or inf while the steady rate is unknown."""
        now = time.perf_counter() if now is None else now
        if self.steady_t is None or n <= self.steady_n or now <= self.steady_t:
            return float("inf")
        rate = (n - self.steady_n) / (now - self.steady_t)
        return (self.total - n) / rate

    def line(self, n: int, status: str = "", now: float | None = None) -> str:
        now = time.perf_counter() if now is None else now
        rate = (n - self.n0) / max(now - self.t0, 1e-9)
        left = self.eta_seconds(n, now)
        eta = "..." if left == float("inf") else duration(left)
        pct = 100.0 * n / self.total
        return f"{n:>11,}/{self.total:,} {pct:5.1f}% | {status} | {rate:,.0f} steps/s | eta {eta}"

    def _estimate(self, n: int, now: float) -> None:
        """Once, `measure_s` into the steady part: the run's whole time, and a note when it is long."""
        if self.estimate_s is not None or self.steady_t is None or now - self.steady_t < self.measure_s:
            return
        left = self.eta_seconds(n, now)
        if left == float("inf"):
            return
        self.estimate_s = (now - self.t0) + left
        if left > self.long_s:
            rate = (n - self.steady_n) / (now - self.steady_t)
            self._write_line(f"note: at the measured {rate:,.0f} steps/s this run needs about {duration(left)} more "
                             f"({self.total - n:,} of {self.total:,} steps left); a smaller --t-max shortens it")

    def _write_line(self, text: str) -> None:
        sys.stderr.write(("\r" + " " * 100 + "\r" if self.tty else "") + text + "\n")
        sys.stderr.flush()

    def update(self, n: int, status: str = "", force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        self._estimate(n, now)
        if not force and now - self.last < self.every_s:
            return
        self.last = now
        line = self.line(n, status, now)
        if self.tty:
            sys.stderr.write("\r" + line[:160].ljust(100))
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled and self.tty:
            sys.stderr.write("\n")
            sys.stderr.flush()
