"""Where the package's data files live: `smaclite_dsr/data/scenarios` and `data/trainers`. In a source
checkout these are links to the top-level `scenarios/` and `trainers/` folders; a wheel holds the files
themselves (pyproject.toml's package-data)."""
from __future__ import annotations

from pathlib import Path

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
