"""SMAC-style combat maps (fixed and dynamic teams) as a `VecEnv`: the env (`env`), its observation,
state and action-mask kernels (`features`, `entity_features`), SMAC's action semantics, reward and end
rules (`rules`), who fights in an episode (`rosters`), and the numba cache check (`kernel_cache`)."""
from smaclite_dsr.envs.combat.entity_features import EntityLayout
from smaclite_dsr.envs.combat.env import ACTION_NAMES, STATES, CombatVecEnv
from smaclite_dsr.envs.combat.features import N_FIXED_ACTIONS, FeatureLayout, MapConstants

__all__ = ["ACTION_NAMES", "CombatVecEnv", "EntityLayout", "FeatureLayout", "MapConstants", "N_FIXED_ACTIONS",
           "STATES"]
