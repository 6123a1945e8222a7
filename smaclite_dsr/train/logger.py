"""`RunLogger`: TensorBoard event files plus the run's compact record, in the run folder, always
against env steps, under fixed namespaces: test/, train/, losses/, sight/.

The compact record is what reports read (`experiments.records`): `metrics.jsonl` (one JSON line per
test point) and `sight.jsonl` (one line per log interval: how many episodes played each sight range,
and the controller's evaluation range), beside the run's `config.yaml` and, once finished, `done.json`.
On resume, `purge_step` drops the events a killed run wrote after its last checkpoint (TensorBoard's
own purge), and the same lines are cut from both files, so the logs read as one run.
"""
from __future__ import annotations

import json
import math
import warnings
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from smaclite_dsr.train import files

NAMESPACES = ("test/", "train/", "losses/", "sight/")
METRICS_FILE, SIGHT_FILE = "metrics.jsonl", "sight.jsonl"


class RunLogger:
    def __init__(self, run_dir: str | Path, purge_step: int | None = None, tensorboard: bool = True):
        self.run_dir = Path(run_dir)
        self.metrics_path = self.run_dir / METRICS_FILE
        self.sight_path = self.run_dir / SIGHT_FILE
        if purge_step is not None:
            for name in (METRICS_FILE, SIGHT_FILE):
                self._truncate(name, purge_step)
        self.writer = None
        self.events = self.run_dir / "events.out.tfevents.*"
        """TensorBoard's event files, as an error names them (TensorBoard writes in its own thread and
        raises a failed write, such as a full disk, at the next call)."""
        if tensorboard:
            from torch.utils.tensorboard import SummaryWriter

            with files.writing(self.events):
                self.writer = SummaryWriter(str(self.run_dir), purge_step=purge_step)

    def _truncate(self, name: str, step: int) -> None:
        path = self.run_dir / name
        if not path.exists():
            return
        kept = [json.dumps(row) for row in read_jsonl(path) if row["step"] <= step]
        files.write_atomic([(path, "".join(line + "\n" for line in kept).encode())])

    @staticmethod
    def _check(key: str) -> None:
        if not key.startswith(NAMESPACES):
            raise ValueError(f"metric {key!r} is outside the namespaces {NAMESPACES}")

    def scalar(self, key: str, value: float, step: int) -> None:
        self._check(key)
        if self.writer is not None and value is not None and math.isfinite(value):
            with files.writing(self.events):
                self.writer.add_scalar(key, value, step)

    def scalars(self, values: Mapping[str, float], step: int) -> None:
        for key, value in values.items():
            self.scalar(key, value, step)

    def histogram(self, key: str, values: Any, step: int) -> None:
        self._check(key)
        values = np.asarray(values, dtype=np.float64)
        if self.writer is not None and values.size:
            with files.writing(self.events):
                self.writer.add_histogram(key, values, step)

    def test_point(self, step: int, record: Mapping[str, Any]) -> None:
        """A test point: its scalars to TensorBoard, the whole record to metrics.jsonl."""
        for key, value in record.items():
            if key.startswith(NAMESPACES) and isinstance(value, (int, float)):
                self.scalar(key, float(value), step)
        files.append_line(self.metrics_path, json.dumps({"step": step, **record}))

    def sight_interval(self, step: int, record: Mapping[str, Any]) -> None:
        """The sight ranges chosen over a log interval (see `Run.sight_interval`), to sight.jsonl."""
        files.append_line(self.sight_path, json.dumps({"step": step, **record}))

    def flush(self) -> None:
        if self.writer is not None:
            with files.writing(self.events):
                self.writer.flush()

    def close(self) -> None:
        if self.writer is not None:
            writer, self.writer = self.writer, None
            with files.writing(self.events):
                writer.close()


def read_metrics(run_dir: str | Path) -> list[dict]:
    """The test points of a run, in order (see `read_jsonl`)."""
    return read_jsonl(Path(run_dir) / METRICS_FILE)


def read_sight_log(run_dir: str | Path) -> list[dict]:
    """The sight ranges a run chose, one record per log interval, in order (see `read_jsonl`)."""
    return read_jsonl(Path(run_dir) / SIGHT_FILE)


def read_jsonl(path: Path) -> list[dict]:
    """The lines of a record file (each a JSON object with an integer 'step'), in order. A torn last
    line (a run killed while writing it) is dropped with a warning; a damaged line before it is an
    error naming the file and the line."""
    if not path.exists():
        return []
    lines = [(i + 1, line) for i, line in enumerate(path.read_text().splitlines()) if line.strip()]
    rows = []
    for k, (number, line) in enumerate(lines):
        try:
            row = json.loads(line)
            if not isinstance(row, dict) or not isinstance(row.get("step"), int):
                raise ValueError("no integer 'step'")
        except ValueError as exc:
            if k == len(lines) - 1:
                warnings.warn(f"{path}: dropped its torn last line {number} ({line[:60]!r}): the run was "
                              "stopped while writing it", stacklevel=2)
                break
            what = "a test point" if path.name == METRICS_FILE else "a record line"
            raise ValueError(f"{path}: line {number} is not {what} ({exc}): {line[:80]!r}") from None
        rows.append(row)
    return rows
