"""Methods of a comparison, named as a user types them: a trainer plus modifiers joined by `+`.

    qmix                 the trainer at the scenario's default sight range
    qmix+dsr             DSR over the paper's set for that range (combat: 3, 6, ..., d; LBF: 2, 4, ..., d;
                         RWARE: 1, 2, ..., d), e.g. {3, 6, 9} for d = 9
    qmix+dsr=3,6,9       DSR over an explicit set
    qmix+sight=21+dsr    the setting d = 21, with DSR over {3, 6, ..., 21}
    qmix+schedule=2,4,6  the fixed progressive schedule
    im_qatten+cama       CAMA's attention-weight ranking on IM-Qatten (`cama_ranking: true`)
    im_qatten+qatten     Yang et al.'s Qatten mixer (`mixer: qatten`)
    qmix+timeout_terminal  a timeout stored as a terminal, as EPyMARL (`timeout_as_terminal: true`)
    qmix+bf16            the networks' products in bfloat16 (`precision: bfloat16`; its runs apart from float32's)
    qmix+dsr+ucb_c=1     DSR with SW-UCB's exploration constant c = 1 (default 2)
    qmix+dsr+ucb_window=1000   DSR with a sliding window of 1000 episodes (default 5000)
    qmix+dsr+controller=ducb   DSR with another bandit (ducb, swts, exp3, halving, progress,
                         rising; see sight/)
    qmix+dsr_type        per-type DSR: one SW-UCB per unit type of the team, each over the paper's set
    qmix+dsr_type=marine=3,6,9+dsr_type=medivac=6,9,12   per-type DSR over explicit sets (one
                         modifier per group: a unit type or agent<i>; GROUP=SET as --dsr-per-type)
    qmix+dsr_type+joint  per-type DSR with one SW-UCB over the product of the groups' sets
    qmix+dsr+cost=area+lambda=0.001   DSR whose objective is scaled return - 0.001 d^2
    qmix+dsr+controller=progress+progress_window=50   a controller's constant (any `--set sight.KEY`)

The sight modifiers are `sight.grammar`'s; this module adds the trainer and its switches, and the
defaults a scenario fills in (its range, the paper's set for its kind, its unit types).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

from smaclite_dsr.sight import SightSpec
from smaclite_dsr.sight.grammar import SightRequest, as_items, method_modifiers, parse_sight
from smaclite_dsr.sight.spec import paper_set

SWITCHES: dict[str, dict[str, Any]] = {
    "cama": {"cama_ranking": True},
    "qatten": {"mixer": "qatten"},
    "timeout_terminal": {"timeout_as_terminal": True},
    "bf16": {"precision": "bfloat16"},
}
"""Modifiers that are plain trainer settings."""
OWNED = {"mode": "fixed", "controller": "swucb", "joint": False, "cost": "none", "cost_lambda": 0.0}
"""What a method always says, given or not: a method owns its mode, set, groups, controller and cost
(its constants and a cost table come from the settings, `+ucb_c=` or `--set sight.KEY`)."""


@dataclass(frozen=True)
class Method:
    label: str
    trainer: str
    sets: dict[str, Any] = field(default_factory=dict)
    """Trainer settings of the switches and the sight constants (`sight.ucb_c`, ...), as `--set` keys."""
    request: SightRequest = SightRequest()
    """The sight modifiers, parsed by the grammar."""

    @property
    def sight(self) -> float | None:
        """The fixed range (or the setting's d with DSR); None: the scenario's default."""
        return self.request.sight

    @property
    def mode(self) -> str:
        return self.request.mode or "fixed"

    @property
    def ranges(self) -> tuple[float, ...] | None:
        """DSR or schedule set; None with DSR: the paper's set for the kind and d."""
        return self.request.ranges

    @property
    def per_type(self) -> tuple[tuple[str, tuple[float, ...]], ...] | None:
        """Per-type DSR groups; () for `dsr_type` without sets: every unit type of the team, the paper's set."""
        return self.request.per_type

    @property
    def options(self) -> tuple[tuple[str, Any], ...]:
        """Sight settings of the method: joint, controller, cost, cost_lambda."""
        return self.request.options

    def sight_items(self, kind: str, default_range: float, unit_types: tuple[str, ...] = ()) -> dict[str, Any]:
        """The flat `sight:` keys the method sets on a scenario of this kind, default range and agents'
        unit types (the scenario's defaults filled in)."""
        d = self.sight if self.sight is not None else default_range
        r = self.request
        if self.mode == "fixed":
            resolved = SightRequest(sight=d, mode="fixed")
        elif self.per_type is not None:
            groups = self.per_type
            if not groups:
                if not unit_types:
                    raise ValueError(f"method {self.label!r}: dsr_type without sets needs unit types; this scenario "
                                     "has none: name agent groups, e.g. dsr_type=agent0=2,4+dsr_type=agent1=6,8")
                groups = tuple((t, self.ranges or paper_set(kind, d)) for t in unit_types)
            resolved = SightRequest(mode="dsr", per_type=groups, options=r.options)
        else:
            ranges = self.ranges if self.ranges is not None else paper_set(kind, d)
            resolved = SightRequest(mode=self.mode, ranges=ranges, options=r.options)
        return {**OWNED, **as_items(resolved)}

    def sight_spec(self, kind: str, default_range: float, unit_types: tuple[str, ...] = (),
                   settings: Mapping[str, Any] | None = None) -> SightSpec:
        """The method's sight spec on a scenario of this kind, default range and agents' unit types;
        `settings`: the other flat sight keys (the constants, a cost table) from the run's config."""
        return SightSpec.from_flat({**(settings or {}), **self.sight_items(kind, default_range, unit_types)})


def agent_unit_types(scenario: Any) -> tuple[str, ...]:
    """The unit types a scenario's agents can have, in the scenario's order (none for grid worlds)."""
    if scenario.kind == "combat":
        return tuple(dict.fromkeys(scenario.ally_names()))
    if scenario.kind == "dynamic_team":
        return tuple(t for t in scenario.unit_types if any(t in g.types for g in scenario.groups))
    return ()


REFERENCES = ("pymarlzooplus",)
"""Reference implementations whose runs a study may hold beside ours (benchmarks/reference/), named by
method as `<reference>-<trainer>+sight=<d>`."""


def reference_of(text: str) -> tuple[str, str] | None:
    """(reference, our method it mirrors) of a reference implementation's method label
    (`pymarlzooplus-qmix+sight=8` -> ('pymarlzooplus', 'qmix+sight=8')); None for one of ours."""
    for ref in REFERENCES:
        if str(text).startswith(f"{ref}-"):
            return ref, str(text)[len(ref) + 1:]
    return None


def trainer_of(text: str) -> str:
    """The trainer a method's label starts with (`qmix+sight=10+dsr` -> qmix), for a label that may not parse."""
    return str(text).split("+", 1)[0].strip()


def parse_method(text: str) -> Method:
    """'im_qatten+cama', 'qmix+sight=21+dsr' ... -> Method; errors name the bad part."""
    parts = [p.strip() for p in str(text).split("+")]
    trainer, sets = trainer_of(text), {}
    if not trainer:
        raise ValueError(f"method {text!r}: expected TRAINER[+modifier...], e.g. im_qatten+dsr")
    for part in parts[1:]:
        if part in SWITCHES:
            sets.update(SWITCHES[part])
    request = parse_sight(method_modifiers([p for p in parts[1:] if p not in SWITCHES], text),
                          prefix=f"method {text!r}: ", standalone=True)
    sets.update({f"sight.{key}": value for key, value in request.settings})
    method = Method(label=text, trainer=trainer, sets=sets, request=request)
    try:  # settings that contradict each other (lambda without a cost, ...) are errors of the method
        if dict(request.options).get("cost") != "table":  # a table comes from the settings (sight.cost_table)
            method.sight_spec("combat", 9.0, ("marine",), dict(request.settings))
    except ValueError as exc:
        raise ValueError(f"method {text!r}: {exc}") from None
    return method
