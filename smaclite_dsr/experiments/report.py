"""Reports of runs: learning curves (mean and spread over seeds), the sight ranges DSR chose, and
tables of final results (mean +- std over seeds, and how many), as PNG, Markdown and CSV; beside them
the statistics of `experiments.stats` (IQM with bootstrap intervals, DSR's probability of improvement
over every other method of its scenario, performance profiles), drawn by `experiments.figures`.

Runs are found under a folder as `<scenario>/<method...>/seed<k>/` (what `compare`, `sweep` and
`smaclite-train` write) and read from their compact records alone (`experiments.records`: test points
from `metrics.jsonl`, the ranges chosen per log interval from `sight.jsonl`), so a folder of records
reports as the run folders do. A run that has not reached its t_max is reported
as partial, and a setting with missing seeds says how many it has: nothing is dropped silently.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping, Sequence

import numpy as np

from smaclite_dsr.experiments.records import RunData, discover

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

    def finals(self, metric: str) -> np.ndarray:
        """Each seed's last test value."""
        return np.array([r.metrics[metric][-1] for r in self.runs if metric in r.metrics and r.steps.size])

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


def plot_curves(settings: Sequence[Setting], metric: str, path: Path, title: str = "") -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=120)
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
    if ax.lines:
        ax.legend(fontsize=8)
    else:  # every setting of the figure is missing: say so rather than draw an empty plot silently
        ax.text(0.5, 0.5, "no test points yet", ha="center", va="center", transform=ax.transAxes)
    from smaclite_dsr.experiments.figures import save_png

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
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(panels), 1, figsize=(6.4, 2.6 * len(panels)), dpi=100, squeeze=False)
    for ax, (title, runs) in zip(axes[:, 0], panels):
        values, centres, share = range_shares(runs, bins)
        ax.stackplot(centres, share, labels=[f"d={v:g}" for v in values], alpha=0.85)
        ax.set_ylim(0, 1)
        ax.set_ylabel("share of episodes")
        ax.set_title(title, fontsize=9)
        ax.legend(fontsize=7, loc="upper right", ncol=len(values))
    axes[-1, 0].set_xlabel("env steps")
    from smaclite_dsr.experiments.figures import save_png

    return save_png(fig, path)


def write_report(settings: Sequence[Setting], folder: str | Path, title: str,
                 expected_seeds=None, notes: Sequence[str] = (), paper_table: bool = False,
                 metric: str | None = None) -> Path:
    """A report folder: learning curves and range choices per scenario, the results table, report.md;
    with `paper_table`, first the table in the form of the paper's Table 1 (see `paper_rows`), with a
    learning-curve figure per setting; where a scenario compares fixed ranges or sensing costs, the
    front of final performance against mean chosen range (`experiments.front`). `metric`: the test
    metric of tables and curves (default: win rate on combat maps, else return)."""
    from smaclite_dsr.experiments.front import front_rows, front_section

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    lines = [f"# {title}", ""] + [part for n in notes for part in (n, "")]  # each note a paragraph
    if paper_table:
        lines += paper_section(settings, folder, expected_seeds)
    all_rows, stat_rows, poi_rows = [], [], []
    for scenario in dict.fromkeys(s.scenario for s in settings):
        group_ = [s for s in settings if s.scenario == scenario]
        scen_metric = metric or main_metric([r for s in group_ for r in s.runs])
        rows = table_rows(group_, scen_metric, expected_seeds)
        all_rows += rows
        curves = plot_curves(group_, scen_metric, folder / f"{scenario}_curves.png")
        choices = plot_sight_choices(group_, folder / f"{scenario}_sight_ranges.png")
        lines += [f"## {scenario}", "", f"![learning curves]({curves.name})", ""]
        if choices is not None:
            lines += [f"![sight ranges chosen]({choices.name})", ""]
        front = front_rows(group_, scen_metric)
        if front:
            lines += front_section(front, folder, scenario)
        stat_lines, methods, pairs = statistics_section(group_, scen_metric, folder)
        lines += stat_lines
        stat_rows += methods
        poi_rows += pairs
        gen = GENERALISATION.get(scen_metric)
        if gen and any(gen in r.metrics for s in group_ for r in s.runs):  # CAMA's test on larger teams
            all_rows += table_rows(group_, gen, expected_seeds)
            gen_curves = plot_curves(group_, gen, folder / f"{scenario}_gen_curves.png",
                                     title=f"{scenario}: on the test sizes (generalisation)")
            lines += [f"### {scenario} on its test sizes (generalisation)", "", f"![learning curves]({gen_curves.name})", ""]
            stat_lines, methods, pairs = statistics_section(group_, gen, folder, suffix="_gen")
            lines += stat_lines
            stat_rows += methods
            poi_rows += pairs
    md_path, csv_path = write_table(all_rows, folder)
    lines += ["## Final results", "", md_path.read_text(), f"(also as [{csv_path.name}]({csv_path.name}))", ""]
    if stat_rows:
        write_csv(stat_rows, folder / "statistics.csv", empty_header="scenario")
        write_csv(poi_rows, folder / "improvement.csv", empty_header="scenario")
        lines += ["IQM intervals per method are in [statistics.csv](statistics.csv), probabilities of improvement "
                  "in [improvement.csv](improvement.csv).", ""]
    report = folder / "report.md"
    report.write_text("\n".join(lines))
    return report


