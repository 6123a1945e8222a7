"""Multi-agent environments behind one interface (`VecEnv`, `SingleEnv`, PettingZoo)."""
from smaclite_dsr.envs.base import SingleEnv, VecEnv, check_sight_range
from smaclite_dsr.envs.combat import CombatVecEnv
from smaclite_dsr.envs.factory import ENV_KINDS, make_env, make_vec_env, parallel_env, register_env_kind

register_env_kind("combat", CombatVecEnv, CombatVecEnv.OPTIONS)

__all__ = ["CombatVecEnv", "ENV_KINDS", "SingleEnv", "VecEnv", "check_sight_range", "make_env", "make_vec_env",
           "parallel_env", "register_env_kind"]
