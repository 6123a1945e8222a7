"""The command line's value types, for argparse's `type=`: each turns one string into a bounded value or
refuses it with what was expected, so that argparse answers `smaclite-train <cmd>: error: argument
--flag: ...` (exit 2) before anything heavy loads. Counts are bounded above as well as below (a count of
10^100 episodes is a hang, not a request), numbers must be finite, output paths are checked where they
will be written (`output_paths`). Light: no torch, numba or env import.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Callable

from smaclite_dsr.output_paths import check_new_path, check_replay_path, shown

MAX_EPISODES = 1_000_000
"""The most test episodes one `eval` plays (about a day of a combat map at 10 ms an episode)."""
MAX_ENVS = 1024
"""The most envs stepped together by one command: beyond it, memory, not speed, grows."""
MAX_FPS = 240
"""The fastest replay: a GIF's frame time is kept in hundredths of a second, so beyond 100 players differ."""
MAX_SEED = 2 ** 64 - 1
"""torch's largest seed (`train.config.MAX_SEED`)."""


def integer(low: int, high: int, what: str = "an integer") -> Callable[[str], int]:
    """An integer in low..high ("an integer in 1..1,000,000, got '0'")."""
    def parse(text: str) -> int:
        try:
            value = int(text, 10)
        except (TypeError, ValueError):
            raise argparse.ArgumentTypeError(f"expected {what} in {low:,}..{high:,}, got {shown(text)}") from None
        if not low <= value <= high:
            shown_value = f"{value:,}" if len(str(value)) <= 30 else f"a number of {len(str(abs(value)))} digits"
            raise argparse.ArgumentTypeError(f"expected {what} in {low:,}..{high:,}, got {shown_value}")
        return value
    parse.__name__ = "integer"
    return parse


def number(low: float | None = None, high: float | None = None, *, low_open: bool = False,
           what: str = "a finite number") -> Callable[[str], float]:
    """A finite float in [low, high] (or (low, high] with `low_open`); nan and inf are refused."""
    span = (f" in {'(' if low_open else '['}{low:g}, {high:g}]" if low is not None and high is not None else
            f" {'>' if low_open else '>='} {low:g}" if low is not None else f" <= {high:g}" if high is not None else "")

    def parse(text: str) -> float:
        try:
            value = float(text)
        except (TypeError, ValueError):
            value = math.nan
        ok = math.isfinite(value) and (low is None or (value > low if low_open else value >= low)) and \
            (high is None or value <= high)
        if not ok:
            raise argparse.ArgumentTypeError(f"expected {what}{span}, got {shown(text)}")
        return value
    parse.__name__ = "number"
    return parse


def _checked(check: Callable[[str], object]) -> Callable[[str], str]:
    def parse(text: str) -> str:
        try:
            check(text)
        except (ValueError, RuntimeError) as exc:
            raise argparse.ArgumentTypeError(str(exc).strip()) from None
        return text
    parse.__name__ = "path"
    return parse


output_folder = _checked(lambda text: check_new_path(text, "", folder=True))
"""A folder a command will write in (it may not exist yet): `output_paths.check_new_path`."""
replay_file = _checked(lambda text: check_replay_path(text, ""))
"""A .gif (or .mp4 with the video extra) to write."""


def check_cuda() -> None:
    """Refuse `cuda` where the machine shows no GPU device (an NVIDIA /dev/nvidia<k>, or ROCm's /dev/kfd), before
    torch loads; torch's own `cuda.is_available()` is asked again once it has (`train.loop`, `train.policy`)."""
    dev = Path("/dev")
    if dev.is_dir() and not any(dev.glob("nvidia[0-9]*")) and not (dev / "kfd").exists():
        raise argparse.ArgumentTypeError("cuda: this machine shows no GPU (no /dev/nvidia<k> nor /dev/kfd); use cpu")


def device(text: str) -> str:
    """cpu, or cuda where the machine has a GPU (`check_cuda`)."""
    if text not in ("cpu", "cuda"):
        raise argparse.ArgumentTypeError(f"expected cpu or cuda, got {shown(text)}")
    if text == "cuda":
        check_cuda()
    return text


COUNT = integer(1, 10 ** 12, "a positive integer")
SEED = integer(0, MAX_SEED, "a seed")
EPISODES = integer(1, MAX_EPISODES, "a number of episodes")
ENVS = integer(1, MAX_ENVS, "a number of envs")
FPS = integer(1, MAX_FPS, "frames per second")
SIGHT = number(0.0, 1e6, low_open=True, what="a sight range")
"""A sight range: positive and finite (the env refuses one beyond what it can serve, once it is built)."""
