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
    qmix+dsr+controller=ducb   DSR with another bandit (ducb, swts, exp3, halving, progress,
                         rising; see sight/)
    qmix+dsr_type        per-type DSR: one SW-UCB per unit type of the team, each over the paper's set
    qmix+dsr_type=marine:3,6,9+dsr_type=medivac:6,9,12   per-type DSR over explicit sets (one
                         modifier per group: a unit type or agent<i>)
    qmix+dsr_type+joint  per-type DSR with one SW-UCB over the product of the groups' sets
    qmix+dsr+cost=area+lambda=0.001   DSR whose objective is scaled return - 0.001 d^2
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

from smaclite_dsr.sight import SightSpec
from smaclite_dsr.sight.cost import COSTS
from smaclite_dsr.sight.spec import CONTROLLERS, paper_set, parse_ranges

SWITCHES: dict[str, dict[str, Any]] = {
    "cama": {"cama_ranking": True},
    "qatten": {"mixer": "qatten"},
}
"""Modifiers that are plain trainer settings."""
UCB_KEYS = {"ucb_c": float, "ucb_window": int}
"""Modifiers that set the SW-UCB controller's constants (DSR only), as `sight.<key>` settings."""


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
    per_type: tuple[tuple[str, tuple[float, ...]], ...] | None = None
    """Per-type DSR groups; () for `dsr_type` without sets: every unit type of the team, the paper's set."""
    options: tuple[tuple[str, Any], ...] = ()
    """Sight settings of the method: joint, controller, cost, cost_lambda."""

    def sight_spec(self, kind: str, default_range: float, unit_types: tuple[str, ...] = (),
                   settings: Mapping[str, Any] | None = None) -> SightSpec:
        """The method's sight spec on a scenario of this kind, default range and agents' unit types;
        `settings`: the other sight fields (the bandits' constants, a cost table) from the run's config."""
        d = self.sight if self.sight is not None else default_range
        base = dict(settings or {})
        if self.mode == "fixed":
            return SightSpec("fixed", (d,), **base)
        opts = {**base, **dict(self.options)}
        if self.per_type is not None:
            groups = self.per_type
            if not groups:
                if not unit_types:
                    raise ValueError(f"method {self.label!r}: dsr_type without sets needs unit types; this scenario "
                                     "has none: name agent groups, e.g. dsr_type=agent0:2,4+dsr_type=agent1:6,8")
                groups = tuple((t, self.ranges or paper_set(kind, d)) for t in unit_types)
            return SightSpec("dsr", (), per_type=groups, **opts)
        ranges = self.ranges if self.ranges is not None else paper_set(kind, d)
        return SightSpec(self.mode, ranges, **opts)


def agent_unit_types(scenario: Any) -> tuple[str, ...]:
    """The unit types a scenario's agents can have, in the scenario's order (none for grid worlds)."""
    if scenario.kind == "combat":
        return tuple(dict.fromkeys(scenario.ally_names()))
    if scenario.kind == "dynamic_team":
        return tuple(t for t in scenario.unit_types if any(t in g.types for g in scenario.groups))
    return ()


def parse_method(text: str) -> Method:
    """'im_qatten+cama', 'qmix+sight=21+dsr' ... -> Method; errors name the bad part."""
    parts = [p.strip() for p in str(text).split("+")]
    if not parts[0]:
        raise ValueError(f"method {text!r}: expected TRAINER[+modifier...], e.g. im_qatten+dsr")
    trainer, sets, sight, mode, ranges = parts[0], {}, None, "fixed", None
    per_type: list | None = None
    options: dict[str, Any] = {}
    for part in parts[1:]:
        key, _, value = part.partition("=")
        if key in SWITCHES and not value:
            sets.update(SWITCHES[key])
        elif key in ("dsr", "schedule"):
            if mode != "fixed":
                raise ValueError(f"method {text!r}: give one of dsr, dsr_type or schedule")
            mode = key
            ranges = parse_ranges(value, f"{text}: {key}") if value else None
            if key == "schedule" and ranges is None:
                raise ValueError(f"method {text!r}: schedule needs its ranges, e.g. schedule=2,4,6,8,10")
        elif key == "dsr_type":
            if mode not in ("fixed", "dsr") or (mode == "dsr" and per_type is None):
                raise ValueError(f"method {text!r}: give one of dsr, dsr_type or schedule")
            mode = "dsr"
            per_type = [] if per_type is None else per_type
            if value:
                group, sep, sets_text = value.partition(":")
                if not sep or not group:
                    raise ValueError(f"method {text!r}: dsr_type={value}: expected GROUP:D1,D2,.. (e.g. "
                                     "dsr_type=marine:3,6,9)")
                if any(g == group for g, _ in per_type):
                    raise ValueError(f"method {text!r}: group {group} is given twice")
                per_type.append((group, parse_ranges(sets_text, f"{text}: dsr_type {group}")))
        elif key == "joint" and not value:
            options["joint"] = True
        elif key == "controller" and value:
            if value not in CONTROLLERS:
                raise ValueError(f"method {text!r}: controller={value}: expected one of {', '.join(CONTROLLERS)}")
            options["controller"] = value
        elif key == "cost" and value:
            if value not in COSTS:
                raise ValueError(f"method {text!r}: cost={value}: expected one of {', '.join(COSTS)}")
            options["cost"] = value
        elif key == "lambda" and value:
            try:
                options["cost_lambda"] = float(value)
            except ValueError:
                raise ValueError(f"method {text!r}: lambda={value}: expected a number") from None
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
            known = sorted(SWITCHES) + ["dsr[=D1,D2,..]", "dsr_type[=GROUP:D1,D2,..]", "joint", "controller=NAME",
                                        "cost=range|area|table", "lambda=L", "schedule=D1,D2,..", "sight=D",
                                        "ucb_c=C", "ucb_window=W"]
            raise ValueError(f"method {text!r}: unknown modifier {part!r}; modifiers: {', '.join(known)}")
    if mode != "dsr" and (any(k.startswith("sight.") for k in sets) or options):
        raise ValueError(f"method {text!r}: ucb_c, ucb_window, joint, controller, cost and lambda need +dsr or +dsr_type")
    if options.get("joint") and per_type is None:
        raise ValueError(f"method {text!r}: joint needs +dsr_type")
    if ranges is not None and sight is not None and sight != max(ranges):
        raise ValueError(f"method {text!r}: sight={sight:g} must be the largest range of the set")
    if per_type:
        union = max(d for _, r in per_type for d in r)
        if sight is not None and sight != union:
            raise ValueError(f"method {text!r}: sight={sight:g} must be the largest range of the groups' sets")
    try:  # settings that contradict each other (lambda without a cost, ...) are errors of the method
        if options.get("cost") != "table":  # a table comes from the settings (sight.cost_table)
            Method(label=text, trainer=trainer, mode=mode, ranges=ranges,
                   per_type=None if per_type is None else tuple(per_type), options=tuple(options.items())
                   ).sight_spec("combat", 9.0, ("marine",) if per_type == [] else ())
    except ValueError as exc:
        raise ValueError(f"method {text!r}: {exc}") from None
    return Method(label=text, trainer=trainer, sets=sets, sight=sight, mode=mode, ranges=ranges,
                  per_type=None if per_type is None else tuple(per_type), options=tuple(options.items()))
