"""Where the package's data files live: `smaclite_dsr/data/scenarios` and `data/trainers`. In a source
checkout these are links to the top-level `scenarios/` and `trainers/` folders; a wheel holds the files
themselves (pyproject.toml's package-data). A trainer is found by name here (light: the CLI checks a
name before it loads torch); a scenario by `scenario.loader.scenario_path`."""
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


def trainer_path(name_or_path: str | Path) -> Path:
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml"):
        if (kind := file_kind(p)) is not None:
            raise ConfigError(f"{p}: {kind}, not a trainer file (a YAML file)")
        if not p.is_file():
            raise ConfigError(f"{p}: no such trainer file")
        return p
    path = trainer_dir() / f"{name_or_path}.yaml"
    if not path.is_file():
        raise ConfigError(f"unknown trainer {str(name_or_path)!r}; known trainers: {', '.join(known_trainers())} "
                          "(or give the path of a YAML file)")
    return path


# ----- paths a command will write ---------------------------------------------------------------------
def _existing_ancestor(path: Path) -> Path:
    """The nearest of `path` and its parents that exists (the filesystem a new path would be made on)."""
    for p in (path, *path.parents):
        try:
            if p.exists() or p.is_symlink():
                return p
        except OSError:  # a name too long to even look up: its parent decides
            continue
    return Path(".")


def _limit(folder: Path, name: str, default: int) -> int:
    try:
        return os.pathconf(folder if folder.is_dir() else folder.parent, name)
    except (OSError, ValueError):
        return default


def folder_name_problem(name: str) -> str | None:
    """What is wrong with `name` as one folder name (a run's variant), or None: it must be one path
    component that stays where it is put (no '/', not '.' or '..', no leading '.', no NUL)."""
    if not name.strip():
        return "an empty name"
    if "/" in name or (os.sep != "/" and os.sep in name):
        return "a name with '/' (a path, not one folder name)"
    if "\0" in name:
        return "a name with a NUL character"
    if name.startswith("."):
        return "a name starting with '.' ('..' would leave the folder of runs; '.x' is hidden)"
    return None


def check_new_path(path: str | Path, what: str = "path", folder: bool = False) -> Path:
    """Refuse, before anything is written, a path that cannot be made: one through a regular file (or,
    with `folder`, itself one; without, itself a folder), a component longer than the filesystem's
    NAME_MAX bytes, or the whole over PATH_MAX. `what` names the argument in the error (ValueError)."""
    path = Path(path)
    base = _existing_ancestor(path.absolute())
    if base == path.absolute():
        if folder and not base.is_dir():
            raise ValueError(f"{what} {path}: a file, not a folder")
        if not folder and base.is_dir():
            raise ValueError(f"{what} {path}: a folder, not a file")
    elif not base.is_dir():
        raise ValueError(f"{what} {path}: {base} is a file, not a folder")
    name_max = _limit(base, "PC_NAME_MAX", 255)
    for part in path.parts:
        size = len(os.fsencode(part))
        if size > name_max:
            shown = part if len(part) <= 40 else f"{part[:30]}...{part[-6:]}"
            raise ValueError(f"{what} {shown!r}: a file or folder name of {size:,} bytes, over this filesystem's "
                             f"limit of {name_max} (NAME_MAX)")
    path_max = _limit(base, "PC_PATH_MAX", 4096)
    size = len(os.fsencode(str(path.absolute())))
    if size >= path_max:
        raise ValueError(f"{what}: a path of {size:,} bytes, over this filesystem's limit of {path_max} (PATH_MAX)")
    return path


def check_replay_path(path: str | Path) -> None:
    """Fail before an episode is played: the path must be a .gif, or an .mp4 with imageio-ffmpeg installed."""
    suffix = Path(path).suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"{path}: a replay is a .gif or an .mp4 file, got suffix {suffix or '(none)'!r}")
    check_new_path(path, "--out")
    if suffix == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise RuntimeError(f"writing {path} needs imageio-ffmpeg: pip install -e '.[video]' (the checkout's extra) "
                               "(or write a .gif)") from None
