"""Figures of a report: learning curves (mean and std band over seeds), the sight ranges chosen over
training, the cost-of-seeing front, and the statistics of `experiments.stats` in rliable's forms (IQM
intervals: a point with its 95% interval per method; probabilities of improvement: one row per compared
pair; performance profiles: a step curve with its band per method). Matplotlib's Agg backend, PNG files."""
from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from smaclite_dsr.experiments.settings import Setting
from smaclite_dsr.experiments.stats import Profile


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_png(fig, path: Path) -> Path:
    """Lay out, save and close a figure as a 256-colour PNG: a third of the size of matplotlib's RGBA
    file for these flat plots, so a study's report stays small enough to commit."""
    import io

    from PIL import Image

    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    _pyplot().close(fig)
    buf.seek(0)
    Image.open(buf).convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(path, optimize=True)
    return path


def _intervals(ax, labels: Sequence[str], values, lows, highs, meaningful: Sequence[bool]) -> None:
    ys = list(range(len(labels)))[::-1]
    for y, v, lo, hi, ok in zip(ys, values, lows, highs, meaningful):
        ax.plot([lo, hi], [y, y], color="C0" if ok else "0.6", linewidth=6, alpha=0.45, solid_capstyle="butt")
        ax.plot([v], [y], "|", color="k", markersize=14)
    ax.set_yticks(ys)
    ax.set_yticklabels([label if ok else f"{label} (n<3)" for label, ok in zip(labels, meaningful)], fontsize=8)
    ax.grid(axis="x", alpha=0.3)


def plot_iqm(rows: Sequence[dict], metric: str, path: Path, title: str = "") -> Path:
    """IQM of the final scores with 95% stratified bootstrap intervals, one row per method (grey: fewer
    runs than make an interval meaningful)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 0.45 * len(rows) + 1.2), dpi=110)
    _intervals(ax, [r["method"] for r in rows], [r["iqm"] for r in rows], [r["iqm_low"] for r in rows],
               [r["iqm_high"] for r in rows], [r["meaningful"] for r in rows])
    ax.set_xlabel(f"IQM of final {metric.split('/')[-1].replace('_', ' ')} (95% CI)")
    ax.set_title(title, fontsize=9)
    return save_png(fig, path)


def plot_improvement(rows: Sequence[dict], path: Path, title: str = "") -> Path:
    """P(X > Y) with 95% intervals, one row per pair; 0.5 (no difference) marked."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 0.45 * len(rows) + 1.2), dpi=110)
    _intervals(ax, [f"{r['x']} > {r['y']}" for r in rows], [r["p"] for r in rows], [r["p_low"] for r in rows],
               [r["p_high"] for r in rows], [r["meaningful"] for r in rows])
    ax.axvline(0.5, color="k", linestyle=":", linewidth=1)
    ax.set_xlim(0, 1)
    ax.set_xlabel("probability of improvement P(X > Y) (95% CI)")
    ax.set_title(title, fontsize=9)
    return save_png(fig, path)


