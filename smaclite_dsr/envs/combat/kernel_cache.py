"""Whether the combat envs' numba kernels are in numba's on-disk cache. A first run compiles them (10-16 s
of one core on this project's idle 2-core machine, 77 s seen on a loaded one) and every later process
loads them in a fraction of a second, so the first combat reset of a process says that it is compiling,
and each stage as it ends, instead of sitting silent."""
from __future__ import annotations

import importlib
import sys
import time

from smaclite_dsr.envs.factory import make_vec_env

ENTRY_KERNELS = (
    ("smaclite_dsr.sim.game_loop", "tick"),
    ("smaclite_dsr.sim.world", "reset_units"),
    ("smaclite_dsr.envs.combat.features", "compute_obs"),
    ("smaclite_dsr.envs.combat.rules", "issue_orders"),
)
"""Kernels a combat step calls from Python (the helpers they inline are compiled with them)."""

KINDS = ("combat", "dynamic_team")
"""Scenario kinds whose envs run the kernels."""

_checked = False
"""Whether this process has already checked the cache (and compiled, if it was cold)."""


def kernels_cached() -> bool:
    """True when numba's cache holds every entry kernel (False when unsure: the caller then says it
    may be compiling, which costs nothing when it is not)."""
    for module, name in ENTRY_KERNELS:
        dispatcher = getattr(importlib.import_module(module), name)
        try:  # numba's index of the function's cached machine code: empty when absent or stale
            if not dispatcher._cache._cache_file._load_index():
                return False
        except AttributeError:
            return False
    return True


STAGES = 4
"""What `warm_up` reports as it goes: a combat map's reset and observations, its step, then a
dynamic-team map's (its entity kernels) reset and step."""


def warm_up(done=None) -> None:
    """Compile (or load) every kernel a combat or dynamic-team run uses, by stepping one small env of
    each with valid actions: done once before a pool of runs starts, so the workers load the cache
    instead of each compiling the same kernels at once. `done(stage)` is called as each of the
    `STAGES` ends."""
    done = done or (lambda stage: None)
    for name in ("3m", "dt-sz"):
        env = make_vec_env(name, 1, seed=0)
        env.reset()
        env.get_entities()
        env.get_obs_mask()
        done(f"{name} reset and observations")
        for _ in range(3):
            env.step(env.get_avail_actions().argmax(-1))
        done(f"{name} step")
        env.close()


def compile_with_notice(stream=None) -> None:
    """Once per process (the first combat reset calls it; commands call it before their progress line):
    on a cold cache, say so on `stream` (default stderr), compile every kernel, and say how long it took."""
    global _checked
    if _checked:
        return
    _checked = True
    if kernels_cached():
        return
    stream = sys.stderr if stream is None else stream
    t0 = time.perf_counter()
    print("compiling the simulator's numba kernels (first run only: 10-20 s of one core on an idle machine, a "
          "minute or more on a busy one; cached for every later run) ...", file=stream, flush=True)
    ended = [0]

    def done(stage: str) -> None:
        ended[0] += 1
        print(f"  {ended[0]}/{STAGES} {stage}: {time.perf_counter() - t0:.0f} s", file=stream, flush=True)

    warm_up(done)
    print(f"kernels compiled in {time.perf_counter() - t0:.0f} s", file=stream, flush=True)
