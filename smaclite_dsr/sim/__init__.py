"""The combat simulator: units as rows of (envs, units) arrays, pymunk for movement and collisions,
numba kernels for the combat rules. It knows nothing of observations or RL.

Import from the module that defines a name (`sim.world.BattleWorld`, `sim.unit_types.UnitTable`): this
package's front re-exports nothing, so that the scenario loader, which reads `sim.unit_types`, loads
neither pymunk nor numba.
"""
