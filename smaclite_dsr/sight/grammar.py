"""The one grammar of a sight specification: parsed here and formatted back here, whoever writes it.

A specification is a list of modifiers `KEY[=VALUE]`:

    sight=D              the fixed range D; with dsr, dsr_type or schedule it names the setting
                         (the paper's "d = 21 with DSR over {3, ..., 21}") and must be the set's largest
    dsr[=SET]            DSR over SET (no SET, in a method: the paper's set for the scenario kind and d)
    schedule=SET         the fixed schedule: the ranges in turn over equal phases of t_max
    dsr_type[=GROUP=SET] per-type DSR, one modifier per group (a unit type or agent<i>); no group, in a
                         method: every unit type of the team over the paper's set
    joint                per-type DSR with one SW-UCB over the product of the groups' sets
    controller=NAME      the bandit of dsr (`registry.CONTROLLERS`)
    cost=KIND, lambda=L  the sensing cost of the DSR objective (scaled return - L * cost(d))
    KEY=VALUE            a constant: ucb_c, ucb_window, or a controller's (`registry.setting_keys()`)

SET is D1,D2,.. or an interval A:B[:STEP] (the grid A, A+STEP, ..., B; step 1 by default).
The four places a specification is written all come here:
- a method string `TRAINER+MOD+MOD..` (`experiments.methods` splits off the trainer and its switches;
  `method_modifiers`) — also the run folder of a sweep, `<scenario>/<method>/seed<k>`;
- the CLI flags (`cli_modifiers`): --sight D, --dsr SET, --schedule SET, --dsr-per-type GROUP=SET..,
  --dsr-joint, --controller, --ucb-c, --ucb-window, --sight-cost, --cost-lambda;
- the YAML `sight:` block (config.yaml, `--set sight.KEY=VALUE`): `as_items` gives the flat keys a
  request sets, which `spec.SightSpec.from_flat` reads;
- the run folder name of `smaclite-train` (`variant`: sight9, dsr3-6-9, schedule2-4-6-8-10, ...).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from smaclite_dsr.sight import registry
from smaclite_dsr.sight.base import MAX_RANGES, check_ranges
from smaclite_dsr.sight.cost import COSTS

MODES = ("fixed", "dsr", "schedule")
SHARED_KEYS = {"ucb_c": float, "ucb_window": int}
"""The constants every source may set besides a controller's own: SW-UCB's c and w."""
METHOD_SPELLING = {k: k for k in ("sight", "dsr", "schedule", "dsr_type", "joint", "controller", "cost", "lambda")}
CLI_SPELLING = {"sight": "--sight", "dsr": "--dsr", "schedule": "--schedule", "dsr_type": "--dsr-per-type",
                "joint": "--dsr-joint", "controller": "--controller", "cost": "--sight-cost", "lambda": "--cost-lambda",
                "ucb_c": "--ucb-c", "ucb_window": "--ucb-window"}
SET_HELP = "positive distinct numbers separated by commas (e.g. 3,6,9) or an interval A:B[:STEP] (e.g. 1:21:0.5)"


def setting_type(key: str) -> type:
    return SHARED_KEYS[key] if key in SHARED_KEYS else registry.setting_type(key)


def known_setting(key: str) -> bool:
    return key in SHARED_KEYS or key in registry.setting_keys()


# ----- ranges and groups ----------------------------------------------------------------------------
def _interval(part: str, room: int = MAX_RANGES) -> list[float]:
    """'1:21' -> 1, 2, ..., 21; '1:21:0.5' -> 1, 1.5, ..., 21 (the end included when on the grid). The
    count is checked against `room` (what the set may still hold) before anything is expanded."""
    bits = [float(b) for b in part.split(":")]
    if len(bits) not in (2, 3) or (len(bits) == 3 and not bits[2] > 0) or not bits[1] >= bits[0] \
            or not all(map(math.isfinite, bits)):
        raise ValueError(f"an interval is A:B or A:B:STEP with A <= B and STEP > 0, got {part!r}")
    lo, hi, step = bits[0], bits[1], bits[2] if len(bits) == 3 else 1.0
    n = (hi - lo) / step + 1e-9
    if not n < room:  # (a float: 1:1e300 or a step of 1e-300 is refused without an int of 300 digits)
        before = f" after the {MAX_RANGES - room:,} before it" if room < MAX_RANGES else ""
        raise ValueError(f"a sight-range set holds at most {MAX_RANGES:,} ranges; {part} has "
                         f"{'more than 10^18' if n > 1e18 else f'{int(n) + 1:,}'}{before}")
    return [round(lo + k * step, 10) for k in range(int(np.floor(n)) + 1)]


def parse_ranges(text: Any, where: str = "ranges") -> tuple[float, ...]:
    """'3,6,9' -> (3.0, 6.0, 9.0); '1:21:0.5' -> the grid 1, 1.5, ..., 21; errors name `where`."""
    try:
        values = []
        parts = str(text).split(",")
        for i, part in enumerate(parts):
            if not part.strip():
                raise ValueError(f"range {i + 1} of {len(parts)} is empty" if len(parts) > 1 else "no ranges")
            values += _interval(part, MAX_RANGES - len(values)) if ":" in part else [float(part)]
        return check_ranges(values)
    except ValueError as exc:
        raise ValueError(f"{where}: expected {SET_HELP}, got {text!r} ({exc})") from None


def format_number(d: float) -> str:
    """3.0 -> '3', 0.5 -> '0.5': the shortest text that reads back to d."""
    short = f"{d:g}"
    return short if float(short) == d else repr(float(d))


def format_ranges(ranges: Sequence[float]) -> str:
    """(3.0, 6.0, 9.0) -> '3,6,9': the form `parse_ranges` reads back."""
    return ",".join(map(format_number, ranges))


def parse_group(text: Any, where: str = "--dsr-per-type") -> tuple[str, tuple[float, ...]]:
    """'marine=3,6,9' -> ('marine', (3.0, 6.0, 9.0)): one per-type group, GROUP=SET."""
    group, sep, ranges = str(text).partition("=")
    if not sep or not group.strip():
        raise ValueError(f"{where}: expected GROUP=D1,D2,.. (a unit type or agent<i>, e.g. marine=3,6,9), "
                         f"got {text!r}")
    return group.strip(), parse_ranges(ranges, f"{where} {group.strip()}")


def parse_per_type(items: Sequence[str], where: str = "--dsr-per-type") -> tuple[tuple[str, tuple[float, ...]], ...]:
    """['marine=3,6,9', 'medivac=6,9,12'] -> (('marine', (3, 6, 9)), ('medivac', (6, 9, 12)))."""
    return parse_sight([(where, "dsr_type", item) for item in items], spelling=CLI_SPELLING).per_type or ()


# ----- a request: what a specification says, before a scenario fills in its defaults -----------------
@dataclass(frozen=True)
class SightRequest:
    sight: float | None = None
    """sight=D: the fixed range, or the setting's d with a set."""
    mode: str | None = None
    """fixed, dsr or schedule; None: none given (the CLI keeps the config's, a method is fixed)."""
    ranges: tuple[float, ...] | None = None
    """The set of dsr or schedule; None: dsr's paper set (method) or not given."""
    per_type: tuple[tuple[str, tuple[float, ...]], ...] | None = None
    """Per-type groups; () for a bare dsr_type (every unit type of the team)."""
    options: tuple[tuple[str, Any], ...] = ()
    """joint, controller, cost, cost_lambda, as given."""
    settings: tuple[tuple[str, Any], ...] = ()
    """ucb_c, ucb_window and controllers' constants, as given."""


