"""Settings: the runs of one scenario x method (its seeds), grouped from loaded records, with their
learning curves, final values and how complete they are."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence

import numpy as np

from smaclite_dsr.experiments.records import RunData


def main_metric(runs: Sequence[RunData]) -> str:
    """Win rate where the runs have it (combat maps), else the test return (runs without a test point
    yet have no say)."""
    tested = [r for r in runs if r.metrics]
    return "test/win_rate" if tested and all("test/win_rate" in r.metrics for r in tested) else "test/return_mean"


@dataclass
class Setting:
    """One scenario x method: its seeds' runs."""

    scenario: str
    method: str
    runs: list[RunData]
    failed: int = 0
    """Seeds whose last sweep attempt failed (from the sweep's plan file)."""

    def curve(self, metric: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Steps, mean, std and seed count at every test step any seed reached. Seeds test at slightly
        different steps (a test runs when an episode ends past the interval), so each seed's curve is
        interpolated linearly onto those steps, within its own first and last test point."""
        runs = [r for r in self.runs if metric in r.metrics and np.any(~np.isnan(r.metrics[metric]))]
        steps = np.unique(np.concatenate([r.steps for r in runs])) if runs else np.zeros(0, np.int64)
        table = np.full((len(runs), len(steps)), np.nan)
        for i, r in enumerate(runs):
            ok = ~np.isnan(r.metrics[metric])
            at, values = r.steps[ok], r.metrics[metric][ok]
            inside = (steps >= at[0]) & (steps <= at[-1])
            table[i, inside] = np.interp(steps[inside], at, values)
        count = np.sum(~np.isnan(table), axis=0)
        with np.errstate(all="ignore"):
            mean = np.nanmean(table, axis=0) if runs else np.zeros(0)
            std = np.nanstd(table, axis=0) if runs else np.zeros(0)
        return steps, mean, std, count

    def tested(self, metric: str) -> list[RunData]:
        """The seeds with at least one test point of the metric: those `finals` reports."""
        return [r for r in self.runs if metric in r.metrics and r.steps.size]

    def finals(self, metric: str) -> np.ndarray:
        """Each seed's last test value."""
        return np.array([r.metrics[metric][-1] for r in self.tested(metric)])

    def means_over_training(self, metric: str) -> np.ndarray:
        """Each seed's mean test value over its test points after the first (taken before any learning):
        the normalised area under its learning curve, high for a method that learns early."""
        out = []
        for r in self.runs:
            if metric in r.metrics and r.steps.size > 1:
                values = r.metrics[metric][1:]
                if np.any(~np.isnan(values)):
                    out.append(float(np.nanmean(values)))
        return np.array(out)

    def tail_slopes(self, metric: str, window: int) -> np.ndarray:
        """Each seed's least-squares slope of the metric per 1M env steps over its test points in the
        last `window` steps it ran (at least 3 of them): above 0 while a curve still rises."""
        out = []
        for r in self.tested(metric):
            ok = ~np.isnan(r.metrics[metric]) & (r.steps >= r.last_step - window)
            if ok.sum() >= 3:
                out.append(float(np.polyfit(r.steps[ok] / 1e6, r.metrics[metric][ok], 1)[0]))
        return np.array(out)

    def unfinished(self, metric: str) -> int:
        """How many of the seeds in `finals(metric)` have not reached their t_max (their last test point
        stands in for a final one)."""
        return sum(not r.finished for r in self.tested(metric))

    @property
    def n_finished(self) -> int:
        return sum(r.finished for r in self.runs)


def group(runs: Iterable[RunData]) -> list[Setting]:
    out: dict[tuple[str, str], Setting] = {}
    for r in runs:
        out.setdefault((r.scenario, r.method), Setting(r.scenario, r.method, [])).runs.append(r)
    for s in out.values():
        s.runs.sort(key=lambda r: r.seed)
    return list(out.values())


Expected = "int | Mapping[tuple[str, str], int] | None"
"""Seeds expected per setting: one count for all, a count per (scenario, method), or None (as found)."""


def expected_count(expected, s: "Setting") -> int:
    if isinstance(expected, Mapping):
        return int(expected.get((s.scenario, s.method), len(s.runs)))
    return int(expected or len(s.runs))


def setting_status(s: "Setting", expected=None) -> str:
    """complete, partial: k of n seeds finished, or missing (no run at all)."""
    seeds = expected_count(expected, s)
    failed = f"; {s.failed} failed (errors in sweep_*.json)" if s.failed else ""
    if not s.runs:
        return f"failed: {s.failed} of {seeds} seeds (errors in sweep_*.json)" if s.failed else (
            f"missing: 0 of {seeds} seeds run")
    if s.n_finished == seeds and len(s.runs) == seeds:
        return "complete"
    return f"partial: {s.n_finished} of {seeds} seeds finished{failed}"
