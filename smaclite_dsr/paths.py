"""Where the package's data files live: `smaclite_dsr/data/scenarios` and `data/trainers`. In a source
checkout these are links to the top-level `scenarios/` and `trainers/` folders; a wheel holds the files
themselves (pyproject.toml's package-data). A trainer is found by name here (light: the CLI checks a
name before it loads torch); a scenario by `scenario.loader.scenario_path`. The paths a command writes:
`output_paths`."""
from __future__ import annotations

import os
from pathlib import Path

from smaclite_dsr.validate import ConfigError, file_kind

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


def is_path(name_or_path: str | Path) -> bool:
    """The one rule that tells a file's path from a name among the package's own files: a path has a
    folder separator or a YAML suffix (`./my-map`, `maps/3m.yaml`); anything else is a name, looked up
    only among the package's files, whatever the working folder holds (a folder `3m` there changes nothing)."""
    text = str(name_or_path)
    return isinstance(name_or_path, Path) or "/" in text or os.sep in text or text.endswith((".yaml", ".yml"))


def _shown(text: str | Path, quote: bool = False) -> str:
    """A name or path as an error shows it: as typed where printable, else escaped (a terminal escape is shown,
    not played), at most 300 characters."""
    text = str(text)
    cut = text if len(text) <= 300 else text[:294] + "..."
    return repr(cut) if quote or not cut.isprintable() else cut


def data_file(kind: str, name_or_path: str | Path, folder: Path, known: list[str]) -> Path:
    """The file of a `kind` ("scenario", "trainer") given by name (one of `known`, a file of `folder`) or
    by path (which must be a regular file); a ConfigError says what is wrong and lists the known names."""
    if is_path(name_or_path):
        p = Path(name_or_path)
        if (what := file_kind(p)) is not None:
            raise ConfigError(f"{_shown(p)}: {what}, not a {kind} file (a YAML file)")
        if not p.is_file():
            raise ConfigError(f"{_shown(p)}: no such {kind} file")
        return p
    name = str(name_or_path)
    if name not in known:
        raise ConfigError(f"unknown {kind} {_shown(name, quote=True)}; known {kind}s: {', '.join(known)} (or the path "
                          f"of a YAML file of your own, e.g. ./my-{kind}.yaml)")
    return folder / f"{name}.yaml"


def trainer_path(name_or_path: str | Path) -> Path:
    return data_file("trainer", name_or_path, trainer_dir(), known_trainers())