def parse_sight(modifiers: Iterable[tuple[str, str, Any]], prefix: str = "",
                spelling: Mapping[str, str] = METHOD_SPELLING, standalone: bool = False) -> SightRequest:
    """(where, KEY, VALUE or None) triples -> a SightRequest. `where` names the flag or the method part
    in errors; `prefix` leads an error about several modifiers; `spelling` says how the source spells
    each key (`--dsr-per-type` or `dsr_type`). `standalone` (a method string, which has no config
    under it): the constants and options need dsr or dsr_type among the modifiers."""
    sight, mode, ranges, mode_where = None, None, None, None
    per_type: list | None = None
    options: dict[str, Any] = {}
    settings: dict[str, Any] = {}
    spell = lambda key: spelling.get(key, key)  # noqa: E731
    for where, key, value in modifiers:
        value = None if value is None or value is True else str(value).strip()
        if key in ("dsr", "schedule", "dsr_type"):
            if mode is not None and not (key == mode_where[1] == "dsr_type"):
                raise ValueError(f"{prefix}give one of {spell('dsr')}, {spell('dsr_type')} or {spell('schedule')}, "
                                 f"not both ({spell(mode_where[1])} and {spell(key)})")
            mode, mode_where = ("dsr" if key == "dsr_type" else key), (where, key)
        if key == "sight" and value:
            sight = _number(where, value, "one positive number (e.g. 9)", positive=True)
        elif key in ("dsr", "schedule"):
            if key == "schedule" and not value:
                raise ValueError(f"{where}: schedule needs its ranges, e.g. schedule=2,4,6,8,10")
            ranges = parse_ranges(value, where) if value else None
        elif key == "dsr_type":
            per_type = [] if per_type is None else per_type
            if value:
                group = parse_group(value, where)
                if any(g == group[0] for g, _ in per_type):
                    raise ValueError(f"{where}: group {group[0]} is given twice")
                per_type.append(group)
        elif key == "joint" and not value:
            options["joint"] = True
        elif key == "controller" and value:
            registry.entry(value, where)
            options["controller"] = value
        elif key == "cost" and value:
            if value not in COSTS:
                raise ValueError(f"{where}: expected one of {', '.join(COSTS)}, got {value!r}")
            options["cost"] = value
        elif key == "lambda" and value:
            options["cost_lambda"] = _number(where, value, "a number >= 0")
        elif known_setting(key) and value:
            settings[key] = _setting(where, key, value)
        else:
            known = ["sight=D", "dsr[=D1,D2,..]", "dsr_type[=GROUP=D1,D2,..]", "joint", "controller=NAME",
                     "cost=range|area|table", "lambda=L", "schedule=D1,D2,..", "ucb_c=C", "ucb_window=W",
                     "KEY=VALUE (a controller's constant)"]
            raise ValueError(f"{where}: unknown modifier {key if value is None else f'{key}={value}'!r}; "
                             f"modifiers: {', '.join(known)}")
    if standalone and mode != "dsr" and (settings or options):
        raise ValueError(f"{prefix}ucb_c, ucb_window, a controller's constants, joint, controller, cost and lambda "
                         f"need +dsr or +dsr_type")
    if options.get("joint") and per_type is None:
        raise ValueError(f"{prefix}{spell('joint')} needs {spell('dsr_type')}")
    if sight is not None and ranges is not None:
        check_ranges(ranges, f"{prefix}{spell('sight')} {sight:g} with {spell(mode_where[1])}", named=sight)
    if sight is not None and per_type:
        union = sorted({d for _, r in per_type for d in r})
        check_ranges(union, f"{prefix}{spell('sight')} {sight:g} with {spell('dsr_type')} (the groups' sets)",
                     named=sight)
    if sight is not None and mode is None:
        mode = "fixed"
    return SightRequest(sight=sight, mode=mode, ranges=ranges, per_type=None if per_type is None else tuple(per_type),
                        options=tuple(options.items()), settings=tuple(settings.items()))


