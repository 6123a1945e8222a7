"""Scenario files: load and validate YAML into typed records (no pymunk, no torch)."""
from smaclite_dsr.scenario.combat import CombatScenario, UnitGroup, parse_combat
from smaclite_dsr.scenario.loader import known_scenarios, load_scenario, register_kind, scenario_path

register_kind("combat", parse_combat)

__all__ = ["CombatScenario", "UnitGroup", "known_scenarios", "load_scenario", "register_kind", "scenario_path"]
