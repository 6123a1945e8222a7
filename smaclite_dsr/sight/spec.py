"""Which controller a run uses: `SightSpec`, its CLI forms, and the run's variant name.

    --sight 21                      Fixed(21)
    --dsr 3,6,9,12,15,18,21         SlidingWindowUCB over that set (c = --ucb-c, w = --ucb-window)
    --schedule 2,4,6,8,10           Schedule over five equal phases of t_max
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from smaclite_dsr.sight.base import SightController, check_ranges
from smaclite_dsr.sight.fixed import Fixed
from smaclite_dsr.sight.schedule import Schedule
from smaclite_dsr.sight.swucb import SlidingWindowUCB

MODES = ("fixed", "dsr", "schedule")
DEFAULT_UCB_C = 2.0
DEFAULT_UCB_WINDOW = 5000


@dataclass(frozen=True)
class SightSpec:
    mode: str = "fixed"
    """fixed, dsr (SW-UCB) or schedule."""
    ranges: tuple[float, ...] = ()
    """The range set; empty with mode fixed means the scenario's default sight range."""
    ucb_c: float = DEFAULT_UCB_C
    """SW-UCB exploration constant c (paper: 2)."""
    ucb_window: int = DEFAULT_UCB_WINDOW
    """SW-UCB sliding window w, in episodes (paper: 5000)."""

    def __post_init__(self):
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

    def resolved(self, default_range: float) -> "SightSpec":
        """This spec with the scenario's default range filled in for a bare `fixed`."""
        if self.ranges:
            return self
        return SightSpec("fixed", (float(default_range),), self.ucb_c, self.ucb_window)

    @property
    def largest(self) -> float:
        return max(self.ranges)

    def variant(self) -> str:
        """Run folder name: sight9, dsr3-6-9, schedule2-4-6-8-10 (plus _c/_w when not the paper's)."""
        ranges = "-".join(f"{d:g}" for d in self.ranges)
        if self.mode == "fixed":
            return f"sight{ranges}"
        name = f"{self.mode}{ranges}"
        if self.mode == "dsr":
            if self.ucb_c != DEFAULT_UCB_C:
                name += f"_c{self.ucb_c:g}"
            if self.ucb_window != DEFAULT_UCB_WINDOW:
                name += f"_w{self.ucb_window}"
        return name


def parse_ranges(text: str, flag: str = "ranges") -> tuple[float, ...]:
    """'3,6,9' -> (3.0, 6.0, 9.0), with an error that names the flag."""
    try:
        values = [float(part) for part in str(text).split(",") if part.strip()]
        return check_ranges(values)
    except ValueError as exc:
        raise ValueError(f"{flag}: expected positive distinct numbers separated by commas (e.g. 3,6,9), "
                         f"got {text!r} ({exc})") from None


def spec_from_cli(sight: str | None = None, dsr: str | None = None, schedule: str | None = None,
                  ucb_c: float | None = None, ucb_window: int | None = None,
                  base: SightSpec | None = None) -> SightSpec:
    """The spec of `--sight/--dsr/--schedule/--ucb-c/--ucb-window` over `base` (the config's).

    `--sight D` may come with `--dsr` or `--schedule` only to name the setting (paper: "d = 21 with
    DSR over {3, ..., 21}"): D must then be the set's largest range.
    """
    base = base or SightSpec()
    c = base.ucb_c if ucb_c is None else float(ucb_c)
    w = base.ucb_window if ucb_window is None else int(ucb_window)
    if dsr is not None and schedule is not None:
        raise ValueError("give either --dsr or --schedule, not both")
    if dsr is not None or schedule is not None:
        mode, flag, text = ("dsr", "--dsr", dsr) if dsr is not None else ("schedule", "--schedule", schedule)
        ranges = parse_ranges(text, flag)
        if sight is not None and float(sight) != max(ranges):
            raise ValueError(f"--sight {sight} with {flag} {text}: --sight names the setting and must be the "
                             f"set's largest range ({max(ranges):g}); leave it out otherwise")
        return SightSpec(mode, ranges, c, w)
    if sight is not None:
        return SightSpec("fixed", parse_ranges(sight, "--sight"), c, w)
    return SightSpec(base.mode, base.ranges, c, w)


def build_controller(spec: SightSpec, return_scale: float, t_max: int) -> SightController:
    """The controller of a resolved spec (ranges filled in)."""
    if not spec.ranges:
        raise ValueError("resolve the spec's default range first (SightSpec.resolved)")
    if spec.mode == "fixed":
        return Fixed(spec.ranges[0], return_scale=return_scale, window=spec.ucb_window)
    if spec.mode == "dsr":
        return SlidingWindowUCB(spec.ranges, c=spec.ucb_c, window=spec.ucb_window, return_scale=return_scale)
    return Schedule(spec.ranges, t_max, return_scale=return_scale, window=spec.ucb_window)


def check_servable(spec: SightSpec, max_sight_range: float, scenario: str = "this environment") -> None:
    """Reject, before training, a range the env cannot serve."""
    too_big = [d for d in spec.ranges if d > max_sight_range + 1e-9]
    if too_big:
        raise ValueError(f"sight range(s) {', '.join(f'{d:g}' for d in too_big)} are above the maximum sight range "
                         f"{max_sight_range:g} of {scenario}")


def ranges_text(ranges: Sequence[float]) -> str:
    return ",".join(f"{d:g}" for d in ranges)
