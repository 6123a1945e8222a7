"""Reports of runs: learning curves (mean and spread over seeds), the sight ranges DSR chose, and
tables of final results (mean +- std over seeds, and how many), as PNG, Markdown and CSV.

Runs are found under a folder as `<scenario>/<method...>/seed<k>/` (what `compare`, `sweep` and
`smaclite-train` write); a run's test points come from its `metrics.jsonl`, the range of each training
episode from its TensorBoard events (`sight/range`). A run that has not reached its t_max is reported
as partial, and a setting with missing seeds says how many it has: nothing is dropped silently.
"""
from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from smaclite_dsr.validate import load_yaml

DONE_FILE = "done.json"


@dataclass
class RunData:
    scenario: str
    method: str
    seed: int
    run_dir: Path
    t_max: int
    steps: np.ndarray
    metrics: dict[str, np.ndarray]
    finished: bool
    sight_steps: np.ndarray = field(default_factory=lambda: np.zeros(0))
    sight_ranges: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def last_step(self) -> int:
        return int(self.steps[-1]) if self.steps.size else 0


def load_run(run_dir: str | Path, scenario: str, method: str, seed: int, with_sight: bool = True) -> RunData:
    run_dir = Path(run_dir)
    lines = []
    path = run_dir / "metrics.jsonl"
    if path.is_file():
        lines = [json.loads(x) for x in path.read_text().splitlines() if x.strip()]
    steps = np.array([r["step"] for r in lines], dtype=np.int64)
    keys = sorted({k for r in lines for k, v in r.items() if k.startswith("test/") and isinstance(v, (int, float))})
    metrics = {k: np.array([r.get(k, np.nan) for r in lines], dtype=np.float64) for k in keys}
    t_max = 0
    if (run_dir / "config.yaml").is_file():
        t_max = int(load_yaml(run_dir / "config.yaml").get("t_max", 0))
    done = run_dir / DONE_FILE
    finished = (done.is_file() and json.loads(done.read_text()).get("t_max", -1) >= t_max) or (
        steps.size > 0 and steps[-1] >= t_max > 0)
    data = RunData(scenario, method, seed, run_dir, t_max, steps, metrics, bool(finished))
    if with_sight:
        data.sight_steps, data.sight_ranges = read_sight_choices(run_dir)
    return data


def read_sight_choices(run_dir: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(env step, sight range) of every training episode, from the run's TensorBoard events."""
    from tensorboard.backend.event_processing.event_accumulator import SCALARS, EventAccumulator

    steps, ranges = [], []
    for events in sorted(Path(run_dir).glob("events.out.tfevents.*")):
        acc = EventAccumulator(str(events), size_guidance={SCALARS: 0})
        acc.Reload()
        if "sight/range" in acc.Tags().get("scalars", []):
            for ev in acc.Scalars("sight/range"):
                steps.append(ev.step)
                ranges.append(ev.value)
    order = np.argsort(steps, kind="stable")
    return np.asarray(steps)[order], np.asarray(ranges)[order]


def discover(root: str | Path, with_sight: bool = True) -> list[RunData]:
    """Every run under `root` laid out as <scenario>/<method...>/seed<k>/ (a folder with config.yaml)."""
    root = Path(root)
    runs = []
    for cfg in sorted(root.glob("**/config.yaml")):
        run_dir = cfg.parent
        rel = run_dir.relative_to(root).parts
        if len(rel) < 3 or not rel[-1].startswith("seed") or not rel[-1][4:].isdigit():
            continue
        runs.append(load_run(run_dir, rel[0], "/".join(rel[1:-1]), int(rel[-1][4:]), with_sight))
    return runs


def main_metric(runs: Sequence[RunData]) -> str:
    """Win rate where the runs have it (combat maps), else the test return."""
    return "test/win_rate" if runs and all("test/win_rate" in r.metrics for r in runs) else "test/return_mean"


@dataclass
class Setting:
    """One scenario x method: its seeds' runs."""

    scenario: str
    method: str
    runs: list[RunData]

    def curve(self, metric: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Steps, mean, std and seed count at every test step any seed reached."""
        steps = np.unique(np.concatenate([r.steps for r in self.runs])) if self.runs else np.zeros(0, np.int64)
        table = np.full((len(self.runs), len(steps)), np.nan)
        for i, r in enumerate(self.runs):
            if metric in r.metrics:
                table[i, np.searchsorted(steps, r.steps)] = r.metrics[metric]
        count = np.sum(~np.isnan(table), axis=0)
        with np.errstate(all="ignore"):
            mean = np.nanmean(table, axis=0) if len(self.runs) else np.zeros(0)
            std = np.nanstd(table, axis=0) if len(self.runs) else np.zeros(0)
        return steps, mean, std, count

    def finals(self, metric: str) -> np.ndarray:
        """Each seed's last test value."""
        return np.array([r.metrics[metric][-1] for r in self.runs if metric in r.metrics and r.steps.size])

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


def format_mean_std(values: np.ndarray, digits: int = 3) -> str:
    if values.size == 0:
        return "-"
    return f"{values.mean():.{digits}f} ± {values.std():.{digits}f}"


def table_rows(settings: Sequence[Setting], metric: str, expected_seeds: int | None = None) -> list[dict]:
    rows = []
    for s in settings:
        finals = s.finals(metric)
        seeds = expected_seeds or len(s.runs)
        status = "complete" if s.n_finished == seeds and len(s.runs) == seeds else (
            f"partial: {s.n_finished} of {seeds} seeds finished")
        rows.append({"scenario": s.scenario, "method": s.method, "metric": metric.split("/")[-1],
                     "mean": float(finals.mean()) if finals.size else float("nan"),
                     "std": float(finals.std()) if finals.size else float("nan"),
                     "seeds": int(finals.size), "last_step": min((r.last_step for r in s.runs), default=0),
                     "status": status})
    return rows


def write_table(rows: list[dict], folder: Path, stem: str = "results") -> tuple[Path, Path]:
    folder.mkdir(parents=True, exist_ok=True)
    csv_path = folder / f"{stem}.csv"
    with csv_path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else ["scenario"])
        w.writeheader()
        w.writerows(rows)
    md = ["| scenario | method | final " + (rows[0]["metric"] if rows else "") + " (mean ± std) | seeds | status |",
          "|---|---|---|---|---|"]
    for r in rows:
        cell = "-" if r["seeds"] == 0 else f"{r['mean']:.3f} ± {r['std']:.3f}"
        md.append(f"| {r['scenario']} | {r['method']} | {cell} | {r['seeds']} | {r['status']} |")
    md_path = folder / f"{stem}.md"
    md_path.write_text("\n".join(md) + "\n")
    return md_path, csv_path


def plot_curves(settings: Sequence[Setting], metric: str, path: Path, title: str = "") -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=120)
    for s in settings:
        steps, mean, std, count = s.curve(metric)
        if not steps.size:
            continue
        line, = ax.plot(steps, mean, label=f"{s.method} ({len(s.runs)} seeds)")
        ax.fill_between(steps, mean - std, mean + std, color=line.get_color(), alpha=0.2, linewidth=0)
    ax.set_xlabel("env steps")
    ax.set_ylabel(metric.split("/")[-1].replace("_", " "))
    ax.set_title(title or (settings[0].scenario if settings else ""))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path