def _number(where: str, value: str, expected: str, positive: bool = False) -> float:
    try:
        number = float(value)
    except ValueError:
        number = math.nan
    if not math.isfinite(number) or number < 0 or (positive and number == 0):
        raise ValueError(f"{where}: expected {expected}, got {value!r}")
    return number


def _setting(where: str, key: str, value: str) -> Any:
    """A constant's value, typed by its field and checked by its owner (SightSpec or the controller's
    settings)."""
    kind = setting_type(key)
    try:
        number = kind(value)
    except ValueError:
        raise ValueError(f"{where}: expected {'an integer' if kind is int else 'a number'}, got {value!r}") from None
    try:
        check_setting(key, number)
    except ValueError as exc:
        raise ValueError(f"{where}: out of range ({exc})") from None
    return number


def check_setting(key: str, value: Any) -> None:
    """Raise ValueError when a constant's value is out of its range (the message names the key)."""
    if key == "ucb_c" and not (math.isfinite(value) and value >= 0):
        raise ValueError(f"ucb_c must be >= 0, got {value}")
    if key == "ucb_window" and not value >= 1:
        raise ValueError(f"ucb_window must be a positive integer, got {value}")
    if key not in SHARED_KEYS:
        registry.setting_keys()[key](**{key: value})


def format_sight(request: SightRequest) -> str:
    """The method-string form of a request ('sight=21+dsr=3,6,9+controller=ducb'), which `parse_sight`
    over `method_modifiers` reads back to the same request."""
    parts = []
    if request.sight is not None:
        parts.append(f"sight={format_number(request.sight)}")
    if request.per_type is not None:
        parts += [f"dsr_type={g}={format_ranges(r)}" for g, r in request.per_type] or ["dsr_type"]
    elif request.mode in ("dsr", "schedule"):
        parts.append(request.mode + (f"={format_ranges(request.ranges)}" if request.ranges is not None else ""))
    for key, value in request.options:
        parts.append("joint" if key == "joint" else f"{'lambda' if key == 'cost_lambda' else key}={_text(value)}")
    parts += [f"{key}={_text(value)}" for key, value in request.settings]
    return "+".join(parts)


