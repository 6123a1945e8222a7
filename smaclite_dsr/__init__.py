"""smaclite-dsr: Dynamic Sight Range selection for multi-agent RL, on a fast pymunk SMAC substitute,
Level-Based Foraging and the Multi-Robot Warehouse."""
from smaclite_dsr.envs import make_env, make_vec_env, parallel_env
from smaclite_dsr.scenario import known_scenarios, load_scenario

__version__ = "0.1.0"
__all__ = ["make_env", "make_vec_env", "parallel_env", "load_scenario", "known_scenarios", "__version__"]
