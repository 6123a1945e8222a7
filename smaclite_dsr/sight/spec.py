"""Which controller a run uses: `SightSpec`, its CLI forms, and the run's variant name.

    --sight 21                      Fixed(21)
    --dsr 3,6,9,12,15,18,21         SlidingWindowUCB over that set (c = --ucb-c, w = --ucb-window)
    --dsr 1:21:0.5 --controller halving    another bandit (ducb, swts, exp3, halving, progress, rising);
                                    A:B[:STEP] is the grid A, A+STEP, ..., B (step 1 by default)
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

from smaclite_dsr.sight.base import SightController, check_ranges
from smaclite_dsr.sight.cost import COSTS, CostAware, SensingCost
from smaclite_dsr.sight.ducb import DiscountedUCB
from smaclite_dsr.sight.exp3 import EXP3
from smaclite_dsr.sight.factored import FactoredSWUCB
from smaclite_dsr.sight.fixed import Fixed
from smaclite_dsr.sight.halving import SuccessiveHalving
from smaclite_dsr.sight.joint import JointSWUCB
from smaclite_dsr.sight.progress import LearningProgress
from smaclite_dsr.sight.rising import RisingUCB
from smaclite_dsr.sight.schedule import Schedule
from smaclite_dsr.sight.swucb import SlidingWindowUCB
from smaclite_dsr.sight.thompson import SlidingWindowThompson

MODES = ("fixed", "dsr", "schedule")
CONTROLLERS = ("swucb", "ducb", "swts", "exp3", "halving", "progress", "rising")
"""The bandits of mode dsr: the paper's SW-UCB (default), D-UCB, SW Thompson sampling, EXP3, halving,
learning progress (teacher-student curriculum) and R-ed-UCB (rising bandits)."""
DEFAULT_UCB_C = 2.0
DEFAULT_UCB_WINDOW = 5000
DEFAULTS = {"ducb_gamma": 0.999, "ts_sigma": 0.3, "exp3_gamma": 0.1, "exp3_alpha": 0.001, "halving_budget": 1000,
            "progress_window": 400, "progress_epsilon": 0.1, "rising_epsilon": 0.5, "rising_sigma": 0.003}
"""Controllers' defaults; progress's and rising's were chosen on the rising streams of `streams`
(experiments/rising-controllers.yaml says how)."""
PARAM_OF = {"ducb": ("ducb_gamma",), "swts": ("ts_sigma",), "exp3": ("exp3_gamma",), "halving": ("halving_budget",),
            "progress": ("progress_window", "progress_epsilon"), "rising": ("rising_epsilon", "rising_sigma")}
"""The constants of each controller that its variant name shows when not the default."""
SHORT = {"ducb_gamma": "g", "ts_sigma": "s", "exp3_gamma": "g", "halving_budget": "b", "progress_window": "k",
         "progress_epsilon": "e", "rising_epsilon": "e", "rising_sigma": "s"}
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
    mode: str = "fixed"
    """fixed, dsr (SW-UCB) or schedule."""
    ranges: tuple[float, ...] = ()
    """The range set; empty with mode fixed means the scenario's default sight range."""
    ucb_c: float = DEFAULT_UCB_C
    """SW-UCB exploration constant c (paper: 2)."""
    ucb_window: int = DEFAULT_UCB_WINDOW
    """SW-UCB sliding window w, in episodes (paper: 5000); also SW Thompson sampling's."""
    controller: str = "swucb"
    """The bandit of mode dsr: swucb (the paper's), ducb, swts, exp3, halving, progress or rising."""
    ducb_gamma: float = DEFAULTS["ducb_gamma"]
    """D-UCB's discount per episode (memory about 1 / (1 - gamma) episodes)."""
    ts_sigma: float = DEFAULTS["ts_sigma"]
    """SW Thompson sampling: assumed spread of one episode's scaled return."""
    exp3_gamma: float = DEFAULTS["exp3_gamma"]
    """EXP3's exploration share gamma."""
    exp3_alpha: float = DEFAULTS["exp3_alpha"]
    """EXP3.S's weight sharing alpha (0: plain EXP3, which does not follow a switch)."""
    halving_budget: int = DEFAULTS["halving_budget"]
    """Successive halving: episodes of one pass (then as many on its winner)."""
    progress_window: int = DEFAULTS["progress_window"]
    """Learning progress: K, the last returns of each range whose regression slope is its progress."""
    progress_epsilon: float = DEFAULTS["progress_epsilon"]
    """Learning progress: share of episodes at a uniformly drawn range (epsilon-greedy)."""
    rising_epsilon: float = DEFAULTS["rising_epsilon"]
    """R-ed-UCB: window h = floor(epsilon N) of a range's last N returns, epsilon in (0, 1/2]."""
    rising_sigma: float = DEFAULTS["rising_sigma"]
    """R-ed-UCB: sub-Gaussian scale of one episode's scaled return (weight of the bonus)."""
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
        if self.per_type:
            groups = tuple((str(g), check_ranges(r)) for g, r in _pairs(self.per_type))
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
        if self.mode not in MODES:
            raise ValueError(f"sight mode must be one of {list(MODES)}, got {self.mode!r}")
        if self.ranges:
            object.__setattr__(self, "ranges", check_ranges(self.ranges))
        elif self.mode != "fixed":
            raise ValueError(f"sight mode {self.mode!r} needs a set of ranges")
        if self.mode == "fixed" and len(self.ranges) > 1:
            raise ValueError(f"a fixed sight range is one value, got {list(self.ranges)}")
        if self.ucb_c < 0:
            raise ValueError(f"ucb_c must be >= 0, got {self.ucb_c}")
        if self.ucb_window < 1:
            raise ValueError(f"ucb_window must be a positive integer, got {self.ucb_window}")
        self._check_options()

    def _check_options(self) -> None:
        if self.controller not in CONTROLLERS:
            raise ValueError(f"controller must be one of {list(CONTROLLERS)}, got {self.controller!r}")
        if self.controller != "swucb" and self.mode != "dsr":
            raise ValueError(f"controller {self.controller!r} chooses among ranges: it needs mode dsr")
        if not 0 < self.ducb_gamma <= 1:
            raise ValueError(f"ducb_gamma must be in (0, 1], got {self.ducb_gamma}")
        if not self.ts_sigma > 0:
            raise ValueError(f"ts_sigma must be positive, got {self.ts_sigma}")
        if not 0 < self.exp3_gamma <= 1:
            raise ValueError(f"exp3_gamma must be in (0, 1], got {self.exp3_gamma}")
        if not 0 <= self.exp3_alpha < 1:
            raise ValueError(f"exp3_alpha must be in [0, 1), got {self.exp3_alpha}")
        if self.halving_budget < 1:
            raise ValueError(f"halving_budget must be a positive number of episodes, got {self.halving_budget}")
        if self.progress_window < 2:
            raise ValueError(f"progress_window must be at least 2 episodes (a slope needs two), got {self.progress_window}")
        if not 0 <= self.progress_epsilon <= 1:
            raise ValueError(f"progress_epsilon must be in [0, 1], got {self.progress_epsilon}")
        if not 0 < self.rising_epsilon <= 0.5:
            raise ValueError(f"rising_epsilon must be in (0, 0.5], got {self.rising_epsilon}")
        if not self.rising_sigma >= 0:
            raise ValueError(f"rising_sigma must be >= 0, got {self.rising_sigma}")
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

    @property
    def groups(self) -> dict[str, tuple[float, ...]]:
        """Per-type groups and their sets (empty: one range shared by every agent)."""
        return dict(self.per_type)

    def to_dict(self) -> dict[str, Any]:
        """The YAML form (config.yaml's `sight`): per_type and cost_table as mappings."""
        out = dataclasses.asdict(self)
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
        """Run folder name: sight9, dsr3-6-9, schedule2-4-6-8-10 (plus _c/_w when not the paper's),
        dsr3-6-9_ducb, dsrtype_marine3-6-9_medivac6-9-12[_joint], ..._cost-area0.001."""
        ranges = "-".join(f"{d:g}" for d in self.ranges)
        if self.mode == "fixed":
            return f"sight{ranges}"
        name = f"{self.mode}{ranges}"
        if self.per_type:
            name = "dsrtype_" + "_".join(f"{g}{'-'.join(f'{d:g}' for d in r)}" for g, r in self.per_type)
            name += "_joint" * self.joint
        if self.mode == "dsr":
            if self.controller != "swucb":
                name += f"_{self.controller}"
                for param in PARAM_OF[self.controller]:
                    if getattr(self, param) != DEFAULTS[param]:
                        name += f"{SHORT[param]}{getattr(self, param):g}"
            if self.ucb_c != DEFAULT_UCB_C and self.controller in ("swucb", "ducb"):
                name += f"_c{self.ucb_c:g}"
            if self.ucb_window != DEFAULT_UCB_WINDOW and self.controller in ("swucb", "swts"):
                name += f"_w{self.ucb_window}"
            if self.cost != "none":
                name += f"_cost-{self.cost}{self.cost_lambda:g}"
        return name


