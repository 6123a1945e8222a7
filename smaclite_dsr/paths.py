"""Where the package's data files live: `smaclite_dsr/data/scenarios` and `data/trainers`. In a source
checkout these are links to the top-level `scenarios/` and `trainers/` folders; a wheel holds the files
themselves (pyproject.toml's package-data). A trainer is found by name here (light: the CLI checks a
name before it loads torch); a scenario by `scenario.loader.scenario_path`."""
from __future__ import annotations

from pathlib import Path

from smaclite_dsr.validate import ConfigError

_PACKAGE = Path(__file__).resolve().parent


def data_dir(name: str) -> Path:
    installed = _PACKAGE / "data" / name
    if installed.is_dir():
        return installed
    checkout = _PACKAGE.parent / name  # a checkout whose links were not made (git's core.symlinks=false)
    if checkout.is_dir() and (_PACKAGE.parent / "pyproject.toml").is_file():
        return checkout
    raise FileNotFoundError(f"cannot find the package's {name}/ folder (looked in {installed} and {checkout})")


def scenario_dir() -> Path:
    return data_dir("scenarios")


def trainer_dir() -> Path:
    return data_dir("trainers")


def known_trainers() -> list[str]:
    return sorted(p.stem for p in trainer_dir().glob("*.yaml"))


def trainer_path(name_or_path: str | Path) -> Path:
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml"):
        if not p.is_file():
            raise ConfigError(f"{p}: no such trainer file")
        return p
    path = trainer_dir() / f"{name_or_path}.yaml"
    if not path.is_file():
        raise ConfigError(f"unknown trainer {str(name_or_path)!r}; known trainers: {', '.join(known_trainers())} "
                          "(or give the path of a YAML file)")
    return path
