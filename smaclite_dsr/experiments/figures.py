"""Figures of the statistics in `experiments.stats`: IQM intervals, probabilities of improvement and
performance profiles, in rliable's forms (a point with its 95% interval per method; one row per
compared pair; a step curve with its band per method). Matplotlib's Agg backend, PNG files."""
from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

from smaclite_dsr.experiments.stats import Profile


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path)
    _pyplot().close(fig)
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
    return _save(fig, path)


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
    return _save(fig, path)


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
    return _save(fig, path)