def _pairs(value: Any) -> list[tuple[Any, Any]]:
    return list(value.items()) if isinstance(value, Mapping) else [tuple(p) for p in value]


def _interval(part: str) -> list[float]:
    """'1:21' -> 1, 2, ..., 21; '1:21:0.5' -> 1, 1.5, ..., 21 (the end included when on the grid)."""
    bits = [float(b) for b in part.split(":")]
    if len(bits) not in (2, 3) or (len(bits) == 3 and bits[2] <= 0) or bits[1] < bits[0]:
        raise ValueError(f"an interval is A:B or A:B:STEP with A <= B and STEP > 0, got {part!r}")
    lo, hi, step = bits[0], bits[1], bits[2] if len(bits) == 3 else 1.0
    n = int(np.floor((hi - lo) / step + 1e-9)) + 1
    return [round(lo + k * step, 10) for k in range(n)]


def parse_ranges(text: str, flag: str = "ranges") -> tuple[float, ...]:
    """'3,6,9' -> (3.0, 6.0, 9.0); '1:21:0.5' -> the grid 1, 1.5, ..., 21; errors name the flag."""
    try:
        values = []
        for part in str(text).split(","):
            if part.strip():
                values += _interval(part) if ":" in part else [float(part)]
        return check_ranges(values)
    except ValueError as exc:
        raise ValueError(f"{flag}: expected positive distinct numbers separated by commas (e.g. 3,6,9) or an "
                         f"interval A:B[:STEP] (e.g. 1:21:0.5), got {text!r} ({exc})") from None


