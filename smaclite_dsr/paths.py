"""Where the package's data files live: `scenarios/` and `trainers/` at the top of a source checkout,
or inside the installed package (`smaclite_dsr/data/...`) for a wheel install."""
from __future__ import annotations

from pathlib import Path

_ROOT = Path(__file__).resolve().parent.parent


def data_dir(name: str) -> Path:
    checkout = _ROOT / name
    if checkout.is_dir():
        return checkout
    installed = Path(__file__).resolve().parent / "data" / name
    if installed.is_dir():
        return installed
    raise FileNotFoundError(f"cannot find the package's {name}/ folder (looked in {checkout} and {installed})")


def scenario_dir() -> Path:
    return data_dir("scenarios")


def trainer_dir() -> Path:
    return data_dir("trainers")
