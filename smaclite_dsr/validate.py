"""Validation of YAML data into typed values, with errors that name the file, the field and what was expected.

Every YAML file of the package (scenarios, unit tables, trainers, experiments) is read through
`Fields`, so a mistake always reads the same way:

    scenarios/my_map.yaml: field 'allies[0].count': expected a positive integer, got -2
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Callable, Iterable

import yaml


class ConfigError(ValueError):
    """A YAML file (or an override of one) is malformed; the message says where and why."""


_REQUIRED = object()


def load_yaml(path: str | Path) -> dict:
    """Read a YAML mapping, turning parse errors into `ConfigError`s that name the file."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read file ({exc.strerror})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping of fields at the top level, got {type(data).__name__}")
    return data


def describe(value: Any) -> str:
    text = repr(value)
    if isinstance(value, (dict, list)):
        return text if len(text) <= 80 else f"a {type(value).__name__} of {len(value)} items"
    return f"{text} ({type(value).__name__})"


class Fields:
    """A cursor over one YAML mapping: typed reads, then `done()` rejects the keys nobody read."""

    def __init__(self, data: Any, source: str, path: str = ""):
        self.source = source
        self.path = path
        if not isinstance(data, dict):
            self.fail("", "a mapping of fields", data)
        self.data = data
        self._read: set[str] = set()

    def where(self, name: str) -> str:
        if not name:
            return self.path
        return f"{self.path}.{name}" if self.path else name

    def fail(self, name: str, expected: str, got: Any = _REQUIRED) -> None:
        field = self.where(name)
        head = f"{self.source}: field '{field}'" if field else f"{self.source}"
        if got is _REQUIRED:
            raise ConfigError(f"{head}: {expected}")
        raise ConfigError(f"{head}: expected {expected}, got {describe(got)}")

    def has(self, name: str) -> bool:
        return name in self.data

    def raw(self, name: str, default: Any = _REQUIRED) -> Any:
        self._read.add(name)
        if name not in self.data:
            if default is _REQUIRED:
                self.fail(name, "missing required field")
            return default
        return self.data[name]

    def sub(self, name: str, default: Any = _REQUIRED) -> "Fields":
        value = self.raw(name, default)
        return Fields(value, self.source, self.where(name))

    def items(self, name: str, default: Any = _REQUIRED) -> list["Fields"]:
        value = self.raw(name, default)
        if not isinstance(value, list):
            self.fail(name, "a list", value)
        return [Fields(v, self.source, f"{self.where(name)}[{i}]") for i, v in enumerate(value)]

    def str(self, name: str, default: Any = _REQUIRED, choices: Iterable[str] | None = None) -> str:
        value = self.raw(name, default)
        if not isinstance(value, str):
            self.fail(name, "a string", value)
        if choices is not None and value not in choices:
            self.fail(name, f"one of {sorted(choices)}", value)
        return value

    def bool(self, name: str, default: Any = _REQUIRED) -> bool:
        value = self.raw(name, default)
        if not isinstance(value, bool):
            self.fail(name, "true or false", value)
        return value

    def int(self, name: str, default: Any = _REQUIRED, min: int | None = None) -> int:
        value = self.raw(name, default)
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(name, "an integer", value)
        if min is not None and value < min:
            self.fail(name, f"an integer >= {min}" if min != 1 else "a positive integer", value)
        return value

    def float(self, name: str, default: Any = _REQUIRED, min: float | None = None, positive: bool = False) -> float:
        value = self.raw(name, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.fail(name, "a number", value)
        if positive and value <= 0:
            self.fail(name, "a positive number", value)
        if min is not None and value < min:
            self.fail(name, f"a number >= {min}", value)
        return float(value)

    def vec(self, name: str, n: int, default: Any = _REQUIRED) -> tuple[float, ...]:
        value = self.raw(name, default)
        ok = isinstance(value, (list, tuple)) and len(value) == n and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value)
        if not ok:
            self.fail(name, f"a list of {n} numbers", value)
        return tuple(float(v) for v in value)

    def str_list(self, name: str, default: Any = _REQUIRED) -> tuple[str, ...]:
        value = self.raw(name, default)
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            self.fail(name, "a list of strings", value)
        return tuple(value)

    def check(self, ok: bool, name: str, expected: str, got: Any = _REQUIRED) -> None:
        if not ok:
            self.fail(name, expected, got)

    def done(self) -> None:
        unknown = sorted(set(self.data) - self._read, key=str)
        if unknown:
            known = ", ".join(sorted(self._read))
            self.fail(str(unknown[0]), f"unknown field (known fields here: {known})")


def apply_overrides(data: dict, overrides: dict[str, Any], parse: Callable[[dict], Any]) -> Any:
    """Apply `key=value` overrides (dotted keys reach into nested mappings) to raw data, then parse it."""
    data = _deepcopy(data)
    for key, value in overrides.items():
        node = data
        parts = key.split(".")
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = value
    return parse(data)


def _deepcopy(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _deepcopy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_deepcopy(v) for v in value]
    return value
