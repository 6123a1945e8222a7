"""smaclite-dsr: Dynamic Sight Range selection for multi-agent RL, on a fast pymunk SMAC substitute,
Level-Based Foraging and the Multi-Robot Warehouse."""
import logging

# numba logs every compiler pass at DEBUG: under a root logger at DEBUG (EPyMARL's) the first kernel
# compile would write ~100,000 lines. Its loggers stay at WARNING unless a caller set numba's own level.
if logging.getLogger("numba").level == logging.NOTSET:
    logging.getLogger("numba").setLevel(logging.WARNING)

from smaclite_dsr.envs import make_env, make_vec_env, parallel_env  # noqa: E402
from smaclite_dsr.gymnasium_ids import register_ids  # noqa: E402
from smaclite_dsr.scenario import known_scenarios, load_scenario  # noqa: E402

register_ids()  # gymnasium ids that name a sight range or DSR: smaclite_dsr/8m_vs_9m-21s-v0, ...-dsr21-v0

__version__ = "0.1.0"
__all__ = ["make_env", "make_vec_env", "parallel_env", "load_scenario", "known_scenarios", "__version__"]
