"""The cost of seeing, as a front: final performance against the mean sight range chosen (or its
cost, the mean squared range) across sensing-cost weights lambda and fixed ranges, per scenario.

A point is a setting (scenario x method): x is the mean over its seeds of the mean range of the
training episodes in the second half of training (from the runs' per-interval records; where a
controller has settled; the mean over agents for per-agent ranges), y the mean ± std over seeds of
the final test value. A point is on the front when no other point has at least its performance at
no more range (and is better in one).
A scenario gets a front when it compares at least two fixed ranges or has a method with a cost; the report
draws one front per trainer of a scenario (`report.by_trainer`).
Numbers (`front_rows`) are kept apart from the figure (`plot_front`).
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np

from smaclite_dsr.experiments.figures import plot_front
from smaclite_dsr.experiments.methods import parse_method
from smaclite_dsr.experiments.tables import write_csv


def front_rows(settings: Sequence[Any], metric: str) -> list[dict]:
    """The front's points of one scenario's settings (empty when it compares no ranges or costs)."""
    parsed = {}
    for s in settings:
        try:
            parsed[s.method] = parse_method(s.method)
        except ValueError:
            continue
    fixed = {m.sight for m in parsed.values() if m.mode == "fixed" and m.sight is not None}
    costly = any(dict(m.options).get("cost", "none") != "none" for m in parsed.values())
    if len(fixed) < 2 and not costly:
        return []
    rows = []
    for s in settings:
        m = parsed.get(s.method)
        finals = s.finals(metric)
        if m is None or not finals.size:
            continue
        ranges, areas = [], []
        for r in s.runs:
            if r.sight_log:
                ranges.append(r.late_mean("mean_range"))
                areas.append(r.late_mean("mean_area"))
            elif m.mode == "fixed" and r.sight_set:
                ranges.append(r.sight_set[0])
                areas.append(r.sight_set[0] ** 2)
        if not ranges:
            continue
        opts = dict(m.options)
        rows.append({"scenario": s.scenario, "method": s.method, "kind": m.mode if m.per_type is None else "dsr_type",
                     "cost": opts.get("cost", "none"), "lambda": float(opts.get("cost_lambda", 0.0)),
                     "mean_range": float(np.mean(ranges)), "mean_area": float(np.mean(areas)),
                     "metric": metric.split("/")[-1], "mean": float(finals.mean()), "std": float(finals.std()),
                     "seeds": int(finals.size)})
    for p in rows:
        p["on_front"] = not any(q is not p and q["mean_range"] <= p["mean_range"] and q["mean"] >= p["mean"]
                                and (q["mean_range"] < p["mean_range"] or q["mean"] > p["mean"]) for q in rows)
    return rows


def front_section(rows: Sequence[dict], folder: Path, name: str) -> list[str]:
    """Report lines: the front's figure and table (also as CSV); `name` heads the section and starts the
    files' names (a scenario, or a scenario and trainer)."""
    stem = f"{name}_front"
    fig = plot_front(rows, folder / f"{stem}.png", title=f"{name}: performance against sight")
    csv_path = write_csv(list(rows), folder / f"{stem}.csv", empty_header="scenario")
    md = ["| method | cost | λ | mean range | mean d² | final " + rows[0]["metric"] + " | seeds | on front |",
          "|---|---|--:|--:|--:|--:|--:|---|"]
    for r in sorted(rows, key=lambda r: r["mean_range"]):
        md.append(f"| {r['method']} | {r['cost']} | {r['lambda']:g} | {r['mean_range']:.2f} | {r['mean_area']:.1f} | "
                  f"{r['mean']:.3f} ± {r['std']:.3f} | {r['seeds']} | {'yes' if r['on_front'] else ''} |")
    return [f"### {name}: the cost of seeing", "", f"![front]({fig.name})", "", *md, "",
            f"(also as [{csv_path.name}]({csv_path.name}))", ""]
