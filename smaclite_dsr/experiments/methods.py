"""Methods of a comparison, named as a user types them: a trainer plus modifiers joined by `+`.

    qmix                 the trainer at the scenario's default sight range
    qmix+dsr             DSR over the paper's set for that range (combat: 3, 6, ..., d; LBF: 2, 4, ..., d;
                         RWARE: 1, 2, ..., d), e.g. {3, 6, 9} for d = 9
    qmix+dsr=3,6,9       DSR over an explicit set
    qmix+sight=21+dsr    the setting d = 21, with DSR over {3, 6, ..., 21}
    qmix+schedule=2,4,6  the fixed progressive schedule
    im_qatten+cama       CAMA's attention-weight ranking on IM-Qatten (`cama_ranking: true`)
    im_qatten+qatten     Yang et al.'s Qatten mixer (`mixer: qatten`)
    qmix+dsr+ucb_c=1     DSR with SW-UCB's exploration constant c = 1 (default 2)
    qmix+dsr+ucb_window=1000   DSR with a sliding window of 1000 episodes (default 5000)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from smaclite_dsr.sight import SightSpec
from smaclite_dsr.sight.spec import parse_ranges

SWITCHES: dict[str, dict[str, Any]] = {
    "cama": {"cama_ranking": True},
    "qatten": {"mixer": "qatten"},
}
"""Modifiers that are plain trainer settings."""
UCB_KEYS = {"ucb_c": float, "ucb_window": int}
"""Modifiers that set the SW-UCB controller's constants (DSR only), as `sight.<key>` settings."""
DSR_STEP = {"combat": 3.0, "dynamic_team": 3.0, "lbf": 2.0, "rware": 1.0}
"""The spacing of the paper's DSR sets, per scenario kind (section 4.1)."""


@dataclass(frozen=True)
class Method:
    label: str
    trainer: str
    sets: dict[str, Any] = field(default_factory=dict)
    sight: float | None = None
    """The fixed range (or the setting's d with DSR); None: the scenario's default."""
    mode: str = "fixed"
    ranges: tuple[float, ...] | None = None
    """DSR or schedule set; None with DSR: the paper's set for the kind and d."""

    def sight_spec(self, kind: str, default_range: float) -> SightSpec:
        d = self.sight if self.sight is not None else default_range
        if self.mode == "fixed":
            return SightSpec("fixed", (d,))
        ranges = self.ranges if self.ranges is not None else paper_set(kind, d)
        return SightSpec(self.mode, ranges)


def paper_set(kind: str, d: float) -> tuple[float, ...]:
    """The paper's DSR set ending at d: multiples of the kind's spacing up to d (and d itself)."""
    step = DSR_STEP.get(kind, 1.0)
    out = [step * k for k in range(1, int(math.floor(d / step + 1e-9)) + 1)]
    if not out or abs(out[-1] - d) > 1e-9:
        out.append(float(d))
    return tuple(out)


def parse_method(text: str) -> Method:
    """'im_qatten+cama', 'qmix+sight=21+dsr' ... -> Method; errors name the bad part."""
    parts = [p.strip() for p in str(text).split("+")]
    if not parts[0]:
        raise ValueError(f"method {text!r}: expected TRAINER[+modifier...], e.g. im_qatten+dsr")
    trainer, sets, sight, mode, ranges = parts[0], {}, None, "fixed", None
    for part in parts[1:]:
        key, _, value = part.partition("=")
        if key in SWITCHES and not value:
            sets.update(SWITCHES[key])
        elif key in ("dsr", "schedule"):
            if mode != "fixed":
                raise ValueError(f"method {text!r}: give one of dsr or schedule")
            mode = key
            ranges = parse_ranges(value, f"{text}: {key}") if value else None
            if key == "schedule" and ranges is None:
                raise ValueError(f"method {text!r}: schedule needs its ranges, e.g. schedule=2,4,6,8,10")
        elif key == "sight" and value:
            sight = parse_ranges(value, f"{text}: sight")[0]
        elif key in UCB_KEYS and value:
            try:
                number = UCB_KEYS[key](value)
            except ValueError:
                raise ValueError(f"method {text!r}: {key}={value}: expected a {UCB_KEYS[key].__name__}") from None
            if number <= 0 if key == "ucb_window" else number < 0:
                raise ValueError(f"method {text!r}: {key}={value}: out of range")
            sets[f"sight.{key}"] = number
        else:
            known = sorted(SWITCHES) + ["dsr[=D1,D2,..]", "schedule=D1,D2,..", "sight=D", "ucb_c=C", "ucb_window=W"]
            raise ValueError(f"method {text!r}: unknown modifier {part!r}; modifiers: {', '.join(known)}")
    if mode != "dsr" and any(k.startswith("sight.") for k in sets):
        raise ValueError(f"method {text!r}: ucb_c and ucb_window need +dsr")
    if ranges is not None and sight is not None and sight != max(ranges):
        raise ValueError(f"method {text!r}: sight={sight:g} must be the largest range of the set")
    return Method(label=text, trainer=trainer, sets=sets, sight=sight, mode=mode, ranges=ranges)
