"""Which controller a run uses: `SightSpec` (and its flat YAML form), the CLI's flags over a config's
spec, and `build_controller` (a registry lookup for mode dsr). How each is spelled is `grammar`'s.

    --sight 21                      Fixed(21)
    --dsr 3,6,9,12,15,18,21         SlidingWindowUCB over that set (c = --ucb-c, w = --ucb-window)
    --dsr 1:21:0.5 --controller halving    another bandit of `registry` (ducb, swts, exp3, halving,
                                    progress, rising); A:B[:STEP] is the grid A, A+STEP, ..., B
    --dsr-per-type marine=3,6,9 medivac=6,9,12     one SW-UCB per unit type (or agent<i>) group;
                                    with --dsr-joint, one SW-UCB over the product of the sets
    --sight-cost area --cost-lambda 0.001          objective: scaled return - lambda * cost(d)
    --schedule 2,4,6,8,10           Schedule over five equal phases of t_max
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from smaclite_dsr.sight import registry
from smaclite_dsr.sight.base import SightController, check_ranges
from smaclite_dsr.sight.cost import COSTS, CostAware, SensingCost
from smaclite_dsr.sight.factored import FactoredSWUCB
from smaclite_dsr.sight.fixed import Fixed
from smaclite_dsr.sight.grammar import CLI_SPELLING, MODES, as_items, check_setting, cli_modifiers, parse_sight, variant
from smaclite_dsr.sight.joint import JointSWUCB
from smaclite_dsr.sight.schedule import Schedule

DSR_STEP = {"combat": 3.0, "dynamic_team": 3.0, "lbf": 2.0, "rware": 1.0}
"""The spacing of the paper's DSR sets, per scenario kind (section 4.1)."""
PAPER_LARGEST = {"combat": 21.0, "dynamic_team": 21.0, "lbf": 10.0, "rware": 5.0}
"""The largest sight range of the paper's settings, per scenario kind (section 4.1: SMAC's d = 9, 15, 21;
LBF's 6, 10; RWARE's 3, 5)."""


def paper_set(kind: str, d: float) -> tuple[float, ...]:
    """The paper's DSR set ending at d: multiples of the kind's spacing up to d (and d itself)."""
    step = DSR_STEP.get(kind, 1.0)
    out = [step * k for k in range(1, int(math.floor(d / step + 1e-9)) + 1)]
    if not out or abs(out[-1] - d) > 1e-9:
        out.append(float(d))
    return tuple(out)


