"""The cost of seeing: a controller's objective becomes scaled return - lambda * cost(d).

    cost "range":  cost(d) = d          (sensor power growing with reach)
    cost "area":   cost(d) = d^2        (the area swept, pi d^2 up to a constant folded into lambda)
    cost "table":  cost(d) = table[d]   (any measured cost per range)

Returns are divided by the scenario's `return_scale` before any controller sees them (combat maps:
SMAC's reward normalised to 20, so a won battle scores about 1; LBF: returns already in [0, 1];
RWARE: deliveries per episode, return_scale 1), so lambda is "scaled return given up per unit of cost": on a
combat map with cost "range", lambda = 0.01 trades d = 9 against d = 3 for 0.06 of a win's return.
With one range per agent the cost is the mean over agents, cost(d) = sum_g share_g cost(d_g), where
share_g is the share of the team's agents in group g (averaged over the first episodes' rosters on
dynamic-team maps, whose teams vary).

`CostAware` wraps any controller: it passes the loop's returns on less lambda * cost * return_scale,
so the wrapped controller's own scaling gives the objective above; its statistics are of the
objective, not of the return (the return is logged under train/ as always).
"""
from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

COSTS = ("none", "range", "area", "table")


class SensingCost:
    def __init__(self, kind: str, lam: float, table: Mapping[float, float] | None = None,
                 shares: Sequence[float] | None = None):
        if kind not in COSTS:
            raise ValueError(f"sensing cost must be one of {list(COSTS)}, got {kind!r}")
        if not np.isfinite(lam) or lam < 0:
            raise ValueError(f"the cost weight lambda must be >= 0, got {lam!r}")
        self.kind, self.lam = kind, float(lam)
        self.table = {float(d): float(c) for d, c in (table or {}).items()}
        if kind == "table" and not self.table:
            raise ValueError("sensing cost 'table' needs a cost per range (cost_table)")
        self.shares = None if shares is None else np.asarray(shares, dtype=np.float64)

    def of_range(self, d: float) -> float:
        if self.kind == "range":
            return float(d)
        if self.kind == "area":
            return float(d) ** 2
        if self.kind == "table":
            try:
                return self.table[float(d)]
            except KeyError:
                raise ValueError(f"cost_table has no cost for range {d:g} (it has "
                                 f"{', '.join(f'{k:g}' for k in sorted(self.table))})") from None
        return 0.0

    def of(self, choice: float | Sequence[float]) -> float:
        """Cost of a choice: one range, or one per group (weighted by the groups' agent shares)."""
        if isinstance(choice, (int, float, np.floating, np.integer)):
            return self.of_range(float(choice))
        costs = np.array([self.of_range(d) for d in choice])
        shares = self.shares if self.shares is not None else np.full(len(costs), 1 / len(costs))
        return float(costs @ shares)


class CostAware:
    """A controller whose objective is scaled return minus lambda * cost(d)."""

    def __init__(self, inner: Any, cost: SensingCost, return_scale: float):
        self.inner, self.cost, self.return_scale = inner, cost, float(return_scale)
        self.ranges = inner.ranges
        if hasattr(inner, "groups"):
            self.groups = inner.groups

    def select(self, t_env: int = 0):
        return self.inner.select(t_env)

    def update(self, d, episode_return: float) -> None:
        self.inner.update(d, float(episode_return) - self.cost.lam * self.cost.of(d) * self.return_scale)

    def best(self):
        return self.inner.best()

    def stats(self):
        return self.inner.stats()

    def state_dict(self) -> dict[str, Any]:
        return {"kind": "cost", "cost": self.cost.kind, "lambda": self.cost.lam, "inner": self.inner.state_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state.get("kind") != "cost" or state["cost"] != self.cost.kind or state["lambda"] != self.cost.lam:
            raise ValueError(f"saved controller {state.get('kind')} (cost {state.get('cost')}, lambda "
                             f"{state.get('lambda')}) does not match {self!r}")
        self.inner.load_state_dict(state["inner"])

    def __repr__(self) -> str:
        return f"CostAware({self.inner!r}, cost={self.cost.kind}, lambda={self.cost.lam:g})"
