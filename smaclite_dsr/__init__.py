"""smaclite-dsr: Dynamic Sight Range selection for multi-agent RL, on a fast pymunk SMAC substitute,
Level-Based Foraging and the Multi-Robot Warehouse.

`import smaclite_dsr` is light (scenarios, sight controllers and the gymnasium ids; no numba, torch,
lbforaging or rware), so that a command given a bad name answers at once: the environments' makers
below load their simulators at first use (PEP 562's module `__getattr__`).
"""
import importlib
import logging

# numba logs every compiler pass at DEBUG: under a root logger at DEBUG (EPyMARL's) the first kernel
# compile would write ~100,000 lines. Its loggers stay at WARNING unless a caller set numba's own level.
if logging.getLogger("numba").level == logging.NOTSET:
    logging.getLogger("numba").setLevel(logging.WARNING)

from smaclite_dsr.gymnasium_ids import register_envs, register_ids  # noqa: E402
from smaclite_dsr.scenario import known_scenarios, load_scenario  # noqa: E402

register_envs()  # gymnasium ids smaclite_dsr/<scenario>-v0 and smaclite_dsr/scenario-v0
register_ids()  # gymnasium ids that name a sight range or DSR: smaclite_dsr/8m_vs_9m-21s-v0, ...-dsr21-v0

_ON_FIRST_USE = dict.fromkeys(("make_env", "make_vec_env", "parallel_env"), "smaclite_dsr.envs")
"""name -> the module that defines it, imported when the name is first asked for."""

__version__ = "0.1.0"
__all__ = ["make_env", "make_vec_env", "parallel_env", "load_scenario", "known_scenarios", "__version__"]


def __getattr__(name: str):
    if name in _ON_FIRST_USE:
        value = getattr(importlib.import_module(_ON_FIRST_USE[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'smaclite_dsr' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_ON_FIRST_USE))
