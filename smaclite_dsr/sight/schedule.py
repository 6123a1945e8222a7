"""`Schedule(ranges, t_max)`: the fixed progressive schedule of section 4.3 (e.g. 2, 4, 6, 8, 10).

Training is split into len(ranges) equal phases of env steps; an episode starting at step t uses
ranges[min(M - 1, t * M // t_max)]. Evaluation uses the range of the current phase (the one the
agents are being trained on).
"""
from __future__ import annotations

from typing import Any, Sequence

from smaclite_dsr.sight.base import ReturnWindow, check_ranges, range_index, window_stats


class Schedule:
    def __init__(self, ranges: Sequence[float], t_max: int, return_scale: float = 1.0, window: int = 5000):
        self.ranges = check_ranges(ranges)
        if isinstance(t_max, bool) or not isinstance(t_max, int) or t_max < 1:
            raise ValueError(f"t_max must be a positive integer, got {t_max!r}")
        self.t_max = t_max
        self.return_scale = float(return_scale)
        self.t_env = 0
        self.window = ReturnWindow(len(self.ranges), window)
        """Only for the per-range statistics of the logs."""

    def phase(self, t_env: int) -> int:
        m = len(self.ranges)
        return min(m - 1, max(0, int(t_env)) * m // self.t_max)

    def select(self, t_env: int = 0) -> float:
        self.t_env = max(self.t_env, int(t_env))
        return self.ranges[self.phase(t_env)]

    def update(self, d: float, episode_return: float) -> None:
        self.window.add(range_index(self.ranges, d), float(episode_return) / self.return_scale)

    def best(self) -> float:
        return self.ranges[self.phase(self.t_env)]

    def stats(self) -> dict[float, tuple[float, int]]:
        return window_stats(self.ranges, self.window)

    def state_dict(self) -> dict[str, Any]:
        return {"kind": "schedule", "ranges": list(self.ranges), "t_max": self.t_max, "t_env": self.t_env,
                "window": self.window.state_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state.get("kind") != "schedule" or tuple(state["ranges"]) != self.ranges:
            raise ValueError(f"saved controller {state.get('kind')} {state.get('ranges')} does not match {self!r}")
        self.t_env = int(state["t_env"])
        self.window.load_state_dict(state["window"])

    def __repr__(self) -> str:
        return f"Schedule([{','.join(f'{d:g}' for d in self.ranges)}], t_max={self.t_max})"
