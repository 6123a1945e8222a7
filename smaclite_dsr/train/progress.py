"""A one-line progress display on stderr (no dependency): steps, a status text, speed, time left.

On a terminal it redraws one line; otherwise (a log file) it prints a line every `every_s` seconds.
"""
from __future__ import annotations

import sys
import time


class Progress:
    def __init__(self, total: int, start: int = 0, enabled: bool = True, every_s: float = 30.0):
        self.total, self.enabled = total, enabled
        self.tty = enabled and sys.stderr.isatty()
        self.every_s = 0.25 if self.tty else every_s
        self.t0, self.n0 = time.perf_counter(), start
        self.last = 0.0

    def update(self, n: int, status: str = "", force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self.last < self.every_s:
            return
        self.last = now
        rate = (n - self.n0) / max(now - self.t0, 1e-9)
        left = (self.total - n) / rate if rate > 0 else float("inf")
        eta = f"{int(left // 60)}m{int(left % 60):02d}s" if left != float("inf") else "?"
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