def plot_profiles(profiles: Mapping[str, Profile], metric: str, path: Path, title: str = "") -> Path:
    """Performance profiles: the fraction of runs whose final score exceeds tau, with 95% bands."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=110)
    for method, p in profiles.items():
        line, = ax.plot(p.taus, p.fraction, drawstyle="steps-post", label=f"{method} ({p.runs} runs)")
        ax.fill_between(p.taus, p.low, p.high, step="post", color=line.get_color(), alpha=0.15, linewidth=0)
    ax.set_xlabel(f"final {metric.split('/')[-1].replace('_', ' ')} (tau)")
    ax.set_ylabel("fraction of runs with score > tau")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.set_title(title, fontsize=9)
    if profiles:
        ax.legend(fontsize=7)
    return save_png(fig, path)


def plot_curves(settings: Sequence[Setting], metric: str, path: Path, title: str = "",
                references: Sequence[tuple[str, float]] = ()) -> Path:
    """Mean and std band over seeds per setting; `references`: (label, value) drawn as dashed
    horizontal lines (the paper's published means)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=120)
    for i, (label, value) in enumerate(references):
        ax.axhline(value, color="0.35", linestyle=("--", ":", "-.")[i % 3], linewidth=1.0, label=label)
    for s in settings:
        steps, mean, std, count = s.curve(metric)
        if not steps.size:
            continue
        full = count == count.max()  # where every seed has a value: no jumps where seeds end at different steps
        steps, mean, std = steps[full], mean[full], std[full]
        line, = ax.plot(steps, mean, label=f"{s.method} ({len(s.runs)} seeds)")
        ax.fill_between(steps, mean - std, mean + std, color=line.get_color(), alpha=0.2, linewidth=0)
    ax.set_xlabel("env steps")
    ax.set_ylabel(metric.split("/")[-1].replace("_", " "))
    ax.set_title(title or (settings[0].scenario if settings else ""))
    ax.grid(alpha=0.3)
    if len(ax.lines) > len(references):
        ax.legend(fontsize=8)
    else:  # every setting of the figure is missing: say so rather than draw an empty plot silently
        ax.text(0.5, 0.5, "no test points yet", ha="center", va="center", transform=ax.transAxes)
    return save_png(fig, path)


def range_shares(runs: Sequence[tuple[np.ndarray, dict[float, np.ndarray]]],
                 bins: int = 20) -> tuple[list[float], np.ndarray, np.ndarray]:
    """(ranges, bin centres, share of the episodes at each range per bin) pooled over runs' per-interval
    counts. An interval's episodes go to the bin of its midpoint, so runs whose log intervals end a
    few steps past the nominal point (an interval ends with an episode) leave no bin empty."""
    values = sorted({v for _, counts in runs for v in counts})
    last = max((int(steps.max()) for steps, _ in runs if steps.size), default=1)
    n_bins = max(1, min(bins, max(steps.size for steps, _ in runs)))
    edges = np.linspace(0, max(last, 1), n_bins + 1)
    share = np.zeros((len(values), n_bins))
    for steps, counts in runs:
        mids = (np.concatenate([[0], steps[:-1]]) + steps) / 2
        which = np.clip(np.searchsorted(edges, mids, side="right") - 1, 0, n_bins - 1)
        for j, v in enumerate(values):
            if v in counts:
                share[j] += np.bincount(which, weights=counts[v], minlength=n_bins)
    share /= np.maximum(share.sum(axis=0, keepdims=True), 1)
    return values, (edges[:-1] + edges[1:]) / 2, share


def plot_sight_choices(settings: Sequence[Setting], path: Path, bins: int = 20) -> Path | None:
    """Per method that varied its range: the share of training episodes at each range over training,
    pooled over seeds (from each run's per-interval counts); per-type DSR gets one panel per group."""
    panels = []  # (title, [(interval steps, range -> counts) per run])
    for s in settings:
        groups = list(dict.fromkeys(g for r in s.runs for g in r.sight_groups))
        if groups:
            for g in groups:
                panels.append((f"{s.scenario}: {g} ranges chosen by {s.method} ({len(s.runs)} seeds)",
                               [r.range_counts(g) for r in s.runs if g in r.sight_groups]))
        elif any(r.varied_range for r in s.runs):
            panels.append((f"{s.scenario}: ranges chosen by {s.method} ({len(s.runs)} seeds)",
                           [r.range_counts() for r in s.runs]))
    if not panels:
        return None
    plt = _pyplot()
    fig, axes = plt.subplots(len(panels), 1, figsize=(6.4, 2.6 * len(panels)), dpi=100, squeeze=False)
    for ax, (title, runs) in zip(axes[:, 0], panels):
        values, centres, share = range_shares(runs, bins)
        ax.stackplot(centres, share, labels=[f"d={v:g}" for v in values], alpha=0.85)
        ax.set_ylim(0, 1)
        ax.set_ylabel("share of episodes")
        ax.set_title(title, fontsize=9)
        ax.legend(fontsize=7, loc="upper right", ncol=len(values))
    axes[-1, 0].set_xlabel("env steps")
    return save_png(fig, path)


def plot_front(rows: Sequence[dict], path: Path, title: str = "") -> Path:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
    for kind, marker in (("fixed", "s"), ("dsr", "o"), ("dsr_type", "^"), ("schedule", "x")):
        pts = sorted((r for r in rows if r["kind"] == kind), key=lambda r: r["mean_range"])
        if not pts:
            continue
        x = [r["mean_range"] for r in pts]
        ax.errorbar(x, [r["mean"] for r in pts], yerr=[r["std"] for r in pts], marker=marker, linestyle="-"
                    if kind == "fixed" else "none", capsize=3, label=kind)
        for r in pts:
            label = f"λ={r['lambda']:g}" if r["cost"] != "none" else r["method"].split("+", 1)[-1]
            ax.annotate(label, (r["mean_range"], r["mean"]), fontsize=7, xytext=(3, 3), textcoords="offset points")
    front = sorted((r for r in rows if r["on_front"]), key=lambda r: r["mean_range"])
    if len(front) > 1:
        ax.step([r["mean_range"] for r in front], [r["mean"] for r in front], where="post", color="k", alpha=0.4,
                linewidth=1, label="front")
    ax.set_xlabel("mean sight range chosen (second half of training)")
    ax.set_ylabel(f"final {rows[0]['metric'].replace('_', ' ')}" if rows else "")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return save_png(fig, path)
