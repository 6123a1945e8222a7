"""Tables of settings' final results: the results table (every method of every scenario) and the
paper's Table 1 form (per setting, w/o and w/ DSR side by side, the paper's own numbers beside ours),
as Markdown and CSV. Numbers are computed from loaded records (`settings.Setting`), never from files."""
from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from smaclite_dsr.experiments.methods import parse_method
from smaclite_dsr.experiments.paper import TABLE1_METRICS, table1_cells, table1_means
from smaclite_dsr.experiments.settings import Setting, main_metric, setting_status
from smaclite_dsr.scenario import load_scenario


def table_rows(settings: Sequence[Setting], metric: str, expected_seeds=None) -> list[dict]:
    rows = []
    for s in settings:
        finals = s.finals(metric)
        rows.append({"scenario": s.scenario, "method": s.method, "metric": metric.split("/")[-1],
                     "mean": float(finals.mean()) if finals.size else float("nan"),
                     "std": float(finals.std()) if finals.size else float("nan"),
                     "seeds": int(finals.size), "last_step": min((r.last_step for r in s.runs), default=0),
                     "status": setting_status(s, expected_seeds)})
    return rows


def write_csv(rows: list[dict], path: Path, empty_header: str) -> Path:
    """Rows (dicts with the same keys) as CSV, creating the folder; a header of one column if empty."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else [empty_header])
        w.writeheader()
        w.writerows(rows)
    return path


def write_table(rows: list[dict], folder: Path, stem: str = "results") -> tuple[Path, Path]:
    csv_path = write_csv(rows, folder / f"{stem}.csv", empty_header="scenario")
    metrics = list(dict.fromkeys(r["metric"] for r in rows))
    per_scenario = {(r["scenario"], r["metric"]) for r in rows}
    several = len(per_scenario) > len({r["scenario"] for r in rows})
    if several:  # a scenario with two metrics (the win rate and that on the test sizes): a column says which
        md = ["| scenario | method | metric | final (mean ± std) | seeds | status |", "|---|---|---|---|---|---|"]
    else:
        md = ["| scenario | method | final " + (metrics[0] if metrics else "") + " (mean ± std) | seeds | status |",
              "|---|---|---|---|---|"]
    for r in rows:
        cell = "-" if r["seeds"] == 0 else f"{r['mean']:.3f} ± {r['std']:.3f}"
        metric = f" {r['metric']} |" if several else ""
        md.append(f"| {r['scenario']} | {r['method']} |{metric} {cell} | {r['seeds']} | {r['status']} |")
    md_path = folder / f"{stem}.md"
    md_path.write_text("\n".join(md) + "\n")
    return md_path, csv_path


PAPER_COLUMNS = ("w/o DSR", "w/ DSR")
ENV_LABELS = {"lbf": "LBF", "rware": "RWARE", "combat": "SMAC", "dynamic_team": "SMAC-DT"}


@dataclass
class PaperRow:
    """One setting of Table 1: a scenario at sight range d, a trainer (and its switches), and the
    fixed-range run (w/o DSR) and the DSR run over the paper's set ending at d (w/ DSR)."""

    env: str
    scenario: str
    trainer: str
    d: float | None
    metric: str
    cells: dict[str, Setting]

    @property
    def setting(self) -> str:
        return f"{self.scenario}-{self.d:g}s" if self.d is not None else self.scenario


def _scenario_info(scenario: str, ref: str = "") -> tuple[str, float | None]:
    """(kind, default sight range) of a scenario, or ('', None) for one this install does not know."""
    for name in (ref, scenario):
        if name:
            try:
                scen = load_scenario(name)
                return scen.kind, float(scen.sight_range)
            except Exception:  # noqa: BLE001 - an unknown scenario: no env label, d from the runs only
                continue
    return "", None


def paper_column(s: Setting) -> tuple[str, float | None, str] | None:
    """(trainer label, d, column) when the setting is one of Table 1's: a fixed range (w/o DSR) or DSR
    over the paper's set with the paper's c and w (w/ DSR); None for anything else (schedules, other
    sets, other constants)."""
    try:
        m = parse_method(s.method)
    except ValueError:
        return None
    if m.mode == "schedule" or (m.mode == "dsr" and (m.ranges is not None or m.per_type is not None or m.options
                                                     or any(k.startswith("sight.") for k in m.sets))):
        return None
    d = m.sight
    if d is None:
        d = next((max(r.sight_set) for r in s.runs if r.sight_set), None)
    if d is None:  # no run yet to say: the scenario's own range (what a bare method runs at)
        d = _scenario_info(s.scenario)[1]
    switches = [p for p in s.method.split("+")[1:] if p.partition("=")[0] not in ("sight", "dsr")]
    trainer = "+".join([m.trainer] + switches)
    return trainer, d, PAPER_COLUMNS[m.mode == "dsr"]


