"""`FactoredSWUCB`: per-type DSR, one paper SW-UCB per agent group (unit type or agent slot).

Each episode every group's bandit picks its range; all are told the same team return (the team's
scaled return, the only reward there is). The groups' choices interact through the team's return, so
each bandit faces a non-stationary problem made by the others; the joint controller
(`JointSWUCB`) avoids that at the price of a product-sized set. A choice is a tuple of ranges, one
per group in `groups` order. Evaluation: each group's best window mean.

Symmetry: SW-UCB is deterministic, so bandits with the same set told the same returns make the same
choices for ever: with one set for every group, a plain factored controller *is* shared DSR, episode
for episode. Group g's bandit therefore lists its set rotated by g places (SW-UCB tries untried
ranges, and breaks ties, in the order given): from the first episodes the groups try different
combinations, and their statistics, and so their choices, part ways.
"""
from __future__ import annotations

from typing import Any, Mapping, Sequence

from smaclite_dsr.sight.swucb import SlidingWindowUCB


def rotated(ranges: Sequence[float], k: int) -> tuple[float, ...]:
    """The set with its first k mod len places moved to the end: (3, 6, 9) rotated by 1 is (6, 9, 3)."""
    r = tuple(ranges)
    k %= len(r)
    return r[k:] + r[:k]


class FactoredSWUCB:
    def __init__(self, groups: Mapping[str, Sequence[float]], c: float = 2.0, window: int = 5000,
                 return_scale: float = 1.0):
        if not groups:
            raise ValueError("per-type DSR needs at least one group")
        self.groups = tuple(groups)
        self.bandits = [SlidingWindowUCB(rotated(r, g), c=c, window=window, return_scale=return_scale)
                        for g, r in enumerate(groups.values())]
        self.ranges = tuple(sorted({d for b in self.bandits for d in b.ranges}))

    def select(self, t_env: int = 0) -> tuple[float, ...]:
        return tuple(b.select(t_env) for b in self.bandits)

    def update(self, d: Sequence[float], episode_return: float) -> None:
        if len(d) != len(self.bandits):
            raise ValueError(f"expected one range per group ({', '.join(self.groups)}), got {d!r}")
        for b, dg in zip(self.bandits, d):
            b.update(dg, episode_return)

    def best(self) -> tuple[float, ...]:
        return tuple(b.best() for b in self.bandits)

    def stats(self) -> dict[str, tuple[float, int]]:
        return {f"{g}_d{d:g}": v for g, b in zip(self.groups, self.bandits) for d, v in b.stats().items()}

    def state_dict(self) -> dict[str, Any]:
        return {"kind": "dsr_factored", "groups": {g: list(b.ranges) for g, b in zip(self.groups, self.bandits)},
                "bandits": [b.state_dict() for b in self.bandits]}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        mine = {g: list(b.ranges) for g, b in zip(self.groups, self.bandits)}
        if state.get("kind") != "dsr_factored" or state["groups"] != mine:
            raise ValueError(f"saved controller {state.get('kind')} {state.get('groups')} does not match {self!r}")
        for b, s in zip(self.bandits, state["bandits"]):
            b.load_state_dict(s)

    def __repr__(self) -> str:
        return "FactoredSWUCB(" + ", ".join(f"{g}=[{','.join(f'{d:g}' for d in b.ranges)}]"
                                            for g, b in zip(self.groups, self.bandits)) + ")"
