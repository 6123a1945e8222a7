"""One writer per run folder: `<run>/run.lock` names the process that writes it (pid, host, start time,
command). A second writer (the same command again, `--resume` or `--overwrite` while the first runs)
is refused with the holder named; a lock left by a process that no longer exists on this host (a
SIGKILL, a crash, a reboot) is stale and is taken over with a message.

The lock file is written complete before it appears (a hard link of a finished temporary file), so
two processes starting together cannot both take it, and nobody reads a half-written one. Looking at
a lock and taking it over when stale happen under an exclusive `flock` of the run folder itself, so
two processes finding the same stale lock cannot both take it over (one would otherwise remove the
lock the other had just written); the kernel drops that guard if its holder dies.
"""
from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import socket
import sys
import time
from pathlib import Path
from typing import Any

from smaclite_dsr.train import files

LOCK_FILE = "run.lock"


class RunLockedError(ValueError):
    """The run folder is being written by another live process."""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else
        return True
    return True


def read_holder(run_dir: str | Path) -> dict[str, Any] | None:
    """The lock's record, or None when the folder is not locked (an unreadable lock reads as {})."""
    path = Path(run_dir) / LOCK_FILE
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        return None
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _describe(holder: dict[str, Any]) -> str:
    started = holder.get("started")
    when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(started)) if isinstance(started, (int, float)) else "?"
    return f"pid {holder.get('pid', '?')} on {holder.get('host', '?')} since {when} ({holder.get('command', '?')})"


def holder_is_live(holder: dict[str, Any]) -> bool:
    """Whether the process named by a lock record may still run (another host's cannot be checked)."""
    pid = holder.get("pid")
    if not isinstance(pid, int) or isinstance(pid, bool):
        return False
    if holder.get("host") != socket.gethostname():
        return True
    return _alive(pid)


def check_free(run_dir: str | Path) -> None:
    """Raise `RunLockedError` naming the holder if a live process writes `run_dir`."""
    holder = read_holder(run_dir)
    if holder and holder_is_live(holder):
        path = Path(run_dir) / LOCK_FILE
        raise RunLockedError(f"{run_dir} is being written by {_describe(holder)}: wait for it to finish or stop "
                             f"it (if that process is gone, delete {path})")


@contextlib.contextmanager
def _guard(run_dir: Path):
    """An exclusive flock of the run folder for the time a lock is looked at and taken (see the module
    docstring). A filesystem without flock (some network ones) goes unguarded: the lock then stays
    exclusive for fresh runs, but two simultaneous takeovers of one stale lock could both succeed."""
    fd = os.open(run_dir, os.O_RDONLY)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
        except OSError as exc:
            if exc.errno not in (errno.ENOLCK, errno.EOPNOTSUPP, errno.EINVAL, errno.EBADF):
                raise
        yield
    finally:
        os.close(fd)  # closing the descriptor drops the flock


class RunLock:
    """Held by the process that writes a run folder, from `acquire()` to `release()`."""

    def __init__(self, run_dir: str | Path, stream=None):
        self.run_dir = Path(run_dir)
        self.path = self.run_dir / LOCK_FILE
        self.stream = stream
        self.held = False

    def acquire(self) -> RunLock:
        files.make_dirs(self.run_dir)
        record = {"pid": os.getpid(), "host": socket.gethostname(), "started": time.time(),
                  "command": " ".join(sys.argv)}
        tmp = self.path.with_name(f"{LOCK_FILE}.{os.getpid()}.tmp")
        try:
            with files.writing(self.path):
                tmp.write_text(json.dumps(record) + "\n")
            with files.writing(self.path), _guard(self.run_dir):
                try:
                    os.link(tmp, self.path)  # fails if the lock exists: exclusive, and complete when seen
                except FileExistsError:
                    check_free(self.run_dir)
                    holder = read_holder(self.run_dir)
                    if holder is not None:
                        what = _describe(holder) if holder else "an unreadable lock"
                        print(f"{self.path}: taking over the stale lock of {what}: that process no longer runs",
                              file=self.stream or sys.stderr, flush=True)
                    os.replace(tmp, self.path)  # no one else looks at the lock meanwhile (the guard)
            self.held = True
            return self
        finally:
            with contextlib.suppress(OSError):  # a read-only disk: there is no temporary file either
                tmp.unlink(missing_ok=True)

    def release(self) -> None:
        if self.held:
            holder = read_holder(self.run_dir)
            if holder and holder.get("pid") == os.getpid() and holder.get("host") == socket.gethostname():
                # a lock left by a disk that refuses this is stale once this process ends: taken over
                with contextlib.suppress(OSError):
                    self.path.unlink(missing_ok=True)
            self.held = False
