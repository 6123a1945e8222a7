"""Reports of runs: per scenario the learning curves, the sight ranges chosen, the cost-of-seeing front
and the statistics of `experiments.stats` (IQM with bootstrap intervals, DSR's probability of
improvement over every other method of its scenario, performance profiles); the results table and the
paper's Table 1 form (`experiments.tables`); all linked from report.md.

Runs are found under a folder as `<scenario>/<method...>/seed<k>/` (what `compare`, `sweep` and
`smaclite-train` write) and read from their compact records alone (`experiments.records`: test points
from `metrics.jsonl`, the ranges chosen per log interval from `sight.jsonl`), so a folder of records
reports as the run folders do. A run that has not reached its t_max is reported as partial, and a
setting with missing seeds says how many it has: nothing is dropped silently.
"""
from __future__ import annotations

import re
from pathlib import Path
from typing import Sequence

from smaclite_dsr.experiments import figures, stats
from smaclite_dsr.experiments.front import front_rows, front_section
from smaclite_dsr.experiments.methods import parse_method, reference_of, trainer_of
from smaclite_dsr.experiments.plans import read_plans
from smaclite_dsr.experiments.records import discover
from smaclite_dsr.experiments.settings import Setting, group, main_metric
from smaclite_dsr.experiments.tables import (
    PAPER_COLUMNS,
    paper_references,
    paper_rows,
    paper_table,
    table_rows,
    write_csv,
    write_paper_table,
    write_table,
)


def write_report(settings: Sequence[Setting], folder: str | Path, title: str,
                 expected_seeds=None, notes: Sequence[str] = (), paper_table: bool = False,
                 metric: str | Sequence[str] | None = None) -> Path:
    """A report folder: learning curves and range choices per scenario, the results table, report.md;
    with `paper_table`, first the table in the form of the paper's Table 1 (see `paper_rows`), with a
    learning-curve figure per setting; where a scenario compares fixed ranges or sensing costs, the
    front of final performance against mean chosen range (`experiments.front`). `metric`: the test
    metric of tables and curves (default: win rate on combat maps, else return), or several: the first
    is the main one, each other gets its own curves, statistics and results rows (a study that
    compares return but reports win rate beside it). A rebuild removes what the folder's previous
    build wrote and this one does not (`remove_stale`)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    lines = [f"# {title}", ""] + [part for n in notes for part in (n, "")]  # each note a paragraph
    head = len(lines)  # the title and notes: what they link is the user's, not the report's
    embedded = []  # tables written as Markdown and shown inline (their CSV twins are linked)
    if paper_table:
        paper_lines, paper_md = paper_section(settings, folder, expected_seeds)
        lines += paper_lines
        embedded += [paper_md] if paper_md is not None else []
    all_rows, stat_rows, poi_rows = [], [], []
    chosen = [metric] if isinstance(metric, str) else list(metric or ())
    for scenario in dict.fromkeys(s.scenario for s in settings):
        group_ = [s for s in settings if s.scenario == scenario]
        scen_metric, *extra = chosen or [main_metric([r for s in group_ for r in s.runs])]
        rows = table_rows(group_, scen_metric, expected_seeds)
        all_rows += rows
        curves = figures.plot_curves(group_, scen_metric, folder / f"{scenario}_curves.png",
                                     references=paper_references(group_, scen_metric))
        choices = figures.plot_sight_choices(group_, folder / f"{scenario}_sight_ranges.png")
        lines += [f"## {scenario}", "", f"![learning curves]({curves.name})", ""]
        if choices is not None:
            lines += [f"![sight ranges chosen]({choices.name})", ""]
        for trainer_settings, name in by_trainer(group_, scenario):  # a front compares ranges within a learner
            front = front_rows(trainer_settings, scen_metric)
            if front:
                lines += front_section(front, folder, name)
        stat_lines, methods, pairs = statistics_section(group_, scen_metric, folder)
        lines += stat_lines
        stat_rows += methods
        poi_rows += pairs
        for sec_metric, heading, suffix in further_sections(scenario, scen_metric, extra):
            if not any(sec_metric in r.metrics for s in group_ for r in s.runs):
                continue
            all_rows += table_rows(group_, sec_metric, expected_seeds)
            sec_curves = figures.plot_curves(group_, sec_metric, folder / f"{scenario}{suffix}_curves.png",
                                             title=heading, references=paper_references(group_, sec_metric))
            lines += [f"### {heading}", "", f"![learning curves]({sec_curves.name})", ""]
            stat_lines, methods, pairs = statistics_section(group_, sec_metric, folder, suffix=suffix)
            lines += stat_lines
            stat_rows += methods
            poi_rows += pairs
    md_path, csv_path = write_table(all_rows, folder)
    embedded.append(md_path)
    lines += ["## Final results", "", md_path.read_text(), f"(also as [{csv_path.name}]({csv_path.name}))", ""]
    if stat_rows:
        write_csv(stat_rows, folder / "statistics.csv", empty_header="scenario")
        write_csv(poi_rows, folder / "improvement.csv", empty_header="scenario")
        lines += ["IQM intervals per method are in [statistics.csv](statistics.csv), probabilities of improvement "
                  "in [improvement.csv](improvement.csv).", ""]
    report = folder / "report.md"
    report.write_text("\n".join(lines))
    owned = {p.name for p in (report, *embedded)} | linked_files(lines[head:], folder)
    remove_stale(folder, owned)
    return report


OWNED = ".report-files"
"""In a report folder, the files its last build wrote, one path (relative to the folder) a line: a
rebuild removes those it no longer writes (a scenario or trainer gone, a figure renamed) and nothing
else, so a study's README, its records or a script beside them are never touched."""