def parse_per_type(items: Sequence[str], flag: str = "--dsr-per-type") -> tuple[tuple[str, tuple[float, ...]], ...]:
    """['marine=3,6,9', 'medivac=6,9,12'] -> (('marine', (3, 6, 9)), ('medivac', (6, 9, 12)))."""
    out = []
    for item in items:
        group, sep, ranges = str(item).partition("=")
        if not sep or not group.strip():
            raise ValueError(f"{flag}: expected GROUP=D1,D2,.. (a unit type or agent<i>, e.g. marine=3,6,9), "
                             f"got {item!r}")
        out.append((group.strip(), parse_ranges(ranges, f"{flag} {group.strip()}")))
    names = [g for g, _ in out]
    if len(set(names)) != len(names):
        raise ValueError(f"{flag}: a group is given twice in {list(items)}")
    return tuple(out)


def spec_from_cli(sight: str | None = None, dsr: str | None = None, schedule: str | None = None,
                  ucb_c: float | None = None, ucb_window: int | None = None,
                  base: SightSpec | None = None, per_type: Sequence[str] | None = None, joint: bool = False,
                  controller: str | None = None, cost: str | None = None,
                  cost_lambda: float | None = None) -> SightSpec:
    """The spec of `--sight/--dsr/--dsr-per-type/--schedule/...` over `base` (the config's).

    `--sight D` may come with `--dsr`, `--dsr-per-type` or `--schedule` only to name the setting
    (paper: "d = 21 with DSR over {3, ..., 21}"): D must then be the set's largest range.
    """
    base = base or SightSpec()
    over: dict[str, Any] = {k: v for k, v in (("ucb_c", ucb_c), ("ucb_window", ucb_window),
                                              ("controller", controller), ("cost", cost),
                                              ("cost_lambda", cost_lambda)) if v is not None}
    given = [f for f, v in (("--dsr", dsr), ("--dsr-per-type", per_type), ("--schedule", schedule)) if v]
    if len(given) > 1:
        raise ValueError(f"give one of --dsr, --dsr-per-type or --schedule, not both ({' and '.join(given)})")
    if joint and not per_type:
        raise ValueError("--dsr-joint needs --dsr-per-type")
    if given:
        if per_type:
            groups = parse_per_type(per_type)
            ranges, flag, text = tuple(sorted({d for _, r in groups for d in r})), "--dsr-per-type", " ".join(per_type)
            over.update(mode="dsr", per_type=groups, joint=bool(joint))
        else:
            mode, flag, text = ("dsr", "--dsr", dsr) if dsr is not None else ("schedule", "--schedule", schedule)
            ranges = parse_ranges(text, flag)
            over.update(mode=mode, per_type=(), joint=False)
        if sight is not None and float(sight) != max(ranges):
            raise ValueError(f"--sight {sight} with {flag} {text}: --sight names the setting and must be the "
                             f"set's largest range ({max(ranges):g}); leave it out otherwise")
        return dataclasses.replace(base, ranges=ranges, **over)
    if sight is not None:
        over.update(mode="fixed", per_type=(), joint=False)
        return dataclasses.replace(base, ranges=parse_ranges(sight, "--sight"), **over)
    return dataclasses.replace(base, **over)


