"""Dynamic-team scenarios (REFIL's SMAC-DT families): both sides get the same composition of units,
drawn each episode uniformly over the allowed compositions, on an open map.

    name: dt-sz
    kind: dynamic_team
    episode_limit: 150
    map: {size: [32, 32]}
    groups:                                  # sub-armies: a multiset of these types, of a size in range
      - {types: [stalker, zealot], size: [3, 5]}
    train_sizes: [3, 4, 5]                   # team sizes (units a side) of training episodes
    test_sizes: [3, 4, 5]                    # ... and of test episodes (CAMA's default tests on [6, 7, 8])
    spawn: {separation: 14, jitter: 1.0}     # team centres 7 either side of the map centre, random angle
    unit_types: [stalker, zealot]
    enemy_handicap: 0                        # the scripted side fields this many fewer units (default 0)

Compositions are the Cartesian product over groups of the multisets of each group's types
(`combinations_with_replacement`), kept when the team size is allowed (REFIL's `symmetric_armies`
with CAMA's `constrain_num`); arrays are padded to the largest allowed team. `enemy_handicap: k`
removes k of the composition's units from the scripted side each episode, at random (SMAC's
`5m_vs_6m` asymmetry the other way round): REFIL's families are symmetric (k = 0), and a learner that
plays as well as the scripted side wins only about a third of their battles, so a small handicap gives
a task that a CPU budget can learn.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Mapping

from smaclite_dsr.scenario.combat_map import MAX_EPISODE_LIMIT, MAX_MAP_SIZE, parse_common, parse_map
from smaclite_dsr.scenario.unit_stats import load_unit_table
from smaclite_dsr.sim.unit_types import UnitType
from smaclite_dsr.validate import Fields

MAX_TEAM = 32
"""Largest team (units a side) of a dynamic-team map (REFIL's and CAMA's largest is 8)."""
MAX_COMPOSITIONS = 100_000
"""Most compositions a split may allow (they are enumerated when the env is built)."""


def _count_compositions(groups: list["CompositionGroup"]) -> int:
    """How many compositions the groups make before the team-size filter (no enumeration)."""
    total = 1
    for g in groups:
        k = len(g.types)
        total *= sum(math.comb(n + k - 1, k - 1) for n in range(g.size[0], g.size[1] + 1))
    return total


@dataclass(frozen=True)
class CompositionGroup:
    types: tuple[str, ...]
    size: tuple[int, int]


@dataclass(frozen=True)
class DynamicTeamScenario:
    name: str
    source: str
    episode_limit: int
    map_size: tuple[float, float]
    playable: tuple[float, float, float, float]
    groups: tuple[CompositionGroup, ...]
    train_sizes: tuple[int, ...]
    test_sizes: tuple[int, ...]
    separation: float
    jitter: float
    unit_types: tuple[str, ...]
    units: Mapping[str, UnitType]
    return_scale: float = 20.0
    sight_range: float = 9.0
    enemy_search_range: float = 0.0
    """An idle scripted unit walks to the nearest agent within this (edge to edge) instead of waiting
    at the attack point; 0, SMAClite's rule, never (docs/environments.md, "The scripted side")."""
    description: str = ""
    kind: str = "dynamic_team"
    enemy_handicap: int = 0

    def compositions(self, split: str = "train") -> list[tuple[str, ...]]:
        """Every allowed team of the split, as a tuple of unit type names (sorted by type order)."""
        sizes = set(self.train_sizes if split == "train" else self.test_sizes)
        per_group = []
        for g in self.groups:
            options = []
            for n in range(g.size[0], g.size[1] + 1):
                options += list(itertools.combinations_with_replacement(g.types, n))
            per_group.append(options)
        out = []
        for parts in itertools.product(*per_group):
            team = tuple(sorted((u for p in parts for u in p), key=self.unit_types.index))
            if len(team) in sizes:
                out.append(team)
        return out

    @property
    def max_team(self) -> int:
        return max(max(self.train_sizes), max(self.test_sizes))

    @property
    def n_agents(self) -> int:
        return self.max_team

    @property
    def n_enemies(self) -> int:
        return self.max_team