def improvement_pairs(methods: Sequence[str]) -> list[tuple[str, str]]:
    """(X, Y) for every DSR method X (a bandit choosing the range) and every other method Y of the same
    scenario that does not choose by DSR: fixed ranges, schedules, attention selection (CAMA); every
    per-type DSR method X against every shared-range DSR method Y; and every shared-range DSR method
    with another controller X (`+controller=rising`, ...) against every one with the paper's SW-UCB Y."""
    from smaclite_dsr.experiments.methods import parse_method

    def parsed(m: str):
        try:
            return parse_method(m)
        except ValueError:
            return None

    kinds = {m: parsed(m) for m in methods}
    dsr = [m for m, p in kinds.items() if p is not None and p.mode == "dsr"]
    per_type = [m for m in dsr if kinds[m].per_type is not None]
    shared = [m for m in dsr if kinds[m].per_type is None]
    other = [m for m in shared if dict(kinds[m].options).get("controller", "swucb") != "swucb"]
    paper = [m for m in shared if m not in other]
    return ([(x, y) for x in dsr for y in methods if y not in dsr] + [(x, y) for x in per_type for y in shared]
            + [(x, y) for x in other for y in paper])


GENERALISATION = {"test/win_rate": "test/gen_win_rate", "test/return_mean": "test/gen_return_mean"}
"""A main metric -> the same on a dynamic-team map's test sizes (`test_generalisation`)."""


def statistics_section(settings: Sequence[Setting], metric: str, folder: Path,
                       suffix: str = "") -> tuple[list[str], list[dict], list[dict]]:
    """Report lines, per-method rows and per-pair rows of one scenario's statistics (the final test
    value of each seed, as the results table), with the IQM, improvement and profile figures (their
    file names end in `suffix`)."""
    from smaclite_dsr.experiments import figures, stats

    scores = {m: v for m, v in ((s.method, s.finals(metric)) for s in settings) if v.size}
    if not scores:
        return [], [], []
    scenario = settings[0].scenario
    methods = stats.method_rows(scores)
    pairs = stats.improvement_rows(scores, improvement_pairs(list(scores)))
    name = metric.split("/")[-1]
    iqm_png = figures.plot_iqm(methods, metric, folder / f"{scenario}_iqm{suffix}.png",
                               title=f"{scenario}: IQM of final {name}")
    profile_png = figures.plot_profiles(stats.performance_profiles(scores), metric,
                                        folder / f"{scenario}_profiles{suffix}.png",
                                        title=f"{scenario}: performance profiles")
    lines = [f"Interquartile mean of the final {name} with 95% stratified bootstrap intervals (rliable, "
             f"{stats.REPS} resamples); an interval over fewer than {stats.MIN_SEEDS} seeds is not meaningful and "
             "is marked so.", "", f"| method | IQM [95% CI] | seeds |", "|---|---|--:|"]
    lines += [f"| {r['method']} | {stats.Interval(r['iqm'], r['iqm_low'], r['iqm_high'], r['seeds']).text()} | "
              f"{r['seeds']} |" for r in methods]
    lines += ["", f"![IQM]({iqm_png.name}) ![performance profiles]({profile_png.name})", ""]
    if pairs:
        poi_png = figures.plot_improvement(pairs, folder / f"{scenario}_improvement{suffix}.png",
                                           title=f"{scenario}: probability of improvement")
        lines += ["Probability of improvement P(X > Y): the chance that a seed of X ends above a seed of Y "
                  "(ties count half), with its 95% bootstrap interval; 0.5 is no difference.", "",
                  "| X | Y | P(X > Y) [95% CI] |", "|---|---|---|"]
        lines += [f"| {r['x']} | {r['y']} | {stats.Interval(r['p'], r['p_low'], r['p_high'], r['seeds']).text()} |"
                  for r in pairs]
        lines += ["", f"![probability of improvement]({poi_png.name})", ""]
    early = {m: v for m, v in ((s.method, s.means_over_training(metric)) for s in settings) if v.size}
    early_rows = stats.method_rows(early)
    lines += [f"Mean {name} over training (each seed's test points after the first, averaged: the area under "
              "its learning curve; high for a method that learns early), IQM with 95% intervals:", "",
              "| method | IQM [95% CI] | seeds |", "|---|---|--:|"]
    lines += [f"| {r['method']} | {stats.Interval(r['iqm'], r['iqm_low'], r['iqm_high'], r['seeds']).text()} | "
              f"{r['seeds']} |" for r in early_rows]
    lines.append("")
    tag = {"scenario": scenario, "metric": name}
    rows = [{**tag, "score": "final", **r} for r in methods] + [{**tag, "score": "mean_over_training", **r}
                                                                  for r in early_rows]
    return lines, rows, [{**tag, **r} for r in pairs]


