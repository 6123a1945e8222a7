"""`JointSWUCB`: per-type DSR as one paper SW-UCB over the product of the groups' sets.

An arm is a tuple of ranges, one per group (marine in {3, 6, 9} x medivac in {6, 9, 12}: 9 arms);
the paper's `SlidingWindowUCB` runs unchanged over the arms' numbers 1..K. It sees the interactions
between groups that the factored controller cannot, and needs every combination tried: with many
groups the product grows fast (the window must hold several episodes of each arm).
"""
from __future__ import annotations

import itertools
from typing import Any, Mapping, Sequence

from smaclite_dsr.sight.swucb import SlidingWindowUCB


class JointSWUCB:
    def __init__(self, groups: Mapping[str, Sequence[float]], c: float = 2.0, window: int = 5000,
                 return_scale: float = 1.0):
        if not groups:
            raise ValueError("per-type DSR needs at least one group")
        self.groups = tuple(groups)
        self.sets = {g: tuple(float(d) for d in r) for g, r in groups.items()}
        self.arms = list(itertools.product(*self.sets.values()))
        self._arm_of = {arm: k for k, arm in enumerate(self.arms)}
        self.bandit = SlidingWindowUCB([float(k + 1) for k in range(len(self.arms))], c=c, window=window,
                                       return_scale=return_scale)
        self.ranges = tuple(sorted({d for r in self.sets.values() for d in r}))

    def select(self, t_env: int = 0) -> tuple[float, ...]:
        return self.arms[int(self.bandit.select(t_env)) - 1]

    def update(self, d: Sequence[float], episode_return: float) -> None:
        arm = tuple(float(x) for x in d)
        if arm not in self._arm_of:
            raise ValueError(f"{d!r} is not a combination of this controller's sets {self.sets}")
        self.bandit.update(float(self._arm_of[arm] + 1), episode_return)

    def best(self) -> tuple[float, ...]:
        return self.arms[int(self.bandit.best()) - 1]

    def stats(self) -> dict[str, tuple[float, int]]:
        return {"joint_" + "_".join(f"{g}{d:g}" for g, d in zip(self.groups, self.arms[int(k) - 1])): v
                for k, v in self.bandit.stats().items()}

    def state_dict(self) -> dict[str, Any]:
        return {"kind": "dsr_joint", "groups": {g: list(r) for g, r in self.sets.items()},
                "bandit": self.bandit.state_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state.get("kind") != "dsr_joint" or state["groups"] != {g: list(r) for g, r in self.sets.items()}:
            raise ValueError(f"saved controller {state.get('kind')} {state.get('groups')} does not match {self!r}")
        self.bandit.load_state_dict(state["bandit"])

    def __repr__(self) -> str:
        return f"JointSWUCB({len(self.arms)} arms over " + " x ".join(
            f"{g}[{','.join(f'{d:g}' for d in r)}]" for g, r in self.sets.items()) + ")"