def parse_dynamic(data: dict, source: str) -> DynamicTeamScenario:
    f = Fields(data, source)
    f.str("kind", choices=("dynamic_team",))
    name = f.str("name")
    episode_limit = f.int("episode_limit", min=1, max=MAX_EPISODE_LIMIT)
    size, playable = parse_map(f)
    table = load_unit_table(f.sub("units") if f.has("units") else None)
    unit_types = f.str_list("unit_types")
    for t in unit_types:
        f.check(t in table, "unit_types", f"known unit types ({', '.join(sorted(table))})", t)
    groups = []
    for g in f.items("groups"):
        types = g.str_list("types")
        g.check(len(types) > 0, "types", "at least one unit type", [])
        for t in types:
            g.check(t in unit_types, "types", f"unit types listed in unit_types {list(unit_types)}", t)
        lo_hi = g.raw("size")
        ok = (isinstance(lo_hi, list) and len(lo_hi) == 2
              and all(isinstance(v, int) and not isinstance(v, bool) for v in lo_hi)
              and 0 <= lo_hi[0] <= lo_hi[1] <= MAX_TEAM)
        g.check(ok, "size", f"[min, max] integers with 0 <= min <= max <= {MAX_TEAM}", lo_hi)
        g.done()
        groups.append(CompositionGroup(tuple(types), (lo_hi[0], lo_hi[1])))
    f.check(len(groups) > 0, "groups", "at least one group", [])
    f.check(_count_compositions(groups) <= MAX_COMPOSITIONS, "groups",
            f"groups that make at most {MAX_COMPOSITIONS:,} compositions (got {_count_compositions(groups):,})",
            [{"types": list(g.types), "size": list(g.size)} for g in groups])

    def sizes(key):
        v = f.raw(key)
        f.check(isinstance(v, list) and v
                and all(isinstance(x, int) and not isinstance(x, bool) and 1 <= x <= MAX_TEAM for x in v),
                key, f"a non-empty list of team sizes in 1..{MAX_TEAM}", v)
        return tuple(sorted(set(v)))

    train, test = sizes("train_sizes"), sizes("test_sizes")
    sp = f.sub("spawn", {})
    separation = sp.float("separation", 14.0, positive=True, max=MAX_MAP_SIZE)
    jitter = sp.float("jitter", 1.0, min=0.0, max=10.0)
    sp.done()
    handicap = f.int("enemy_handicap", 0, min=0, max=MAX_TEAM - 1)
    smallest = min(train + test)
    f.check(handicap < smallest, "enemy_handicap",
            f"fewer units than the smallest team ({smallest}), so the scripted side keeps at least one", handicap)
    scen = DynamicTeamScenario(
        name=name, source=source, episode_limit=episode_limit, map_size=size, playable=playable,
        groups=tuple(groups), train_sizes=train, test_sizes=test, separation=separation, jitter=jitter,
        unit_types=tuple(unit_types), units=table, enemy_handicap=handicap, **parse_common(f))
    f.done()
    for split, key in (("train", "train_sizes"), ("test", "test_sizes")):
        comps = scen.compositions(split)
        made = {len(c) for c in comps}
        unmade = [n for n in getattr(scen, key) if n not in made]
        if unmade:
            f.fail(key, f"team sizes that the groups can make (group sizes {[list(g.size) for g in groups]} "
                   f"make no team of {', '.join(map(str, unmade))})", list(getattr(scen, key)))
        if all(all(table[u].healer for u in c) for c in comps):
            f.fail("groups", "compositions with at least one unit that can attack")
    x0, y0, x1, y1 = playable
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    reach = separation / 2 + jitter + 3
    if cx - reach < x0 or cx + reach > x1 or cy - reach < y0 or cy + reach > y1:
        f.fail("spawn.separation", f"team centres that fit inside the playable area {list(playable)}", separation)
    return scen
