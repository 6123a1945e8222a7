"""Sight-range controllers: `Fixed`, `SlidingWindowUCB` (DSR) and `Schedule`; no torch, no env internals.

Each is asked `select(t_env) -> d` at an episode start, told `update(d, episode_return)` at its end,
and gives `best() -> d` for evaluation; `state_dict()` / `load_state_dict()` for checkpoints.
"""
from smaclite_dsr.sight.base import ReturnWindow, SightController
from smaclite_dsr.sight.fixed import Fixed
from smaclite_dsr.sight.schedule import Schedule
from smaclite_dsr.sight.spec import SightSpec, build_controller, check_servable, parse_ranges, spec_from_cli
from smaclite_dsr.sight.swucb import SlidingWindowUCB

__all__ = ["Fixed", "ReturnWindow", "Schedule", "SightController", "SightSpec", "SlidingWindowUCB",
           "build_controller", "check_servable", "parse_ranges", "spec_from_cli"]
