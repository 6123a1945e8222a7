"""Multi-agent environments behind one interface (`VecEnv`, `SingleEnv`, PettingZoo)."""
from smaclite_dsr.envs.base import VecEnv, check_sight_range
from smaclite_dsr.envs.combat import CombatVecEnv
from smaclite_dsr.envs.factory import ENV_KINDS, make_env, make_vec_env, parallel_env, register_env_kind
from smaclite_dsr.envs.single_env import SingleEnv

register_env_kind("combat", CombatVecEnv, CombatVecEnv.OPTIONS)
register_env_kind("dynamic_team", CombatVecEnv, CombatVecEnv.OPTIONS)

__all__ = ["CombatVecEnv", "ENV_KINDS", "SingleEnv", "VecEnv", "check_sight_range", "make_env", "make_vec_env",
           "parallel_env", "register_env_kind"]

from smaclite_dsr.envs.lbf import LBFVecEnv  # noqa: E402
from smaclite_dsr.envs.rware import RWAREVecEnv  # noqa: E402

register_env_kind("lbf", LBFVecEnv, LBFVecEnv.OPTIONS)
register_env_kind("rware", RWAREVecEnv, RWAREVecEnv.OPTIONS)
__all__ += ["LBFVecEnv", "RWAREVecEnv"]

from smaclite_dsr.envs.gymnasium_env import GymnasiumEnv  # noqa: E402

__all__ += ["GymnasiumEnv"]
