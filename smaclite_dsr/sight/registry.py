"""The registry of DSR's bandits: a controller's name -> its class and its own settings dataclass.

`CONTROLLERS[name]` is what `--controller NAME`, a method's `+controller=NAME` and a config's
`sight.controller: NAME` refer to (EPyMARL's `REGISTRY` idea). A settings dataclass holds the
controller's own constants, each field named as the flat key of the `sight:` block and of
`--set sight.KEY=VALUE` (`ducb_gamma`, ...), with a one-line docstring (shown by `--help`); it
checks its values, says which letter shows each constant in a run folder's name (`SHORT`), which of
the shared SW-UCB constants c and w the controller uses (`SHARED`), and builds the controller.

Adding a controller takes its module in `sight/` (the class: `select`, `update`, `best`, `stats`,
`state_dict`, `load_state_dict`) and, in this file only, its settings dataclass and one entry in
`CONTROLLERS`; plus its test. The CLI's `--controller` choices, the method strings, the config keys,
`--help`, the folder names and `build_controller` all read this registry.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, ClassVar, Sequence

from smaclite_dsr.sight.ducb import DiscountedUCB
from smaclite_dsr.sight.exp3 import EXP3
from smaclite_dsr.sight.halving import SuccessiveHalving
from smaclite_dsr.sight.progress import LearningProgress
from smaclite_dsr.sight.rising import RisingUCB
from smaclite_dsr.sight.swucb import SlidingWindowUCB
from smaclite_dsr.sight.thompson import SlidingWindowThompson

DEFAULT_UCB_C = 2.0
"""SW-UCB's exploration constant c (the paper's 2); D-UCB and per-type DSR use it too."""
DEFAULT_UCB_WINDOW = 5000
"""SW-UCB's window w in episodes (the paper's 5000); every controller's statistics window."""


class Settings:
    """What every controller's settings dataclass has (its fields are its constants)."""

    SHORT: ClassVar[dict[str, str]] = {}
    """Field -> the letter that shows it in a run folder's name when not the default."""
    SHARED: ClassVar[tuple[str, ...]] = ()
    """Which of ucb_c and ucb_window the controller uses (shown in the folder name when not the default)."""

    def check(self) -> None:
        """Raise ValueError naming the field, its value and what was expected."""

    def __post_init__(self):
        self.check()

    def build(self, ranges: Sequence[float], c: float, window: int, return_scale: float, seed: int) -> Any:
        raise NotImplementedError


def _require(ok: bool, name: str, value: Any, expected: str) -> None:
    if not ok:
        raise ValueError(f"{name} must be {expected}, got {value!r}")