LINK = re.compile(r"\]\(([^)\s]+)\)")
"""A Markdown link or image target: `[text](target)`, `![alt](target)`."""


def linked_files(lines: Sequence[str], folder: Path) -> set[str]:
    """The files inside `folder` that report lines link to (every figure and CSV a report writes is
    linked from report.md): paths relative to the folder."""
    root = folder.resolve()
    out = set()
    for target in LINK.findall("\n".join(lines)):
        path = (folder / target).resolve()
        if "://" not in target and path.is_file() and path.is_relative_to(root):
            out.add(path.relative_to(root).as_posix())
    return out


def remove_stale(folder: Path, owned: set[str]) -> None:
    """Remove the files the folder's previous build wrote (its `OWNED` list) that this build did not,
    with the sub-folders that leaves empty, and record `owned` as this build's. A folder without the
    list (a first build, or one made before the list existed) loses nothing."""
    root = folder.resolve()
    listing = folder / OWNED
    before = set(listing.read_text().splitlines()[1:]) if listing.is_file() else set()
    for rel in sorted(before - owned):
        path = (folder / rel).resolve()
        if not path.is_relative_to(root) or not path.is_file():
            continue  # gone already, or not a file of this folder: never followed out of it
        path.unlink()
        parent = path.parent
        while parent != root and not any(parent.iterdir()):
            parent.rmdir()
            parent = parent.parent
    listing.write_text("# written by smaclite-train report; a rebuild removes those it no longer writes\n"
                       + "".join(f"{rel}\n" for rel in sorted(owned)))


def improvement_pairs(methods: Sequence[str]) -> list[tuple[str, str]]:
    """(X, Y) for every DSR method X (a bandit choosing the range) and every other method Y of the same
    scenario and trainer that does not choose by DSR: fixed ranges, schedules, attention selection (CAMA);
    every per-type DSR method X against every shared-range DSR method Y; and every shared-range DSR
    method with another controller X (`+controller=rising`, ...) against every one with the paper's
    SW-UCB Y. Methods of different trainers are never paired: DSR is measured against the learner it
    runs on, not against another learner, nor across precisions. Every `+bf16` method X against its
    float32 twin Y (the same label without `+bf16`): P(bfloat16 > float32), the equivalence check. And
    every method of ours X against a reference
    implementation's run of the same trainer and range Y (`pymarlzooplus-qmix+sight=8`): P(ours > theirs)."""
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
    pairs = ([(x, y) for x in dsr for y in methods if y not in dsr] + [(x, y) for x in per_type for y in shared]
             + [(x, y) for x in other for y in paper])
    ours = [(x, y) for x, y in pairs if trainer_of(x) == trainer_of(y) and in_bfloat16(x) == in_bfloat16(y)]
    twins = [(x, y) for x in methods for y in methods if in_bfloat16(x) and without_bfloat16(x) == y]
    return (ours + [(x, y) for y in methods if reference_of(y) for x in methods if mirrors(x, reference_of(y)[1])]
            + twins)


def in_bfloat16(method: str) -> bool:
    """Whether a method's label carries the `+bf16` switch (bfloat16 products)."""
    return "bf16" in str(method).split("+")[1:]


