"""Combat scenarios (SMAC-style maps): the typed record and its YAML parser.

A scenario file (see docs/environments.md, "Scenario files"):

    name: 5m_vs_6m
    kind: combat
    episode_limit: 70
    map: {size: [32, 32], playable: [0, 8, 32, 24]}     # playable: x0, y0, x1, y1
    allies:  [{at: [9, 16],  units: {marine: 5}}]
    enemies: [{at: [23, 16], units: {marine: 6}}]
    attack_point: [9, 16]        # where the scripted side attack-moves
    unit_types: []               # one-hot order of unit types in features (SMAC's unit_type_bits)
    spawn_jitter: 0.5            # uniform offset of each unit's spawn, per axis
    sight_range: 9               # default sight range d
    return_scale: 20             # DSR divides episode returns by this (appendix B)
    enemy_search_range: 0        # >0: idle enemies walk to the nearest agent within it (0: they wait)
    units: {marine: {hp: 55}}    # optional: override or add unit types
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from smaclite_dsr.scenario.unit_stats import load_unit_table
from smaclite_dsr.sim.unit_types import UnitType
from smaclite_dsr.validate import Fields

SPAWN_GAP = 0.05
"""Gap between neighbouring units of a spawn grid (SMAClite's GROUP_BUFFER)."""
MAX_UNITS = 64
"""Most units a side (SMAC's largest map, 27m_vs_30m, has 30): arrays and observations grow with it."""
MAX_MAP_SIZE = 1024.0
"""Largest map side (SC2's maps are at most 256): beyond it float32 observations lose the unit scale."""
MAX_EPISODE_LIMIT = 100_000
"""Longest episode, in env steps (SMAC's longest limit is 400)."""
LIMITS = {"spawn_jitter": 10.0, "return_scale": 1e9, "sight_range": MAX_MAP_SIZE}
"""Largest accepted values of the scenario-level numbers shared by combat and dynamic-team files."""
MIN_RETURN_SCALE = 1e-6
"""Smallest `return_scale` (the divisor of every episode return DSR sees): an episode's return is bounded by
the scenario (at most 20 scaled on combat maps, the episode's deliveries on RWARE), so above it the scaled
returns stay far inside float range; 1e-308 made them infinite."""


@dataclass(frozen=True)
class UnitGroup:
    """Units spawned on a touching grid centred on `at`, in the order given."""

    at: tuple[float, float]
    units: tuple[tuple[str, int], ...]

    @property
    def count(self) -> int:
        return sum(n for _, n in self.units)

    def unit_names(self) -> list[str]:
        return [name for name, n in self.units for _ in range(n)]


@dataclass(frozen=True)
class CombatScenario:
    name: str
    source: str
    episode_limit: int
    map_size: tuple[float, float]
    playable: tuple[float, float, float, float]
    allies: tuple[UnitGroup, ...]
    enemies: tuple[UnitGroup, ...]
    attack_point: tuple[float, float]
    unit_types: tuple[str, ...]
    spawn_jitter: float
    units: Mapping[str, UnitType]
    return_scale: float = 20.0
    sight_range: float = 9.0
    enemy_search_range: float = 0.0
    """An idle scripted unit walks to the nearest agent within this (edge to edge) instead of waiting
    at the attack point; 0, SMAClite's rule, never (docs/environments.md, "The scripted side")."""
    """Default sight range d of the agents (SMAC's 9)."""
    description: str = ""
    kind: str = "combat"

    @property
    def n_agents(self) -> int:
        return sum(g.count for g in self.allies)

    @property
    def n_enemies(self) -> int:
        return sum(g.count for g in self.enemies)

    def ally_names(self) -> list[str]:
        return [n for g in self.allies for n in g.unit_names()]

    def enemy_names(self) -> list[str]:
        return [n for g in self.enemies for n in g.unit_names()]

    def spawn_layout(self) -> np.ndarray:
        """(n_agents + n_enemies, 2) spawn centres, allies first, before jitter."""
        return np.concatenate([group_layout(g, self.units) for g in self.allies + self.enemies], axis=0)


def group_layout(group: UnitGroup, units: Mapping[str, UnitType]) -> np.ndarray:
    """Row-by-row ceil(sqrt(n)) grid of touching cells centred on the group's point (SMAClite's)."""
    names = group.unit_names()
    n = len(names)
    side = math.ceil(math.sqrt(n))
    cell = 2 * max(units[name].radius for name in names) + SPAWN_GAP
    rows = math.ceil(n / side)
    out = np.zeros((n, 2))
    for i in range(n):
        r, c = divmod(i, side)
        out[i, 0] = group.at[0] + (c - (side - 1) / 2) * cell
        out[i, 1] = group.at[1] + ((rows - 1) / 2 - r) * cell
    return out


def parse_map(f: Fields) -> tuple[tuple[float, float], tuple[float, float, float, float]]:
    """The `map` block of a combat or dynamic-team file: its size and playable area (x0, y0, x1, y1)."""
    m = f.sub("map")
    size = m.vec("size", 2)
    m.check(0 < size[0] <= MAX_MAP_SIZE and 0 < size[1] <= MAX_MAP_SIZE, "size",
            f"a positive width and height of at most {MAX_MAP_SIZE:g}", list(size))
    playable = m.vec("playable", 4, [0.0, 0.0, size[0], size[1]])
    x0, y0, x1, y1 = playable
    m.check(0 <= x0 < x1 <= size[0] and 0 <= y0 < y1 <= size[1], "playable",
            f"x0 < x1 and y0 < y1 inside the map size {list(size)}", list(playable))
    m.done()
    return size, playable


def _parse_groups(f: Fields, name: str, table: Mapping[str, UnitType]) -> tuple[UnitGroup, ...]:
    groups = []
    items = f.items(name)
    f.check(len(items) > 0, name, "a non-empty list of unit groups", [])
    total = 0
    for g in items:
        at = g.vec("at", 2, bound=MAX_MAP_SIZE)
        units_f = g.sub("units")
        units = []
        for unit in list(units_f.data):
            if not isinstance(unit, str) or unit not in table:
                units_f.fail(str(unit), f"a known unit type ({', '.join(sorted(table))})", unit)
            units.append((unit, units_f.int(unit, min=1, max=MAX_UNITS)))
            total += units[-1][1]
            if total > MAX_UNITS:
                units_f.fail(unit, f"at most {MAX_UNITS} units in all the {name} (got {total} so far)",
                             units[-1][1])
        units_f.done()
        g.check(len(units) > 0, "units", "at least one unit type with a count", {})
        g.done()
        groups.append(UnitGroup(at=at, units=tuple(units)))
    return tuple(groups)


def parse_common(f: Fields) -> dict:
    """The scenario-level numbers that combat and dynamic-team files share, bounded."""
    return dict(return_scale=f.float("return_scale", 20.0, min=MIN_RETURN_SCALE, max=LIMITS["return_scale"]),
                sight_range=f.float("sight_range", 9.0, positive=True, max=LIMITS["sight_range"]),
                enemy_search_range=f.float("enemy_search_range", 0.0, min=0.0, max=2 * MAX_MAP_SIZE),
                description=f.str("description", ""))


def parse_combat(data: dict, source: str) -> CombatScenario:
    f = Fields(data, source)
    f.str("kind", "combat", choices=("combat",))
    name = f.str("name")
    episode_limit = f.int("episode_limit", min=1, max=MAX_EPISODE_LIMIT)
    size, playable = parse_map(f)
    x0, y0, x1, y1 = playable
    table = load_unit_table(f.sub("units") if f.has("units") else None)
    allies = _parse_groups(f, "allies", table)
    enemies = _parse_groups(f, "enemies", table)
    used = {n for g in allies + enemies for n, _ in g.units}
    unit_types = f.str_list("unit_types", [])
    for t in unit_types:
        f.check(t in table, "unit_types", f"known unit types ({', '.join(sorted(table))})", t)
    f.check(len(set(unit_types)) == len(unit_types), "unit_types", "no repeated unit type", list(unit_types))
    if unit_types:
        missing = sorted(used - set(unit_types))
        f.check(not missing, "unit_types", f"a list naming every unit type used (missing {missing})",
                list(unit_types))
    attack_point = f.vec("attack_point", 2)
    f.check(x0 <= attack_point[0] <= x1 and y0 <= attack_point[1] <= y1, "attack_point",
            "a point inside the playable area", list(attack_point))
    scenario = CombatScenario(
        name=name, source=source, episode_limit=episode_limit, map_size=size, playable=playable,
        allies=allies, enemies=enemies, attack_point=attack_point, unit_types=tuple(unit_types),
        spawn_jitter=f.float("spawn_jitter", 0.0, min=0.0, max=LIMITS["spawn_jitter"]), units=table,
        **parse_common(f),
    )
    f.done()
    for side, groups in (("allies", allies), ("enemies", enemies)):
        for i, g in enumerate(groups):
            pos = group_layout(g, table)
            r = max(table[n].radius for n in g.unit_names())
            inside = (pos[:, 0] - r >= x0) & (pos[:, 0] + r <= x1) & (pos[:, 1] - r >= y0) & (pos[:, 1] + r <= y1)
            if not inside.all():
                f.fail(f"{side}[{i}].units", f"a group that fits inside the playable area {list(playable)} "
                       f"around {list(g.at)}", dict(g.units))
    if any(table[n].healer for n in scenario.enemy_names()) and all(table[n].healer for n in scenario.enemy_names()):
        f.fail("enemies", "at least one unit that can attack")
    if all(table[n].healer for n in scenario.ally_names()):
        f.fail("allies", "at least one unit that can attack")
    return scenario
