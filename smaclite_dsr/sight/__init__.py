"""Sight-range controllers: `Fixed`, `SlidingWindowUCB` (DSR, the default), `Schedule`, the other
bandits (`DiscountedUCB`, `SlidingWindowThompson`, `EXP3`, `SuccessiveHalving`), the controllers for
returns that rise with training (`LearningProgress`, `RisingUCB`), per-type DSR
(`FactoredSWUCB`, `JointSWUCB`) and the sensing cost (`CostAware`); no torch, no env internals.

Each is asked `select(t_env) -> d` at an episode start, told `update(d, episode_return)` at its end,
and gives `best() -> d` for evaluation; `state_dict()` / `load_state_dict()` for checkpoints. A
per-type controller's d is a tuple, one range per group (`groups`). `registry` names the bandits of
DSR and their settings, `grammar` parses and formats every spelling of a sight specification, and
`base.check_ranges` is the one check of a set of ranges.
"""
from smaclite_dsr.sight.base import ReturnWindow, SightController, check_ranges
from smaclite_dsr.sight.cost import CostAware, SensingCost
from smaclite_dsr.sight.ducb import DiscountedUCB
from smaclite_dsr.sight.exp3 import EXP3
from smaclite_dsr.sight.factored import FactoredSWUCB
from smaclite_dsr.sight.fixed import Fixed
from smaclite_dsr.sight.grammar import (
           SightRequest,
           format_ranges,
           format_sight,
           parse_per_type,
           parse_ranges,
           parse_sight,
)
from smaclite_dsr.sight.groups import AgentGroups
from smaclite_dsr.sight.halving import SuccessiveHalving
from smaclite_dsr.sight.joint import JointSWUCB
from smaclite_dsr.sight.progress import LearningProgress
from smaclite_dsr.sight.registry import CONTROLLERS
from smaclite_dsr.sight.rising import RisingUCB
from smaclite_dsr.sight.schedule import Schedule
from smaclite_dsr.sight.spec import SightSpec, build_controller, paper_set, spec_from_cli
from smaclite_dsr.sight.swucb import SlidingWindowUCB
from smaclite_dsr.sight.thompson import SlidingWindowThompson

__all__ = ["AgentGroups", "CONTROLLERS", "CostAware", "DiscountedUCB", "EXP3", "FactoredSWUCB", "Fixed",
           "JointSWUCB", "LearningProgress", "ReturnWindow", "RisingUCB", "Schedule", "SensingCost", "SightController",
           "SightRequest", "SightSpec", "SlidingWindowThompson", "SlidingWindowUCB", "SuccessiveHalving",
           "build_controller", "check_ranges", "format_ranges", "format_sight", "paper_set", "parse_per_type",
           "parse_ranges", "parse_sight", "spec_from_cli"]