def _table1_settings(settings: Sequence[Setting]):
    """(setting, trainer, d, column, scenario kind) of each setting that is one of Table 1's."""
    kinds: dict[str, str] = {}
    for s in settings:
        col = paper_column(s)
        if col is None:
            continue
        if s.scenario not in kinds:
            ref = next((r.scenario_ref for r in s.runs if r.scenario_ref), "")
            kinds[s.scenario] = _scenario_info(s.scenario, ref)[0]
        yield (s, *col, kinds[s.scenario])


def paper_references(settings: Sequence[Setting], metric: str) -> list[tuple[str, float]]:
    """(label, value) of the paper's Table-1 means that a figure of these settings' `metric` can show as
    reference lines: for each Table-1 setting among them, the paper's mean in its column (w/o DSR for a
    fixed range, w/ DSR for DSR), where the paper reports that metric for the scenario's kind."""
    out: dict[str, float] = {}
    for s, trainer, d, column, kind in _table1_settings(settings):
        means = table1_means(s.scenario, trainer, d)
        if means is not None and TABLE1_METRICS.get(kind) == metric:
            value = means[PAPER_COLUMNS.index(column)]
            out.setdefault(f"paper, QMIX {column} at d = {d:g}: {value:.3f}", value)
    return list(out.items())


def paper_rows(settings: Sequence[Setting]) -> list[PaperRow]:
    """Table 1's rows, in the order their settings first appear."""
    rows: dict[tuple, PaperRow] = {}
    kinds: dict[str, str] = {}
    for s, trainer, d, column, kind in _table1_settings(settings):
        kinds[s.scenario] = kind
        key = (s.scenario, trainer, d)
        if key not in rows:
            rows[key] = PaperRow(ENV_LABELS.get(kind, kind), s.scenario, trainer, d, "", {})
        rows[key].cells[column] = s
    for row in rows.values():
        runs = [r for s in settings if s.scenario == row.scenario for r in s.runs]
        untested_combat = not any(r.metrics for r in runs) and kinds[row.scenario] in ("combat", "dynamic_team")
        row.metric = "test/win_rate" if untested_combat else main_metric(runs)
    return list(rows.values())


def paper_table(rows: Sequence[PaperRow], expected=None) -> list[dict]:
    """Table 1 as records: per row, each column's mean, std, seeds and status, and the best column(s)
    (the highest mean; ties are all best)."""
    out = []
    for row in rows:
        rec: dict = {"env": row.env, "setting": row.setting, "scenario": row.scenario, "trainer": row.trainer,
                     "d": row.d, "metric": row.metric.split("/")[-1]}
        means = {}
        for col, key in zip(PAPER_COLUMNS, ("without_dsr", "with_dsr")):
            s = row.cells.get(col)
            if s is None:
                rec.update({f"{key}_mean": float("nan"), f"{key}_std": float("nan"), f"{key}_seeds": 0,
                            f"{key}_status": "not run"})
                continue
            finals = s.finals(row.metric)
            rec.update({f"{key}_mean": float(finals.mean()) if finals.size else float("nan"),
                        f"{key}_std": float(finals.std()) if finals.size else float("nan"),
                        f"{key}_seeds": int(finals.size), f"{key}_status": setting_status(s, expected)})
            if finals.size:
                means[col] = round(float(finals.mean()), 3)
        top = max(means.values(), default=None)
        rec["best"] = ", ".join(c for c in PAPER_COLUMNS if c in means and means[c] == top)
        published = table1_cells(row.scenario, row.trainer, row.d)
        rec["paper_without_dsr"], rec["paper_with_dsr"] = published or ("", "")
        out.append(rec)
    return out


def _cell(rec: dict, key: str, col: str) -> str:
    if rec[f"{key}_seeds"] == 0:  # "-": neither run nor asked for; else missing or partial (no test point yet)
        return "-" if rec[f"{key}_status"] == "not run" else rec[f"{key}_status"].split(":")[0]
    text = f"{rec[f'{key}_mean']:.3f} ± {rec[f'{key}_std']:.3f}"
    if col in rec["best"].split(", "):
        text = f"**{text}**"
    status = rec[f"{key}_status"]
    return text if status == "complete" else f"{text} ({status})"


def write_paper_table(records: list[dict], folder: Path, stem: str = "table1") -> tuple[Path, Path]:
    """Table 1 as Markdown (best in bold, partial and missing cells marked; the paper's own numbers
    beside ours where it has the row) and CSV."""
    csv_path = write_csv(records, folder / f"{stem}.csv", empty_header="setting")
    md = ["| env | setting | trainer | metric | w/o DSR | w/ DSR (ours) | paper w/o DSR | paper w/ DSR |",
          "|---|---|---|---|--:|--:|--:|--:|"]
    for r in records:
        md.append(f"| {r['env']} | {r['setting']} | {r['trainer']} | {r['metric']} | "
                  f"{_cell(r, 'without_dsr', PAPER_COLUMNS[0])} | {_cell(r, 'with_dsr', PAPER_COLUMNS[1])} | "
                  f"{r['paper_without_dsr'] or '-'} | {r['paper_with_dsr'] or '-'} |")
    md_path = folder / f"{stem}.md"
    md_path.write_text("\n".join(md) + "\n")
    return md_path, csv_path
