"""The combat simulator: units as rows of (envs, units) arrays, pymunk for movement and collisions,
numba kernels for the combat rules. It knows nothing of observations or RL."""
from smaclite_dsr.sim.clock import LOOPS_PER_STEP, LOOP_SECONDS
from smaclite_dsr.sim.units import UnitType, UnitTable
from smaclite_dsr.sim.world import BattleWorld, Order

__all__ = ["BattleWorld", "Order", "UnitType", "UnitTable", "LOOPS_PER_STEP", "LOOP_SECONDS"]
