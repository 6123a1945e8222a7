"""Shared helpers: small hand-built battles on the raw simulator."""
from __future__ import annotations

import numpy as np
import pytest

from smaclite_dsr.scenario.unit_stats import load_unit_table
from smaclite_dsr.sim.orders import Order
from smaclite_dsr.sim.unit_types import UnitTable
from smaclite_dsr.sim.world import BattleWorld


class Battle:
    """One env with named allies and enemies at given positions on an open 64 x 64 field."""

    def __init__(self, allies, enemies, overrides=None):
        table = load_unit_table()
        for name, changes in (overrides or {}).items():
            table[name] = type(table[name])(**{**table[name].__dict__, **changes})
        self.table = UnitTable.of(list(table.values()))
        names = [n for n, _ in allies] + [n for n, _ in enemies]
        self.n_allies = len(allies)
        team = np.array([0] * len(allies) + [1] * len(enemies))
        self.world = BattleWorld(1, team, self.table, (0.0, 0.0, 64.0, 64.0))
        types = np.array([[self.table.index(n) for n in names]])
        pos = np.array([[p for _, p in allies] + [p for _, p in enemies]], dtype=float)
        self.world.reset_envs(np.array([0]), types, pos, np.ones_like(types, dtype=bool), np.array([[32.0, 32.0]]))

    def order(self, unit, kind, target=None, goal=None):
        w = self.world
        w.order[0, unit] = kind
        if target is not None:
            w.target[0, unit] = target
        if goal is not None:
            w.goal[0, unit] = goal

    def attack(self, unit, target):
        self.order(unit, Order.ATTACK, target=target)

    def loops(self, n):
        self.world.step(n)

    def hp(self, u):
        return float(self.world.hp[0, u])

    def shield(self, u):
        return float(self.world.shield[0, u])


@pytest.fixture
def battle():
    return Battle