def _whole(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


@dataclass(frozen=True)
class SWUCBSettings(Settings):
    """SW-UCB, the paper's DSR (equation (3)): its constants are the shared ucb_c and ucb_window."""

    SHARED = ("ucb_c", "ucb_window")

    def build(self, ranges, c, window, return_scale, seed):
        return SlidingWindowUCB(ranges, c=c, window=window, return_scale=return_scale)


@dataclass(frozen=True)
class DUCBSettings(Settings):
    ducb_gamma: float = 0.999
    """D-UCB's discount per episode (memory about 1 / (1 - gamma) episodes)."""

    SHORT = {"ducb_gamma": "g"}
    SHARED = ("ucb_c",)

    def check(self):
        _require(0 < self.ducb_gamma <= 1, "ducb_gamma", self.ducb_gamma, "in (0, 1]")

    def build(self, ranges, c, window, return_scale, seed):
        return DiscountedUCB(ranges, gamma=self.ducb_gamma, c=c, return_scale=return_scale, window=window)


@dataclass(frozen=True)
class SWTSSettings(Settings):
    ts_sigma: float = 0.3
    """SW Thompson sampling: assumed spread of one episode's scaled return."""

    SHORT = {"ts_sigma": "s"}
    SHARED = ("ucb_window",)

    def check(self):
        _require(self.ts_sigma > 0, "ts_sigma", self.ts_sigma, "positive")

    def build(self, ranges, c, window, return_scale, seed):
        return SlidingWindowThompson(ranges, sigma=self.ts_sigma, window=window, return_scale=return_scale, seed=seed)


@dataclass(frozen=True)
class EXP3Settings(Settings):
    exp3_gamma: float = 0.1
    """EXP3's exploration share gamma."""
    exp3_alpha: float = 0.001
    """EXP3.S's weight sharing alpha (0: plain EXP3, which does not follow a switch)."""

    SHORT = {"exp3_gamma": "g"}

    def check(self):
        _require(0 < self.exp3_gamma <= 1, "exp3_gamma", self.exp3_gamma, "in (0, 1]")
        _require(0 <= self.exp3_alpha < 1, "exp3_alpha", self.exp3_alpha, "in [0, 1)")

    def build(self, ranges, c, window, return_scale, seed):
        return EXP3(ranges, gamma=self.exp3_gamma, alpha=self.exp3_alpha, return_scale=return_scale, seed=seed,
                    window=window)


@dataclass(frozen=True)
class HalvingSettings(Settings):
    halving_budget: int = 1000
    """Successive halving: episodes of one pass (then as many on its winner)."""

    SHORT = {"halving_budget": "b"}

    def check(self):
        _require(_whole(self.halving_budget) and self.halving_budget >= 1, "halving_budget", self.halving_budget,
                 "a positive number of episodes")

    def build(self, ranges, c, window, return_scale, seed):
        return SuccessiveHalving(ranges, budget=self.halving_budget, return_scale=return_scale, window=window)


@dataclass(frozen=True)
class ProgressSettings(Settings):
    """Defaults chosen on the rising streams of `streams` (experiments/rising-controllers.yaml says how)."""

    progress_window: int = 400
    """Learning progress: K, the last returns of each range whose regression slope is its progress."""
    progress_epsilon: float = 0.1
    """Learning progress: share of episodes at a uniformly drawn range (epsilon-greedy)."""

    SHORT = {"progress_window": "k", "progress_epsilon": "e"}

    def check(self):
        _require(_whole(self.progress_window) and self.progress_window >= 2, "progress_window", self.progress_window,
                 "at least 2 episodes (a slope needs two)")
        _require(0 <= self.progress_epsilon <= 1, "progress_epsilon", self.progress_epsilon, "in [0, 1]")

    def build(self, ranges, c, window, return_scale, seed):
        return LearningProgress(ranges, window=self.progress_window, epsilon=self.progress_epsilon,
                                return_scale=return_scale, seed=seed, stats_window=window)


@dataclass(frozen=True)
class RisingSettings(Settings):
    """Defaults chosen on the rising streams of `streams` (experiments/rising-controllers.yaml says how)."""

    rising_epsilon: float = 0.5
    """R-ed-UCB: window h = floor(epsilon N) of a range's last N returns, epsilon in (0, 1/2]."""
    rising_sigma: float = 0.003
    """R-ed-UCB: sub-Gaussian scale of one episode's scaled return (weight of the bonus)."""

    SHORT = {"rising_epsilon": "e", "rising_sigma": "s"}

    def check(self):
        _require(0 < self.rising_epsilon <= 0.5, "rising_epsilon", self.rising_epsilon, "in (0, 0.5]")
        _require(self.rising_sigma >= 0, "rising_sigma", self.rising_sigma, ">= 0")

    def build(self, ranges, c, window, return_scale, seed):
        return RisingUCB(ranges, epsilon=self.rising_epsilon, sigma=self.rising_sigma, return_scale=return_scale,
                         window=window)


@dataclass(frozen=True)
class Entry:
    cls: type
    settings: type
    doc: str


CONTROLLERS: dict[str, Entry] = {
    "swucb": Entry(SlidingWindowUCB, SWUCBSettings, "sliding-window UCB, the paper's DSR (default)"),
    "ducb": Entry(DiscountedUCB, DUCBSettings, "discounted UCB"),
    "swts": Entry(SlidingWindowThompson, SWTSSettings, "sliding-window Thompson sampling"),
    "exp3": Entry(EXP3, EXP3Settings, "EXP3.S (adversarial bandit)"),
    "halving": Entry(SuccessiveHalving, HalvingSettings, "successive halving"),
    "progress": Entry(LearningProgress, ProgressSettings, "learning progress (teacher-student curriculum)"),
    "rising": Entry(RisingUCB, RisingSettings, "R-ed-UCB (rising bandits)"),
}
"""The bandits of mode dsr, in the order `--help` lists them; swucb first (the default)."""


def entry(name: str, where: str = "controller") -> Entry:
    """The registry entry of `name`; an unknown name is an error that lists the known ones."""
    if name not in CONTROLLERS:
        raise ValueError(f"{where}: expected one of {', '.join(CONTROLLERS)}, got {name!r}")
    return CONTROLLERS[name]


def setting_keys() -> dict[str, type]:
    """Every controller constant's flat key -> the settings dataclass that owns it."""
    return {f.name: e.settings for e in CONTROLLERS.values() for f in dataclasses.fields(e.settings)}


def setting_type(key: str) -> type:
    """The Python type of a controller constant (int or float), from its dataclass annotation."""
    cls = setting_keys()[key]
    hint = {f.name: f.type for f in dataclasses.fields(cls)}[key]
    return int if hint in (int, "int") else float


def settings_of(name: str, values: dict[str, Any]) -> Settings:
    """Controller `name`'s settings from flat keys (others ignored); missing keys take the defaults."""
    cls = entry(name).settings
    own = {f.name for f in dataclasses.fields(cls)}
    return cls(**{k: v for k, v in values.items() if k in own})


def is_default(settings: Settings, key: str) -> bool:
    field = {f.name: f for f in dataclasses.fields(settings)}[key]
    return getattr(settings, key) == field.default
