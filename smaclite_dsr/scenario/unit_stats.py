"""Reading the YAML unit table (`scenarios/units.yaml`) and a scenario's `units:` overrides into
`UnitType` records."""
from __future__ import annotations

from smaclite_dsr.paths import scenario_dir
from smaclite_dsr.sim.unit_types import UnitType
from smaclite_dsr.validate import Fields, load_yaml

ATTRIBUTES = ("light", "armored", "biological", "mechanical", "massive", "psionic", "structure")
_FIELDS = ("hp", "shield", "armor", "damage", "attacks", "bonus", "cooldown", "range", "speed", "radius",
           "attributes", "air", "hits", "heal_rate", "energy", "start_energy", "beam_width", "beam_depth",
           "scan_range", "cooldown_norm")


LIMITS = {"hp": 1e6, "shield": 1e6, "armor": 1e3, "damage": 1e5, "cooldown": 1e3, "range": 100.0, "speed": 100.0,
          "radius": 10.0, "heal_rate": 1e5, "energy": 1e5, "start_energy": 1e5, "beam_width": 100.0,
          "beam_depth": 100.0, "scan_range": 100.0, "cooldown_norm": 1e3, "bonus": 1e5}
"""Largest accepted value of each numeric unit field: far beyond any SC2 unit (the largest hp is about
1e4), small enough that sums over a battle stay exact in float64 and rewards stay finite."""
MIN_RADIUS = 0.05
"""Smallest unit radius (pymunk's collision solver fails on vanishing circles; SC2's smallest is 0.375)."""
MAX_ATTACKS = 16
"""Most attacks per volley (SC2's most is 2, the zealot's)."""


def parse_unit(name: str, f: Fields, base: UnitType | None = None) -> UnitType:
    """One unit type from its YAML fields; with `base`, fields not given keep the base's values."""

    def num(key, default=None, positive=False):
        fallback = getattr(base, key) if base is not None else default
        if fallback is None and not f.has(key):
            f.fail(key, "missing required field")
        low = MIN_RADIUS if key == "radius" else None if positive else 0.0
        return f.float(key, fallback, min=low, positive=positive, max=LIMITS[key])

    hp = num("hp", positive=True)
    attributes = f.str_list("attributes", list(base.attributes) if base else [])
    for a in attributes:
        f.check(a in ATTRIBUTES, "attributes", f"attributes among {list(ATTRIBUTES)}", a)
    bonus_f = f.sub("bonus", dict(base.bonus) if base else {})
    bonus = {}
    for attr in list(bonus_f.data):
        bonus_f.check(attr in ATTRIBUTES, attr, f"an attribute among {list(ATTRIBUTES)}", attr)
        bonus[attr] = bonus_f.float(attr, min=0.0, max=LIMITS["bonus"])
    bonus_f.done()
    default_hits = ([h for h, ok in (("ground", base.hits_ground), ("air", base.hits_air)) if ok]
                    if base else ["ground"])
    hits = f.str_list("hits", default_hits)
    for h in hits:
        f.check(h in ("ground", "air"), "hits", "a list of 'ground' and/or 'air'", hits)
    unit = UnitType(
        name=name, hp=hp, shield=num("shield", 0.0), armor=num("armor", 0.0), damage=num("damage"),
        attacks=f.int("attacks", base.attacks if base else 1, min=1, max=MAX_ATTACKS), bonus=bonus,
        cooldown=num("cooldown"), range=num("range"), speed=num("speed"), radius=num("radius", positive=True),
        attributes=tuple(attributes), air=f.bool("air", base.air if base else False),
        hits_ground="ground" in hits, hits_air="air" in hits, heal_rate=num("heal_rate", 0.0),
        energy=num("energy", 0.0), start_energy=num("start_energy", 0.0), beam_width=num("beam_width", 0.0),
        beam_depth=num("beam_depth", 0.0), scan_range=num("scan_range", 5.0),
        cooldown_norm=num("cooldown_norm", 15.0, positive=True),
    )
    f.done()
    f.check(unit.start_energy <= unit.energy, "start_energy", f"at most energy ({unit.energy:g})", unit.start_energy)
    f.check(unit.healer or unit.damage == 0 or unit.cooldown > 0, "cooldown",
            "a positive cooldown for a unit that attacks", unit.cooldown)
    return unit


def load_unit_table(overrides: Fields | None = None) -> dict[str, UnitType]:
    """The standard unit table, with a scenario's overrides and additions applied."""
    path = scenario_dir() / "units.yaml"
    root = Fields(load_yaml(path), str(path))
    table = {}
    for name in list(root.data):
        table[name] = parse_unit(name, root.sub(str(name)))
    root.done()
    if overrides is not None:
        for name in list(overrides.data):
            overrides.check(isinstance(name, str), str(name), "a unit type name (a string)", name)
            sub = overrides.sub(name)
            table[name] = parse_unit(name, sub, table.get(name))
        overrides.done()
    return table
