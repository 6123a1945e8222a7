"""Whether the combat envs' numba kernels are in numba's on-disk cache. A first run compiles them (tens
of seconds on a laptop core) and every later process loads them in a fraction of a second, so a
command can say it is compiling instead of sitting silent."""
from __future__ import annotations

import importlib
import os

ENTRY_KERNELS = (
    ("smaclite_dsr.sim.combat", "tick"),
    ("smaclite_dsr.sim.enemy_ai", "choose_orders"),
    ("smaclite_dsr.sim.world", "reset_units"),
    ("smaclite_dsr.envs.combat_features", "compute_obs"),
    ("smaclite_dsr.envs.combat_rules", "issue_orders"),
)
"""Kernels a combat step calls from Python (the helpers they inline are compiled with them)."""


def kernels_cached() -> bool:
    """True when numba's cache holds every entry kernel (False when unsure: the caller then says it
    may be compiling, which costs nothing when it is not)."""
    for module, name in ENTRY_KERNELS:
        dispatcher = getattr(importlib.import_module(module), name)
        try:
            index = dispatcher._cache._cache_file._index_path  # numba's cache index file for the function
        except AttributeError:
            return False
        if not os.path.exists(index):
            return False
    return True


def warm_up() -> None:
    """Compile (or load) every kernel a combat or dynamic-team run uses, by stepping one small env of
    each with valid actions: done once before a pool of runs starts, so the workers load the cache
    instead of each compiling the same kernels at once."""
    import numpy as np

    from smaclite_dsr.envs.factory import make_vec_env

    for name in ("3m", "dt-sz"):
        env = make_vec_env(name, 1, seed=0)
        env.reset()
        env.get_entities()
        env.get_obs_mask()
        for _ in range(3):
            env.step(env.get_avail_actions().argmax(-1))
        env.close()


KINDS = ("combat", "dynamic_team")
"""Scenario kinds whose envs run the kernels."""


def compile_with_notice(stream) -> None:
    """On a cold cache: say so on `stream`, compile every kernel, and say how long it took."""
    import time

    if kernels_cached():
        return
    t0 = time.perf_counter()
    print("compiling the simulator's numba kernels (first run only: about 10 s of one core; cached for every "
          "later run) ...", file=stream, flush=True)
    warm_up()
    print(f"kernels compiled in {time.perf_counter() - t0:.0f} s", file=stream, flush=True)
