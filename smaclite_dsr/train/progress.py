"""A one-line progress display on stderr (no dependency): steps, a status text, speed, time left.

On a terminal it redraws one line; otherwise (a log file) it prints a line every `every_s` seconds.

The time left is measured only from the steady part of a run: before the learner's first update an
env step costs a fraction of what it costs afterwards (Q-learning fills its buffer first), so a rate
taken from the start would promise a run 10x shorter than it is. Until `steady()` is called the line
says `eta ...`; from then on the rate is the steps per second since that call (which includes the
test episodes as they come), so the estimate settles within the first test interval.
"""
from __future__ import annotations

import sys
import time


def format_duration(seconds: float) -> str:
    """'42s', '3m05s', '2h07m'."""
    if seconds != seconds or seconds == float("inf"):
        return "?"
    s = int(round(seconds))
    if s < 60:
        return f"{s}s"
    if s < 3600:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s // 3600}h{(s % 3600) // 60:02d}m"


class Progress:
    def __init__(self, total: int, start: int = 0, enabled: bool = True, every_s: float = 30.0):
        self.total, self.enabled = total, enabled
        self.tty = enabled and sys.stderr.isatty()
        self.every_s = 0.25 if self.tty else every_s
        self.t0, self.n0 = time.perf_counter(), start
        self.steady_t: float | None = None
        self.steady_n = start
        self.last = 0.0

    def steady(self, n: int) -> None:
        """The run has reached its steady pace (the learner updates): measure the time left from here."""
        if self.steady_t is None:
            self.steady_t, self.steady_n = time.perf_counter(), n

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
        eta = "..." if left == float("inf") else format_duration(left)
        pct = 100.0 * n / self.total
        return f"{n:>11,}/{self.total:,} {pct:5.1f}% | {status} | {rate:,.0f} steps/s | eta {eta}"

    def update(self, n: int, status: str = "", force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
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
