"""What the index bandits share (D-UCB, SW Thompson sampling, learning progress, R-ed-UCB): untried
ranges go first, the least recently selected of them first, so N envs starting together spread over
them (as SW-UCB does)."""
from __future__ import annotations

import numpy as np


class SelectionOrder:
    """When each range was last selected (a counter, -1: never), for spreading untried picks."""

    def __init__(self, n_ranges: int):
        self.n_selected = 0
        self.last_selected = np.full(n_ranges, -1, dtype=np.int64)

    def pick_untried(self, untried: np.ndarray) -> int:
        """The least recently selected of `untried` (then the one given first)."""
        return int(untried[np.argmin(self.last_selected[untried])])

    def highest(self, scores: np.ndarray) -> int:
        """An index bandit's pick: an untried range (score +inf) first, else the highest score;
        recorded as chosen."""
        untried = np.flatnonzero(np.isinf(scores))
        return self.chosen(self.pick_untried(untried) if untried.size else int(np.argmax(scores)))

    def chosen(self, i: int) -> int:
        self.last_selected[i] = self.n_selected
        self.n_selected += 1
        return i

    def state_dict(self) -> dict:
        return {"n_selected": self.n_selected, "last_selected": self.last_selected.tolist()}

    def load_state_dict(self, state: dict) -> None:
        self.n_selected = int(state["n_selected"])
        self.last_selected = np.asarray(state["last_selected"], dtype=np.int64)
