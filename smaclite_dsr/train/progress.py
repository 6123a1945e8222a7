"""A one-line progress display on stderr (no dependency): steps, a status text, speed, time left.

On a terminal it redraws one line; otherwise (a log file) it prints a line every `every_s` seconds.
Early on it measures the speed once (over `measure_s` seconds after the first `warmup_s`, which cover
start-up and, for replay-buffer learners, the first updates) and, when the steps left would take more
than `long_s` at that speed, says so on a line of its own, so a long run is never started unawares.
"""
from __future__ import annotations

import sys
import time

LONG_RUN_S = 3600.0
"""A run whose estimated time is above this is announced as long."""


def duration(seconds: float) -> str:
    """3h05m, 12m30s, 45s."""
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
        self.last = 0.0
        self.warmup_s, self.measure_s, self.long_s = warmup_s, measure_s, long_s
        self._mark: tuple[float, int] | None = None
        self.estimate_s: float | None = None
        """Seconds the whole run takes at the early measured speed (None until measured)."""

    def _measure(self, now: float, n: int) -> None:
        if self._mark is None:
            if now - self.t0 >= self.warmup_s:
                self._mark = (now, n)
            return
        t_mark, n_mark = self._mark
        if now - t_mark < self.measure_s or n <= n_mark:
            return
        rate = (n - n_mark) / (now - t_mark)
        left = (self.total - n) / rate
        self.estimate_s = (now - self.t0) + left
        if left > self.long_s:
            self._write_line(f"note: at the measured {rate:,.0f} steps/s this run needs about {duration(left)} more "
                             f"({self.total - n:,} of {self.total:,} steps left); a smaller --t-max shortens it")

    def _write_line(self, text: str) -> None:
        sys.stderr.write(("\r" + " " * 100 + "\r" if self.tty else "") + text + "\n")
        sys.stderr.flush()

    def update(self, n: int, status: str = "", force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if self.estimate_s is None:
            self._measure(now, n)
        if not force and now - self.last < self.every_s:
            return
        self.last = now
        rate = (n - self.n0) / max(now - self.t0, 1e-9)
        left = (self.total - n) / rate if rate > 0 else float("inf")
        eta = duration(left) if left != float("inf") else "?"
        pct = 100.0 * n / self.total
        line = f"{n:>11,}/{self.total:,} {pct:5.1f}% | {status} | {rate:,.0f} steps/s | eta {eta}"
        if self.tty:
            sys.stderr.write("\r" + line[:160].ljust(100))
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled and self.tty:
            sys.stderr.write("\n")
            sys.stderr.flush()