def _text(value: Any) -> str:
    return format_number(value) if isinstance(value, float) else str(value)


def method_modifiers(parts: Sequence[str], text: str) -> list[tuple[str, str, str | None]]:
    """A method string's sight parts ('dsr=3,6,9', 'joint') as (where, key, value) triples."""
    out = []
    for part in parts:
        key, sep, value = part.partition("=")
        if sep and not value.strip():
            raise ValueError(f"method {text!r}: {part}: an empty value (give one, e.g. dsr=3,6,9, or drop the '=')")
        out.append((f"method {text!r}: {part}", key.strip(), value if sep else None))
    return out


def cli_modifiers(sight: Any = None, dsr: Any = None, schedule: Any = None, per_type: Sequence[str] | None = None,
                  joint: bool = False, controller: str | None = None, ucb_c: Any = None, ucb_window: Any = None,
                  cost: str | None = None, cost_lambda: Any = None) -> list[tuple[str, str, Any]]:
    """The sight flags of `smaclite-train` as (flag, key, value) triples; flags not given are left out."""
    out = [(CLI_SPELLING[k], k, v) for k, v in (("sight", sight), ("dsr", dsr), ("schedule", schedule))
           if v is not None]
    out += [(CLI_SPELLING["dsr_type"], "dsr_type", item) for item in per_type or ()]
    out += [(CLI_SPELLING[k], k, v) for k, v in (("joint", True if joint else None), ("controller", controller),
                                                 ("cost", cost), ("lambda", cost_lambda), ("ucb_c", ucb_c),
                                                 ("ucb_window", ucb_window)) if v is not None]
    return out


def as_items(request: SightRequest) -> dict[str, Any]:
    """The flat `sight:` keys a request sets, over any other layer (the CLI's flags): a set-giving
    modifier replaces mode, ranges and groups together; the others set only their own key."""
    items: dict[str, Any] = {}
    if request.mode == "fixed":
        items.update(mode="fixed", ranges=[request.sight], per_type={}, joint=False)
    elif request.mode is not None:
        groups = {g: list(r) for g, r in request.per_type or ()}
        ranges = sorted({d for r in groups.values() for d in r}) if groups else list(request.ranges or ())
        items.update(mode=request.mode, ranges=ranges, per_type=groups, joint=False)
    for key, value in request.options:
        items[key] = value
    items.update(dict(request.settings))
    return items


# ----- run folder names -------------------------------------------------------------------------------
def variant(spec: Any) -> str:
    """A resolved spec's run folder name: sight9, dsr3-6-9, schedule2-4-6-8-10 (plus _c/_w when not the
    paper's), dsr3-6-9_ducb (plus the constants not at their default: _ducbg0.99),
    dsrtype_marine3-6-9_medivac6-9-12[_joint], ..._cost-area0.001."""
    ranges = "-".join(f"{d:g}" for d in spec.ranges)
    if spec.mode == "fixed":
        return f"sight{ranges}"
    name = f"{spec.mode}{ranges}"
    if spec.per_type:
        name = "dsrtype_" + "_".join(f"{g}{'-'.join(f'{d:g}' for d in r)}" for g, r in spec.per_type)
        name += "_joint" * spec.joint
    if spec.mode == "dsr":
        settings = spec.settings
        if spec.controller != "swucb":
            name += f"_{spec.controller}"
            for key, letter in settings.SHORT.items():
                if not registry.is_default(settings, key):
                    name += f"{letter}{getattr(settings, key):g}"
        if spec.ucb_c != registry.DEFAULT_UCB_C and "ucb_c" in settings.SHARED:
            name += f"_c{spec.ucb_c:g}"
        if spec.ucb_window != registry.DEFAULT_UCB_WINDOW and "ucb_window" in settings.SHARED:
            name += f"_w{spec.ucb_window}"
        if spec.cost != "none":
            name += f"_cost-{spec.cost}{spec.cost_lambda:g}"
    return name