def without_bfloat16(method: str) -> str:
    """The float32 twin of a `+bf16` method's label."""
    return "+".join(p for i, p in enumerate(str(method).split("+")) if i == 0 or p != "bf16")


def mirrors(ours: str, theirs: str) -> bool:
    """Whether our method `ours` runs what a reference's method `theirs` runs (its trainer, at its fixed
    range; ours may add switches such as +timeout_terminal): the pairs of a fidelity comparison."""
    if reference_of(ours):
        return False
    try:
        a, b = parse_method(ours), parse_method(theirs)
    except ValueError:
        return False
    return a.trainer == b.trainer and a.mode == b.mode == "fixed" and a.sight == b.sight


def by_trainer(settings: Sequence[Setting], scenario: str) -> list[tuple[list[Setting], str]]:
    """One scenario's settings split by trainer, each with the name its front's section and files take:
    the scenario's alone where it has one trainer, `<scenario>_<trainer>` where it has several."""
    trainers = list(dict.fromkeys(trainer_of(s.method) for s in settings))
    return [([s for s in settings if trainer_of(s.method) == t], scenario if len(trainers) == 1 else f"{scenario}_{t}")
            for t in trainers]


def further_sections(scenario: str, main: str, extra: Sequence[str]) -> list[tuple[str, str, str]]:
    """(metric, heading, file-name suffix) of each section after the main metric's: the further metrics
    asked for, then the generalisation twin of each (CAMA's test on larger teams), where it has one; the
    main metric's twin keeps its short names (`_gen`)."""
    out = [(m, f"{scenario}: {m.split('/')[-1]}", f"_{m.split('/')[-1]}") for m in extra]
    if main in GENERALISATION:
        out.append((GENERALISATION[main], f"{scenario} on its test sizes (generalisation)", "_gen"))
    twins = [GENERALISATION[m] for m in extra if m in GENERALISATION]
    return out + [(g, f"{scenario}: {g.split('/')[-1]} on its test sizes (generalisation)", f"_{g.split('/')[-1]}")
                  for g in twins]


GENERALISATION = {"test/win_rate": "test/gen_win_rate", "test/return_mean": "test/gen_return_mean"}
"""A main metric -> the same on a dynamic-team map's test sizes (`test_generalisation`)."""


def statistics_section(settings: Sequence[Setting], metric: str, folder: Path,
                       suffix: str = "") -> tuple[list[str], list[dict], list[dict]]:
    """Report lines, per-method rows and per-pair rows of one scenario's statistics (the final test
    value of each seed, as the results table), with the IQM, improvement and profile figures (their
    file names end in `suffix`)."""
    scores = {m: v for m, v in ((s.method, s.finals(metric)) for s in settings) if v.size}
    if not scores:
        return [], [], []
    unfinished = {s.method: s.unfinished(metric) for s in settings}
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
             "is marked so.", "", "| method | IQM [95% CI] | seeds |", "|---|---|--:|"]
    lines += [f"| {r['method']} | {stats.Interval(r['iqm'], r['iqm_low'], r['iqm_high'], r['seeds']).text()} | "
              f"{seeds_cell(r['seeds'], unfinished[r['method']])} |" for r in methods]
    lines += ["", f"![IQM]({iqm_png.name}) ![performance profiles]({profile_png.name})", ""]
    if pairs:
        poi_png = figures.plot_improvement(pairs, folder / f"{scenario}_improvement{suffix}.png",
                                           title=f"{scenario}: probability of improvement")
        lines += ["Probability of improvement P(X > Y): the chance that a seed of X ends above a seed of Y "
                  "(ties count half), with its 95% bootstrap interval; 0.5 is no difference.", "",
                  "| X | Y | P(X > Y) [95% CI] |", "|---|---|---|"]
        starred = [bool(unfinished[r["x"]] or unfinished[r["y"]]) for r in pairs]
        lines += [f"| {r['x']} | {r['y']} | {stats.Interval(r['p'], r['p_low'], r['p_high'], r['seeds']).text()}"
                  f"{' *' if star else ''} |" for r, star in zip(pairs, starred)]
        if any(starred):
            lines += ["", f"\\* {UNFINISHED_NOTE}"]
        lines += ["", f"![probability of improvement]({poi_png.name})", ""]
    early = {m: v for m, v in ((s.method, s.means_over_training(metric)) for s in settings) if v.size}
    early_rows = stats.method_rows(early)
    lines += [f"Mean {name} over training (each seed's test points after the first, averaged: the area under "
              "its learning curve; high for a method that learns early), IQM with 95% intervals:", "",
              "| method | IQM [95% CI] | seeds |", "|---|---|--:|"]
    lines += [f"| {r['method']} | {stats.Interval(r['iqm'], r['iqm_low'], r['iqm_high'], r['seeds']).text()} | "
              f"{seeds_cell(r['seeds'], unfinished[r['method']])} |" for r in early_rows]
    lines.append("")
    lines += plateau_lines(settings, metric)
    tag = {"scenario": scenario, "metric": name}
    rows = [{**tag, "score": "final", **r} for r in methods] + [{**tag, "score": "mean_over_training", **r}
                                                                  for r in early_rows]
    return lines, rows, [{**tag, **r} for r in pairs]


