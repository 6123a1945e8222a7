"""What a run counts (env steps, episodes, updates, the steps of its next test, log and checkpoint) and
what it has seen since its last log line; both go into its checkpoints, so a resumed run counts and
logs as an uninterrupted one."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


def stat_label(key: Any) -> str:
    """A controller statistic's key as text: a range (9 -> '9') or a per-type key as it is."""
    return key if isinstance(key, str) else f"{key:g}"


def range_counts(ranges) -> dict[str, int]:
    """{'2': 14, '4': 3}: how many episodes played each range, keyed by the range as text."""
    values, counts = np.unique(np.asarray(ranges, dtype=np.float64), return_counts=True)
    return {f"{v:g}": int(n) for v, n in zip(values, counts)}


@dataclass
class Counters:
    t_env: int = 0
    episodes: int = 0
    updates: int = 0
    segments: int = 0
    tests: int = 0
    episodes_since_update: int = 0
    next_test: int = 0
    next_log: int = 0
    next_save: int = 0
    last_test_step: int = -1


@dataclass
class Summaries:
    """What happened since the last log line (saved in checkpoints, so resumed logs match)."""

    returns: list = field(default_factory=list)
    lengths: list = field(default_factory=list)
    wins: list = field(default_factory=list)
    sights: list = field(default_factory=list)
    areas: list = field(default_factory=list)
    choices: list = field(default_factory=list)
    """Per-type DSR: each episode's ranges, one per group (empty when the range is shared)."""
    losses: list = field(default_factory=list)