def plot_sight_choices(settings: Sequence[Setting], path: Path, bins: int = 20) -> Path | None:
    """Per method that varied its range: the share of training episodes at each range over training,
    pooled over seeds."""
    varied = [s for s in settings if any(np.unique(r.sight_ranges).size > 1 for r in s.runs)]
    if not varied:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(varied), 1, figsize=(6.4, 2.6 * len(varied)), dpi=120, squeeze=False)
    for ax, s in zip(axes[:, 0], varied):
        steps = np.concatenate([r.sight_steps for r in s.runs])
        ranges = np.concatenate([r.sight_ranges for r in s.runs])
        values = np.unique(ranges)
        edges = np.linspace(0, max(steps.max(), 1), bins + 1)
        which = np.clip(np.searchsorted(edges, steps, side="right") - 1, 0, bins - 1)
        share = np.zeros((len(values), bins))
        for j, v in enumerate(values):
            share[j] = np.bincount(which[ranges == v], minlength=bins)
        share /= np.maximum(share.sum(axis=0, keepdims=True), 1)
        centres = (edges[:-1] + edges[1:]) / 2
        ax.stackplot(centres, share, labels=[f"d={v:g}" for v in values], alpha=0.85)
        ax.set_ylim(0, 1)
        ax.set_ylabel("share of episodes")
        ax.set_title(f"{s.scenario}: ranges chosen by {s.method} ({len(s.runs)} seeds)", fontsize=9)
        ax.legend(fontsize=7, loc="upper right", ncol=len(values))
    axes[-1, 0].set_xlabel("env steps")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path


def write_report(settings: Sequence[Setting], folder: str | Path, title: str,
                 expected_seeds: int | None = None, notes: Sequence[str] = ()) -> Path:
    """A report folder: learning curves and range choices per scenario, the results table, report.md."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    lines = [f"# {title}", ""] + [f"{n}" for n in notes] + ([""] if notes else [])
    all_rows = []
    for scenario in dict.fromkeys(s.scenario for s in settings):
        group_ = [s for s in settings if s.scenario == scenario]
        metric = main_metric([r for s in group_ for r in s.runs])
        rows = table_rows(group_, metric, expected_seeds)
        all_rows += rows
        curves = plot_curves(group_, metric, folder / f"{scenario}_curves.png")
        choices = plot_sight_choices(group_, folder / f"{scenario}_sight_ranges.png")
        lines += [f"## {scenario}", "", f"![learning curves]({curves.name})", ""]
        if choices is not None:
            lines += [f"![sight ranges chosen]({choices.name})", ""]
    md_path, csv_path = write_table(all_rows, folder)
    lines += ["## Final results", "", md_path.read_text(), f"(also as [{csv_path.name}]({csv_path.name}))", ""]
    report = folder / "report.md"
    report.write_text("\n".join(lines))
    return report
