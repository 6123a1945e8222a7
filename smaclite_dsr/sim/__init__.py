"""The combat simulator: units as rows of (envs, units) arrays, pymunk for movement and collisions,
numba kernels for the combat rules. It knows nothing of observations or RL."""
from smaclite_dsr.sim.clock import LOOP_SECONDS, LOOPS_PER_STEP
from smaclite_dsr.sim.unit_types import TypeArrays, UnitTable, UnitType
from smaclite_dsr.sim.world import BattleState, BattleWorld, Order

__all__ = ["BattleState", "BattleWorld", "Order", "TypeArrays", "UnitType", "UnitTable", "LOOPS_PER_STEP",
           "LOOP_SECONDS"]