# ----- the paper's Table 1: per setting, w/o and w/ DSR side by side ----------------------------------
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
    from smaclite_dsr.scenario import load_scenario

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
    from smaclite_dsr.experiments.methods import parse_method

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


def paper_rows(settings: Sequence[Setting]) -> list[PaperRow]:
    """Table 1's rows, in the order their settings first appear."""
    rows: dict[tuple, PaperRow] = {}
    kinds: dict[str, str] = {}
    for s in settings:
        col = paper_column(s)
        if col is None:
            continue
        trainer, d, column = col
        if s.scenario not in kinds:
            ref = next((r.scenario_ref for r in s.runs if r.scenario_ref), "")
            kinds[s.scenario] = _scenario_info(s.scenario, ref)[0]
        key = (s.scenario, trainer, d)
        if key not in rows:
            rows[key] = PaperRow(ENV_LABELS.get(kinds[s.scenario], kinds[s.scenario]), s.scenario, trainer, d, "", {})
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
    """Table 1 as Markdown (best in bold, partial and missing cells marked) and CSV."""
    csv_path = write_csv(records, folder / f"{stem}.csv", empty_header="setting")
    md = ["| env | setting | trainer | metric | w/o DSR | w/ DSR (ours) |", "|---|---|---|---|--:|--:|"]
    for r in records:
        md.append(f"| {r['env']} | {r['setting']} | {r['trainer']} | {r['metric']} | "
                  f"{_cell(r, 'without_dsr', PAPER_COLUMNS[0])} | {_cell(r, 'with_dsr', PAPER_COLUMNS[1])} |")
    md_path = folder / f"{stem}.md"
    md_path.write_text("\n".join(md) + "\n")
    return md_path, csv_path


def paper_section(settings: Sequence[Setting], folder: Path, expected=None) -> list[str]:
    """Report lines: Table 1 (mean ± std over seeds of each seed's final test point; best in bold) and
    a learning-curve figure per setting, both columns with their std bands."""
    rows = paper_rows(settings)
    if not rows:
        return []
    md_path, csv_path = write_paper_table(paper_table(rows, expected), folder)
    lines = ["## Table 1: without and with DSR", "",
             "Final test value (the last test point of each seed: return on LBF and RWARE, win rate on SMAC), "
             "mean ± std over seeds; the higher mean in bold. w/ DSR is SW-UCB over the paper's set ending at d.",
             "", md_path.read_text(), f"(also as [{csv_path.name}]({csv_path.name}))", "", "Learning curves per setting:",
             ""]
    for row in rows:
        cells = [row.cells[c] for c in PAPER_COLUMNS if c in row.cells]
        name = f"setting_{row.setting}_{row.trainer}.png".replace("/", "_")
        plot_curves(cells, row.metric, folder / "settings" / name, title=f"{row.setting} ({row.trainer})")
        lines.append(f"- [{row.setting} ({row.trainer})](settings/{name})")
    return lines + [""]


def write_sweep_report(root: str | Path, folder: str | Path | None = None, title: str | None = None,
                       notes: Sequence[str] = (), expected_seeds: int | None = None, metric: str | None = None) -> Path:
    """The report of every run under `root`: settings a sweep asked for (its OUT/sweep_*.json) but that
    have no run are listed as missing; without a plan, `expected_seeds` (or the seeds found) is the
    count each setting should have."""
    from smaclite_dsr.experiments.sweep import read_plans

    root = Path(root)
    folder = Path(folder) if folder is not None else root / "report"
    runs = discover(root, exclude=folder)
    settings = {(s.scenario, s.method): s for s in group(runs)}
    order: list[tuple[str, str]] = []
    expected: dict[tuple[str, str], int] = {}
    failed: dict[tuple[str, str], int] = {}
    for p in read_plans(root):
        key = (p["scenario"], p["method"])
        if key not in expected:
            order.append(key)
            expected[key] = 0
        expected[key] += 1
        failed[key] = failed.get(key, 0) + (p.get("state") == "failed")
    for key in order:  # asked for, never started: a setting with no runs, marked missing
        settings.setdefault(key, Setting(key[0], key[1], []))
        settings[key].failed = failed.get(key, 0)
    keys = order + sorted(k for k in settings if k not in expected)
    if expected_seeds is not None:
        expected = {k: expected.get(k, expected_seeds) for k in keys}
    elif not expected:
        most = max((len(s.runs) for s in settings.values()), default=0)
        expected = {k: most for k in keys}
    else:
        expected = {k: expected.get(k, len(settings[k].runs)) for k in keys}
    ordered = [settings[k] for k in keys]
    n_runs = sum(len(s.runs) for s in ordered)
    n_done = sum(s.n_finished for s in ordered)
    n_expected = sum(expected.values())
    head = [f"{n_runs} runs found under `{root}` ({n_done} finished) in {len(ordered)} settings; "
            f"{n_expected} runs expected."]
    return write_report(ordered, folder, title or f"Runs under {root}", expected_seeds=expected,
                        notes=list(notes) + head, paper_table=True, metric=metric)
