"""Writing a run's files so that a failing disk (full, read-only, or a path through a regular file)
loses nothing and is reported in one line.

Every file a run writes goes through here. `write_atomic` (checkpoints with their checksums,
config.yaml, a record file cut back on resume) writes temporary files, flushes them to disk, and only
then renames them over their targets, removing the temporary files if anything fails: a target is
either the old file or the new one, never a part. `append_line` adds one line to a record file
(metrics.jsonl, sight.jsonl); a line torn by a full disk is dropped when the run resumes. `writing`
wraps any other write (a folder made, TensorBoard's event file). Each failure is raised as a
`RunWriteError` naming the path and the cause.
"""
from __future__ import annotations

import contextlib
import errno
import os
from pathlib import Path
from typing import Iterator, Sequence


class RunWriteError(OSError):
    """A file or folder of a run could not be written; `str()` is one line naming the path and the
    cause (and, for a path through a regular file, that file)."""

    def __init__(self, path: str | Path, cause: OSError):
        super().__init__(cause.errno, cause.strerror or str(cause), str(path))

    def __str__(self) -> str:
        text = f"cannot write {self.filename}: {self.strerror}"
        if self.errno == errno.ENOTDIR:
            blocker = next((p for p in Path(self.filename).parents if p.exists() and not p.is_dir()), None)
            if blocker is not None:
                text += f" ({blocker} is a file, not a folder)"
        return text


@contextlib.contextmanager
def writing(path: str | Path) -> Iterator[None]:
    """Raise an OSError of the block as a `RunWriteError` naming `path`."""
    try:
        yield
    except RunWriteError:
        raise
    except OSError as exc:
        raise RunWriteError(path, exc) from None


def make_dirs(path: str | Path) -> Path:
    path = Path(path)
    with writing(path):
        path.mkdir(parents=True, exist_ok=True)
    return path


def _tmp(path: Path) -> Path:
    return path.with_name(path.name + ".tmp")


def write_atomic(targets: Sequence[tuple[Path, bytes]]) -> None:
    """Write each (path, data) to `<path>.tmp`, flushed to disk, then rename them in order over their
    paths. If a write fails, every temporary file is removed and no path was touched (a rename, which
    needs no space, failing after others leaves those done)."""
    current = None
    try:
        for path, data in targets:
            current = path
            with open(_tmp(path), "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
        for path, _ in targets:
            current = path
            os.replace(_tmp(path), path)
    except OSError as exc:
        for path, _ in targets:
            with contextlib.suppress(OSError):  # a read-only disk may refuse even this
                _tmp(path).unlink(missing_ok=True)
        raise RunWriteError(current, exc) from None


def append_line(path: Path, line: str) -> None:
    with writing(path), path.open("a") as fh:
        fh.write(line + "\n")


def remove(path: Path) -> None:
    with writing(path):
        path.unlink(missing_ok=True)


def first_missing(path: str | Path) -> Path | None:
    """The outermost folder of `path` that does not exist yet (what making it would create first), or
    None when it exists."""
    path = Path(path)
    missing = None
    for p in (path, *path.parents):
        if p.exists():
            break
        missing = p
    return missing


def remove_empty_folders(path: str | Path, top: Path | None) -> None:
    """Remove `path` and its parents up to `top` while they are empty: what a start that failed before
    writing anything made (a folder that holds anything is left as it is)."""
    if top is None:
        return
    path = Path(path)
    for p in (path, *path.parents):
        try:
            p.rmdir()
        except OSError:  # not empty, already gone, or a disk that refuses: leave it and what is above
            return
        if p == top:
            return
