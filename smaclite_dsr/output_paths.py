"""Every path a command writes, resolved and checked here before anything is written: a folder of runs
(`--out`, `--results`, a report's folder), a file (`--gif`, a replay) and the names joined under them
(a scenario's, a trainer's, a method's, a variant's, an experiment's). A refusal is a ValueError that names
the argument, the value (escaped, so a terminal escape is shown, not played) and what is allowed.

What is refused: an empty path; a name that is not one plain folder name (a separator, '.' or '..', a
leading '.', a control character, over the filesystem's NAME_MAX bytes); a path through a file, or over
PATH_MAX; a place that cannot be written (a read-only filesystem, one with no storage such as /proc or
/sys, a folder without write permission). `under(root, *names)` joins checked names, so a run's folder
stays under the folder it was given. Light (no torch): the command line checks its outputs first.
"""
from __future__ import annotations

import os
import unicodedata
from pathlib import Path

MAX_SHOWN = 60
"""Characters of a refused value that an error line shows (the rest elided)."""


def shown(value: str | Path) -> str:
    """`value` as an error line shows it: quoted, control characters escaped, at most MAX_SHOWN characters."""
    text = str(value)
    cut = text if len(text) <= MAX_SHOWN else f"{text[:MAX_SHOWN - 9]}...{text[-6:]}"
    return repr(cut)


def printable(path: str | Path) -> str:
    """A path as an error line shows it: as given where every character prints, else escaped (quoted)."""
    text = str(path)
    return text if text.isprintable() else repr(text)


def _control(text: str) -> str | None:
    """The first control or format character of `text` (a NUL, an escape, a newline, a bidi override), or None."""
    return next((c for c in text if unicodedata.category(c) in ("Cc", "Cf", "Zl", "Zp")), None)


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


def name_problem(name: str) -> str | None:
    """What is wrong with `name` as one folder or file name made under a folder of outputs, or None."""
    if not name.strip():
        return "an empty name"
    if "/" in name or (os.sep != "/" and os.sep in name):
        return "a name with '/' (a path, not one folder name)"
    if (c := _control(name)) is not None:
        return f"a name with the control character {c!r}"
    if name.startswith("."):
        return "a name starting with '.' ('..' would leave the folder of outputs; '.x' is hidden)"
    if (size := len(os.fsencode(name))) > 255:
        return f"a name of {size:,} bytes, over the usual filesystem limit of 255 (NAME_MAX)"
    return None


def check_name(name: str, what: str) -> str:
    """`name` if it is one plain folder name (`name_problem`), else a ValueError naming `what`."""
    if (problem := name_problem(name)) is not None:
        raise ValueError(f"{what} {shown(name)}: {problem}")
    return name


def under(root: str | Path, *names: str, what: str = "a name") -> Path:
    """root/name1/name2/...: each name checked (`check_name`), so the result is inside `root`."""
    path = Path(root)
    for name in names:
        path = path / check_name(str(name), what)
    return path


def _unwritable(base: Path) -> str | None:
    """Why nothing can be made in the existing folder `base`, or None."""
    try:
        st = os.statvfs(base)
    except OSError as exc:
        return f"cannot read its filesystem ({exc.strerror})"
    if st.f_flag & os.ST_RDONLY:
        return "a read-only filesystem"
    if st.f_blocks == 0:
        return "a filesystem with no storage (such as /proc or /sys), where no file can be made"
    if not os.access(base, os.W_OK | os.X_OK):
        return "no permission to write there"
    return None


def check_new_path(path: str | Path, what: str = "path", folder: bool = False) -> Path:
    """`path` if it can be made and written, else a ValueError naming `what`: an empty path, a control
    character, a path through a regular file (or, with `folder`, itself a file; without, itself a folder), a
    component over the filesystem's NAME_MAX bytes, the whole over PATH_MAX, or a place that cannot be written."""
    if not str(path).strip():
        raise ValueError(f"{what} {shown(path)}: an empty path (give a folder, e.g. runs)" if folder else
                         f"{what} {shown(path)}: an empty path")
    if (c := _control(str(path))) is not None:
        raise ValueError(f"{what} {shown(path)}: a path with the control character {c!r}")
    path = Path(path)
    base = _existing_ancestor(path.absolute())
    if base == path.absolute():
        if folder and not base.is_dir():
            raise ValueError(f"{what} {printable(path)}: a file, not a folder")
        if not folder and base.is_dir():
            raise ValueError(f"{what} {printable(path)}: a folder, not a file")
    elif not base.is_dir():
        raise ValueError(f"{what} {printable(path)}: {printable(base)} is a file, not a folder")
    name_max = _limit(base, "PC_NAME_MAX", 255)
    for part in path.parts:
        size = len(os.fsencode(part))
        if size > name_max:
            shown_part = part if len(part) <= 40 else f"{part[:30]}...{part[-6:]}"
            raise ValueError(f"{what} {shown_part!r}: a file or folder name of {size:,} bytes, over this filesystem's "
                             f"limit of {name_max} (NAME_MAX)")
    path_max = _limit(base, "PC_PATH_MAX", 4096)
    size = len(os.fsencode(str(path.absolute())))
    if size >= path_max:
        raise ValueError(f"{what}: a path of {size:,} bytes, over this filesystem's limit of {path_max} (PATH_MAX)")
    where = base if base.is_dir() else base.parent
    if (why := _unwritable(where)) is not None:
        raise ValueError(f"{what} {printable(path)}: cannot be written ({printable(where)}: {why})")
    return path


def check_replay_path(path: str | Path, what: str = "--out") -> None:
    """Fail before an episode is played: the path must be a .gif, or an .mp4 with imageio-ffmpeg installed."""
    suffix = Path(path).suffix.lower()
    if not str(path).strip():
        raise ValueError(f"{what} {shown(path)}: an empty path (a replay is a .gif or an .mp4 file)")
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"{printable(path)}: a replay is a .gif or an .mp4 file, got suffix {suffix or '(none)'!r}")
    check_new_path(path, what)
    if suffix == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise RuntimeError(f"writing {printable(path)} needs imageio-ffmpeg: pip install -e '.[video]' (the "
                               "checkout's extra) (or write a .gif)") from None
