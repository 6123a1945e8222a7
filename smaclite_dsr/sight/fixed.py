"""`Fixed(d)`: the baseline, one sight range for every episode."""
from __future__ import annotations

from typing import Any

from smaclite_dsr.sight.base import ReturnWindow, check_ranges, range_index, window_stats


class Fixed:
    def __init__(self, d: float, return_scale: float = 1.0, window: int = 5000):
        self.ranges = check_ranges([d])
        self.d = self.ranges[0]
        self.return_scale = float(return_scale)
        self.window = ReturnWindow(1, window)
        """Only for the per-range statistics of the logs; it never changes the choice."""

    def select(self, t_env: int = 0) -> float:
        return self.d

    def update(self, d: float, episode_return: float) -> None:
        self.window.add(range_index(self.ranges, d), float(episode_return) / self.return_scale)

    def best(self) -> float:
        return self.d

    def stats(self) -> dict[float, tuple[float, int]]:
        return window_stats(self.ranges, self.window)

    def state_dict(self) -> dict[str, Any]:
        return {"kind": "fixed", "ranges": list(self.ranges), "window": self.window.state_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state.get("kind") != "fixed" or tuple(state["ranges"]) != self.ranges:
            raise ValueError(f"saved controller {state.get('kind')} {state.get('ranges')} does not match "
                             f"Fixed({self.d:g})")
        self.window.load_state_dict(state["window"])

    def __repr__(self) -> str:
        return f"Fixed({self.d:g})"
