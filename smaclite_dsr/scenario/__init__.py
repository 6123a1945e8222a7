"""Scenario files: load and validate YAML into typed records (no pymunk, no torch)."""
from smaclite_dsr.scenario.combat_map import CombatScenario, UnitGroup, parse_combat
from smaclite_dsr.scenario.dynamic import DynamicTeamScenario, parse_dynamic
from smaclite_dsr.scenario.loader import known_scenarios, load_scenario, register_kind, scenario_label, scenario_path

register_kind("combat", parse_combat)
register_kind("dynamic_team", parse_dynamic)

__all__ = ["CombatScenario", "DynamicTeamScenario", "UnitGroup", "known_scenarios", "load_scenario", "register_kind",
           "scenario_label", "scenario_path"]

from smaclite_dsr.scenario.grid import LBFScenario, RWAREScenario, parse_lbf, parse_rware  # noqa: E402

register_kind("lbf", parse_lbf)
register_kind("rware", parse_rware)
__all__ += ["LBFScenario", "RWAREScenario"]