UNFINISHED_NOTE = ("a side holds runs that have not reached their t_max: their last test point stands in for "
                   "the final one, so the comparison is of unequal budgets until they finish.")


def seeds_cell(seeds: int, unfinished: int) -> str:
    """The seeds column of a statistics table: the count, and how many of them have not finished."""
    return f"{seeds} ({unfinished} unfinished)" if unfinished else f"{seeds}"


PLATEAU_WINDOW = 1_000_000
"""The plateau check's window: the slope of each curve over its last 1M env steps (half the run where a
run is shorter than 2M)."""


def plateau_lines(settings: Sequence[Setting], metric: str) -> list[str]:
    """Report lines of the plateau check: per method, the mean over seeds of each seed's slope over the
    window, with its bootstrap interval, and whether the curves still rise (interval above 0), fall, or
    show no clear trend (interval covering 0)."""
    rows = []
    for s in settings:
        window = min(PLATEAU_WINDOW, max((r.last_step for r in s.runs), default=0) // 2)
        values = s.tail_slopes(metric, window)
        if values.size:
            rows.append((s.method, window, stats.mean(values)))
    if not rows:
        return []
    name = metric.split("/")[-1]
    lines = [f"Plateau check: each seed's least-squares slope of its test {name} over the last env steps it ran "
             f"(the window: {PLATEAU_WINDOW:,}, or half the run where it is shorter), per 1M steps; the mean over "
             "seeds with its 95% bootstrap interval:", "",
             "| method | window | slope per 1M steps [95% CI] | seeds | curves |", "|---|--:|---|--:|---|"]
    for method, window, est in rows:
        verdict = ("too few seeds to say" if not est.meaningful else "still rising" if est.low > 0 else
                   "falling" if est.high < 0 else "no clear trend (the interval covers 0)")
        lines.append(f"| {method} | {window:,} | {est.text()} | {est.runs} | {verdict} |")
    return lines + [""]


def paper_section(settings: Sequence[Setting], folder: Path, expected=None) -> tuple[list[str], Path | None]:
    """Report lines: Table 1 (mean ± std over seeds of each seed's final test point; best in bold) and
    a learning-curve figure per setting, both columns with their std bands; and the table's Markdown
    file (None where no setting has the paper's form)."""
    rows = paper_rows(settings)
    if not rows:
        return [], None
    md_path, csv_path = write_paper_table(paper_table(rows, expected), folder)
    lines = ["## Table 1: without and with DSR", "",
             "Final test value (the last test point of each seed: return on LBF and RWARE, win rate on SMAC), "
             "mean ± std over seeds; the higher mean in bold. w/ DSR is SW-UCB over the paper's set ending at d. "
             "The last two columns are the paper's Table 1 (QMIX, 5 seeds), where it has the row.",
             "", md_path.read_text(), f"(also as [{csv_path.name}]({csv_path.name}))", "",
             "Learning curves per setting:", ""]
    for row in rows:
        cells = [row.cells[c] for c in PAPER_COLUMNS if c in row.cells]
        name = f"setting_{row.setting}_{row.trainer}.png".replace("/", "_")
        figures.plot_curves(cells, row.metric, folder / "settings" / name, title=f"{row.setting} ({row.trainer})",
                            references=paper_references(cells, row.metric))
        lines.append(f"- [{row.setting} ({row.trainer})](settings/{name})")
    return lines + [""], md_path


def write_sweep_report(root: str | Path, folder: str | Path | None = None, title: str | None = None,
                       notes: Sequence[str] = (), expected_seeds: int | None = None,
                       metric: str | Sequence[str] | None = None) -> Path:
    """The report of every run under `root`: settings a sweep asked for (its OUT/sweep_*.json) but that
    have no run are listed as missing; without a plan, `expected_seeds` (or the seeds found) is the
    count each setting should have."""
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