@dataclass(frozen=True)
class SightSpec:
    """A run's sight setting. Its YAML form (config.yaml's `sight:`) is flat: these fields, with the
    controller's constants beside them under their own keys (`registry`); `from_flat` reads it,
    `to_dict` writes it."""

    mode: str = "fixed"
    """fixed, dsr (SW-UCB) or schedule."""
    ranges: tuple[float, ...] = ()
    """The range set; empty with mode fixed means the scenario's default sight range."""
    ucb_c: float = registry.DEFAULT_UCB_C
    """SW-UCB exploration constant c (paper: 2); also D-UCB's and per-type DSR's."""
    ucb_window: int = registry.DEFAULT_UCB_WINDOW
    """SW-UCB sliding window w, in episodes (paper: 5000); also SW Thompson sampling's, and every
    controller's window of per-range statistics."""
    controller: str = "swucb"
    """The bandit of mode dsr: a name in sight/registry.py (swucb, the paper's, by default)."""
    settings: Any = None
    """The controller's own constants (its settings dataclass in `registry`; None: its defaults)."""
    per_type: tuple[tuple[str, tuple[float, ...]], ...] = ()
    """Per-type DSR: (group, ranges) pairs, a group being a unit type or agent<i>; YAML: a mapping."""
    joint: bool = False
    """Per-type DSR with one SW-UCB over the product of the groups' sets (default: one per group)."""
    cost: str = "none"
    """Sensing cost of the DSR objective: none, range (d), area (d^2) or table (cost_table)."""
    cost_lambda: float = 0.0
    """Weight lambda of the sensing cost: the controller maximises scaled return - lambda * cost(d)."""
    cost_table: tuple[tuple[float, float], ...] = ()
    """Cost per range for cost: table, as (range, cost) pairs; YAML: a mapping."""

    def __post_init__(self):
        for name in ("per_type", "cost_table"):  # an empty mapping (YAML's {}) is no groups, no table
            if not getattr(self, name):
                object.__setattr__(self, name, ())
        if self.mode not in MODES:
            raise ValueError(f"sight mode must be one of {list(MODES)}, got {self.mode!r}")
        entry = registry.entry(self.controller)
        if self.settings is None:
            object.__setattr__(self, "settings", entry.settings())
        elif type(self.settings) is not entry.settings:
            raise ValueError(f"controller {self.controller!r} takes {entry.settings.__name__}, got "
                             f"{type(self.settings).__name__}")
        if self.per_type:
            groups = tuple((str(g), check_ranges(r, f"per_type.{g}")) for g, r in _pairs(self.per_type))
            names = [g for g, _ in groups]
            if len(set(names)) != len(names) or not all(names):
                raise ValueError(f"per-type sight groups must be distinct names, got {names}")
            object.__setattr__(self, "per_type", groups)
            union = tuple(sorted({d for _, r in groups for d in r}))
            if self.ranges and tuple(sorted(check_ranges(self.ranges))) != union:
                raise ValueError(f"with per-type groups the ranges are their union {list(union)}, got "
                                 f"{list(self.ranges)}")
            object.__setattr__(self, "ranges", union)
            if self.mode != "dsr":
                raise ValueError(f"per-type sight groups need mode dsr, got {self.mode!r}")
            if self.controller != "swucb":
                raise ValueError(f"per-type DSR is SW-UCB (factored or joint), not {self.controller!r}")
        elif self.joint:
            raise ValueError("joint needs per-type sight groups (per_type)")
        if self.cost_table:
            object.__setattr__(self, "cost_table", tuple((float(d), float(c)) for d, c in _pairs(self.cost_table)))
        if self.ranges:
            object.__setattr__(self, "ranges", check_ranges(self.ranges))
        elif self.mode != "fixed":
            raise ValueError(f"sight mode {self.mode!r} needs a set of ranges")
        if self.mode == "fixed" and len(self.ranges) > 1:
            raise ValueError(f"a fixed sight range is one value, got {list(self.ranges)}")
        check_setting("ucb_c", self.ucb_c)
        check_setting("ucb_window", self.ucb_window)
        if self.controller != "swucb" and self.mode != "dsr":
            raise ValueError(f"controller {self.controller!r} chooses among ranges: it needs mode dsr")
        self._check_cost()

    def _check_cost(self) -> None:
        if self.cost not in COSTS:
            raise ValueError(f"cost must be one of {list(COSTS)}, got {self.cost!r}")
        if not np.isfinite(self.cost_lambda) or self.cost_lambda < 0:
            raise ValueError(f"cost_lambda must be >= 0, got {self.cost_lambda}")
        if (self.cost != "none" or self.cost_lambda > 0) and self.mode != "dsr":
            raise ValueError(f"a sensing cost enters the DSR controller's objective; mode {self.mode!r} has none")
        if self.cost_lambda > 0 and self.cost == "none":
            raise ValueError("cost_lambda > 0 needs a cost (range, area or table)")
        if self.cost == "table":
            table = dict(self.cost_table)
            missing = [d for d in self.ranges if d not in table]
            if missing:
                raise ValueError(f"cost_table has no cost for range(s) {', '.join(f'{d:g}' for d in missing)}")

    @classmethod
    def from_flat(cls, values: Mapping[str, Any]) -> "SightSpec":
        """The spec of a flat `sight:` block (typed values). Every controller's constants are checked by
        their owner, and the chosen controller's kept: a block written before the constants moved
        into the registry lists every controller's, and loads to the same controller."""
        own = {f.name for f in dataclasses.fields(cls)} - {"settings"}
        constants = registry.setting_keys()
        unknown = sorted(set(values) - own - set(constants))
        if unknown:
            raise ValueError(f"unknown sight setting(s) {unknown}; known: {sorted(own | set(constants))}")
        for owner in {constants[k] for k in values if k in constants}:
            owner(**{k: v for k, v in values.items() if constants.get(k) is owner})
        controller = values.get("controller", "swucb")
        settings = registry.settings_of(controller, dict(values))
        return cls(**{k: v for k, v in values.items() if k in own}, settings=settings)

    @property
    def groups(self) -> dict[str, tuple[float, ...]]:
        """Per-type groups and their sets (empty: one range shared by every agent)."""
        return dict(self.per_type)

    def to_dict(self) -> dict[str, Any]:
        """The YAML form (config.yaml's `sight`): flat, the controller's constants beside the fields;
        per_type and cost_table as mappings."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            if f.name == "settings":
                out.update(dataclasses.asdict(self.settings))
            else:
                out[f.name] = getattr(self, f.name)
        out["ranges"] = list(self.ranges)
        out["per_type"] = {g: list(r) for g, r in self.per_type}
        out["cost_table"] = {d: c for d, c in self.cost_table}
        return out

    def resolved(self, default_range: float) -> "SightSpec":
        """This spec with the scenario's default range filled in for a bare `fixed`."""
        if self.ranges:
            return self
        return dataclasses.replace(self, ranges=(float(default_range),))

    @property
    def largest(self) -> float:
        return max(self.ranges)

    def variant(self) -> str:
        """Run folder name (`grammar.variant`): sight9, dsr3-6-9, schedule2-4-6-8-10, ..."""
        return variant(self)


