"""`load_scenario(name_or_path, **overrides)`: any scenario file, by name (a file in `scenarios/`) or
by path, validated into its typed record. The file's `kind` picks the parser (`combat` by default)."""
from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

from smaclite_dsr.paths import data_file, is_path, scenario_dir
from smaclite_dsr.validate import ConfigError, apply_overrides, load_yaml

PARSERS: dict[str, Callable[[dict, str], Any]] = {}
"""kind -> parser(data, source); each kind's module registers itself here."""


def register_kind(kind: str, parser: Callable[[dict, str], Any]) -> None:
    PARSERS[kind] = parser


def known_scenarios() -> list[str]:
    return sorted(p.stem for p in scenario_dir().glob("*.yaml") if p.stem != "units")


def scenario_path(name_or_path: str | Path) -> Path:
    """The file of a scenario name (one of `scenarios/`), or the path itself (`paths.is_path`)."""
    return data_file("scenario", name_or_path, scenario_dir(), known_scenarios())


def load_scenario(name_or_path: str | Path, **overrides: Any):
    """Load and validate a scenario; `overrides` replace top-level (or dotted) fields before validation."""
    path = scenario_path(name_or_path)
    data = load_yaml(path)
    kind = data.get("kind", "combat")
    if not isinstance(kind, str) or kind not in PARSERS:
        raise ConfigError(f"{path}: field 'kind': expected one of {sorted(PARSERS)}, got {kind!r}")
    source = str(path) if not overrides else f"{path} (with overrides {sorted(overrides)})"
    return apply_overrides(data, overrides, lambda d: PARSERS[kind](d, source))


def scenario_label(scenario: str | Path) -> str:
    """A scenario's name as run folders and reports show it: a YAML path's stem, or the name itself."""
    return Path(scenario).stem if is_path(scenario) else str(scenario)
