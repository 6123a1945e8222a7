"""`FactoredSWUCB`: per-type DSR, one paper SW-UCB per agent group (unit type or agent slot).

Each episode every group's bandit picks its range; all are told the same team return (the team's
scaled return, the only reward there is). The groups' choices interact through the team's return, so
each bandit faces a non-stationary problem made by the others; the joint controller
(`JointSWUCB`) avoids that at the price of a product-sized set. A choice is a tuple of ranges, one
per group in `groups` order. Evaluation: each group's best window mean.
"""
from __future__ import annotations

from typing import Any, Mapping, Sequence

from smaclite_dsr.sight.swucb import SlidingWindowUCB


class FactoredSWUCB:
    def __init__(self, groups: Mapping[str, Sequence[float]], c: float = 2.0, window: int = 5000,
                 return_scale: float = 1.0):
        if not groups:
            raise ValueError("per-type DSR needs at least one group")
        self.groups = tuple(groups)
        self.bandits = [SlidingWindowUCB(r, c=c, window=window, return_scale=return_scale) for r in groups.values()]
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