def _pairs(value: Any) -> list[tuple[Any, Any]]:
    return list(value.items()) if isinstance(value, Mapping) else [tuple(p) for p in value]


def spec_from_cli(sight: str | None = None, dsr: str | None = None, schedule: str | None = None,
                  ucb_c: float | None = None, ucb_window: int | None = None,
                  base: SightSpec | None = None, per_type: Sequence[str] | None = None, joint: bool = False,
                  controller: str | None = None, cost: str | None = None,
                  cost_lambda: float | None = None) -> SightSpec:
    """The spec of `--sight/--dsr/--dsr-per-type/--schedule/...` over `base` (the config's), through the
    grammar (`grammar.cli_modifiers`, `parse_sight`, `as_items`).

    `--sight D` may come with `--dsr`, `--dsr-per-type` or `--schedule` only to name the setting
    (paper: "d = 21 with DSR over {3, ..., 21}"): D must then be the set's largest range.
    """
    request = parse_sight(cli_modifiers(sight, dsr, schedule, per_type, joint, controller, ucb_c, ucb_window, cost,
                                        cost_lambda), spelling=CLI_SPELLING)
    return SightSpec.from_flat({**(base or SightSpec()).to_dict(), **as_items(request)})


def build_controller(spec: SightSpec, return_scale: float, t_max: int, seed: int = 0,
                     group_shares: Sequence[float] | None = None) -> SightController:
    """The controller of a resolved spec (ranges filled in): the registry's for mode dsr. `seed` seeds
    the randomised bandits (swts, exp3, progress); `group_shares` (each group's share of the agents)
    weighs a per-type sensing cost."""
    if not spec.ranges:
        raise ValueError("resolve the spec's default range first (SightSpec.resolved)")
    if spec.mode == "fixed":
        return Fixed(spec.ranges[0], return_scale=return_scale, window=spec.ucb_window)
    if spec.mode == "schedule":
        return Schedule(spec.ranges, t_max, return_scale=return_scale, window=spec.ucb_window)
    if spec.per_type:
        cls = JointSWUCB if spec.joint else FactoredSWUCB
        controller: Any = cls(spec.groups, c=spec.ucb_c, window=spec.ucb_window, return_scale=return_scale)
    else:
        controller = spec.settings.build(spec.ranges, spec.ucb_c, spec.ucb_window, return_scale, seed)
    if spec.cost != "none":
        cost = SensingCost(spec.cost, spec.cost_lambda, dict(spec.cost_table), group_shares)
        controller = CostAware(controller, cost, return_scale)
    return controller