def build_controller(spec: SightSpec, return_scale: float, t_max: int, seed: int = 0,
                     group_shares: Sequence[float] | None = None) -> SightController:
    """The controller of a resolved spec (ranges filled in). `seed` seeds the randomised bandits
    (swts, exp3, progress); `group_shares` (each group's share of the agents) weighs a per-type sensing cost."""
    if not spec.ranges:
        raise ValueError("resolve the spec's default range first (SightSpec.resolved)")
    if spec.mode == "fixed":
        return Fixed(spec.ranges[0], return_scale=return_scale, window=spec.ucb_window)
    if spec.mode == "schedule":
        return Schedule(spec.ranges, t_max, return_scale=return_scale, window=spec.ucb_window)
    w, rs = spec.ucb_window, return_scale
    if spec.per_type:
        cls = JointSWUCB if spec.joint else FactoredSWUCB
        controller: Any = cls(spec.groups, c=spec.ucb_c, window=w, return_scale=rs)
    elif spec.controller == "swucb":
        controller = SlidingWindowUCB(spec.ranges, c=spec.ucb_c, window=w, return_scale=rs)
    elif spec.controller == "ducb":
        controller = DiscountedUCB(spec.ranges, gamma=spec.ducb_gamma, c=spec.ucb_c, return_scale=rs, window=w)
    elif spec.controller == "swts":
        controller = SlidingWindowThompson(spec.ranges, sigma=spec.ts_sigma, window=w, return_scale=rs, seed=seed)
    elif spec.controller == "exp3":
        controller = EXP3(spec.ranges, gamma=spec.exp3_gamma, alpha=spec.exp3_alpha, return_scale=rs, seed=seed,
                          window=w)
    elif spec.controller == "halving":
        controller = SuccessiveHalving(spec.ranges, budget=spec.halving_budget, return_scale=rs, window=w)
    elif spec.controller == "progress":
        controller = LearningProgress(spec.ranges, window=spec.progress_window, epsilon=spec.progress_epsilon,
                                      return_scale=rs, seed=seed, stats_window=w)
    else:
        controller = RisingUCB(spec.ranges, epsilon=spec.rising_epsilon, sigma=spec.rising_sigma, return_scale=rs,
                               window=w)
    if spec.cost != "none":
        cost = SensingCost(spec.cost, spec.cost_lambda, dict(spec.cost_table), group_shares)
        controller = CostAware(controller, cost, rs)
    return controller


def check_servable(spec: SightSpec, max_sight_range: float, scenario: str = "this environment") -> None:
    """Reject, before training, a range the env cannot serve."""
    too_big = [d for d in spec.ranges if d > max_sight_range + 1e-9]
    if too_big:
        raise ValueError(f"sight range(s) {', '.join(f'{d:g}' for d in too_big)} are above the maximum sight range "
                         f"{max_sight_range:g} of {scenario}")


def ranges_text(ranges: Sequence[float]) -> str:
    return ",".join(f"{d:g}" for d in ranges)
