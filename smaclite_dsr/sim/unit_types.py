"""Unit types as data: one frozen record per type, and a `UnitTable` of per-type arrays that the
combat kernels index by type id (SMAX's layout: stats are tables, units are rows)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, NamedTuple, Sequence

import numpy as np

from smaclite_dsr.sim.clock import LOOP_SECONDS, seconds_to_loops

SCAN_MARGIN = 0.5
"""StarCraft II's scan range since Legacy of the Void: a unit that attacks acquires targets within its
weapon range + 0.5 (never less than its type's `scan_range`, 5 by default), so that a marine (range 5)
scans 5.5 and a stalker (6) 6.5, while melee units stay at 5 (Liquipedia, *Automatic Targeting*)."""

# columns of `UnitTable.stats_matrix()`, the kernels' view of the unit types
(C_HP, C_SHIELD, C_ARMOR, C_DAMAGE, C_ATTACKS, C_COOLDOWN, C_RANGE, C_SPEED, C_RADIUS, C_AIR, C_HITS_GROUND,
 C_HITS_AIR, C_HEAL, C_ENERGY, C_BEAM_W, C_BEAM_D, C_SCAN, C_START_ENERGY, C_COOLDOWN_NORM) = range(19)


class TypeArrays(NamedTuple):
    """The unit types as every numba kernel reads them: one struct argument instead of a column each
    (numba passes a NamedTuple of arrays as one typed struct, and caches kernels that take one). Every
    per-type number is a column of `stats`: a call unboxes each array of its structs, used or not, so
    the types are two arrays, not one per attribute."""

    stats: np.ndarray
    """(n_types, 19) float64, columns C_HP ... C_COOLDOWN_NORM (`UnitTable.stats_matrix`)."""
    bonus: np.ndarray
    """(n_types, n_types) float64: extra damage per attack of type a against type b."""


@dataclass(frozen=True)
class UnitType:
    """One unit type's stats, in Faster-speed seconds (liquipedia's values)."""

    name: str
    hp: float
    shield: float
    armor: float
    damage: float
    """Damage of one attack, before bonus and armor."""
    attacks: int
    """Attacks per volley (zealot 2, colossus 2)."""
    bonus: Mapping[str, float]
    """Extra damage per attack against targets with an attribute, e.g. {"armored": 10}."""
    cooldown: float
    """Seconds between volleys."""
    range: float
    """Attack (or heal) range, edge to edge."""
    speed: float
    """Movement speed, units per second."""
    radius: float
    attributes: tuple[str, ...]
    air: bool
    """Air units fly over ground units (no collision with them)."""
    hits_ground: bool
    hits_air: bool
    heal_rate: float = 0.0
    """Hp healed per second (medivac 12.6); a unit with heal_rate > 0 is a healer and never attacks."""
    energy: float = 0.0
    """Maximum energy (medivac 200)."""
    start_energy: float = 0.0
    beam_width: float = 0.0
    """Colossus: its attack hits every enemy ground unit in a beam this wide across the target..."""
    beam_depth: float = 0.0
    """... and this deep along the line of fire."""
    scan_range: float = 5.0
    """Distance (edge to edge) at which the scripted AI acquires targets: at least the attack range +
    `SCAN_MARGIN` for a unit that attacks (StarCraft II's rule since Legacy of the Void)."""
    cooldown_norm: float = 15.0
    """SMAC's normaliser of the cooldown (or, for healers, energy) feature of the global state, in loops."""

    @property
    def healer(self) -> bool:
        return self.heal_rate > 0

    @property
    def cooldown_loops(self) -> int:
        return seconds_to_loops(self.cooldown) if self.cooldown > 0 else 1


@dataclass
class UnitTable:
    """Per-type arrays, indexed by type id (the order of `types`)."""

    types: tuple[UnitType, ...]
    names: tuple[str, ...] = field(init=False)
    hp: np.ndarray = field(init=False)

    def __post_init__(self):
        t = self.types
        self.names = tuple(u.name for u in t)
        f = lambda attr: np.array([float(getattr(u, attr)) for u in t], dtype=np.float64)  # noqa: E731
        self.hp = f("hp")
        self.shield = f("shield")
        self.armor = f("armor")
        self.damage = f("damage")
        self.attacks = np.array([u.attacks for u in t], dtype=np.int64)
        self.cooldown_loops = np.array([u.cooldown_loops for u in t], dtype=np.float64)
        self.range = f("range")
        self.speed = f("speed")
        self.step_length = self.speed * LOOP_SECONDS
        self.radius = f("radius")
        self.air = np.array([u.air for u in t], dtype=np.bool_)
        self.hits_ground = np.array([u.hits_ground for u in t], dtype=np.bool_)
        self.hits_air = np.array([u.hits_air for u in t], dtype=np.bool_)
        self.heal_per_loop = f("heal_rate") * LOOP_SECONDS
        self.healer = self.heal_per_loop > 0
        self.energy = f("energy")
        self.start_energy = f("start_energy")
        self.beam_width = f("beam_width")
        self.beam_depth = f("beam_depth")
        self.scan_range = np.maximum(f("scan_range"), np.where(self.healer, self.range, self.range + SCAN_MARGIN))
        self.cooldown_norm = f("cooldown_norm")
        # bonus[a, b]: extra damage per attack of type a against type b
        self.bonus = np.array([[sum(a.bonus.get(attr, 0.0) for attr in b.attributes) for b in t] for a in t],
                              dtype=np.float64).reshape(len(t), len(t))
        self.arrays = TypeArrays(self.stats_matrix(), np.ascontiguousarray(self.bonus))
        """The kernels' view, built once."""

    def stats_matrix(self) -> np.ndarray:
        """(n_types, 19) float64 matrix, columns C_HP ... C_COOLDOWN_NORM; a healer has C_HEAL > 0."""
        cols = [self.hp, self.shield, self.armor, self.damage, self.attacks.astype(np.float64),
                self.cooldown_loops, self.range, self.speed, self.radius, self.air.astype(np.float64),
                self.hits_ground.astype(np.float64), self.hits_air.astype(np.float64), self.heal_per_loop,
                self.energy, self.beam_width, self.beam_depth, self.scan_range, self.start_energy,
                self.cooldown_norm]
        return np.ascontiguousarray(np.stack(cols, axis=1))

    @classmethod
    def of(cls, types: Sequence[UnitType]) -> "UnitTable":
        return cls(tuple(types))

    def index(self, name: str) -> int:
        return self.names.index(name)

    def __len__(self) -> int:
        return len(self.types)
