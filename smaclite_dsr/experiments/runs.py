"""One run of a sweep as the runner and its backends (local pool, Ray) see it: its address
(`RunSpec`: scenario, method, seed, t_max; its folder OUT/<scenario>/<method>/seed<k>/), its state on
disk (`run_state`) and the progress lines of a set of them (`SweepProgress`).
"""
from __future__ import annotations

import sys
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from smaclite_dsr.experiments.methods import SWITCHES, agent_unit_types, parse_method
from smaclite_dsr.experiments.records import is_finished
from smaclite_dsr.output_paths import under
from smaclite_dsr.scenario import load_scenario, scenario_label
from smaclite_dsr.train import config as config_mod
from smaclite_dsr.train.checkpoint_files import has_resume
from smaclite_dsr.train.logger import read_metrics


@dataclass(frozen=True)
class RunSpec:
    scenario: str
    method: str
    seed: int
    t_max: int
    sets: tuple[tuple[str, Any], ...] = ()
    """Extra `--set` overrides, as (key, value) pairs."""

    @property
    def name(self) -> str:
        return f"{scenario_label(self.scenario)}/{self.method}/seed{self.seed}"

    def run_dir(self, out: str | Path) -> Path:
        """OUT/<scenario>/<method>/seed<k>, each name one folder name (else a ValueError naming it)."""
        return under(out, scenario_label(self.scenario), self.method, f"seed{self.seed}", what="a run folder's name")


def spec_config(spec: RunSpec):
    """The run's config, checked (no env built, no torch): the method's trainer and modifiers, the spec's
    overrides and budget; its sight set meets the env in `runner.build_config`."""
    method = parse_method(spec.method)
    scen = load_scenario(spec.scenario)
    # the method owns mode, ranges, groups, controller and cost (over the settings); the constants come
    # from the settings (+ucb_c=, --set sight.ucb_c=, sight.progress_window, ...)
    sight = {f"sight.{k}": v
             for k, v in method.sight_items(scen.kind, scen.sight_range, agent_unit_types(scen)).items()}
    origins = {key: f"method {spec.method!r} (+{switch} sets {key})" for switch, keys in SWITCHES.items()
               if switch in spec.method.split("+")[1:] for key in keys if key not in dict(spec.sets)}
    return config_mod.resolve_config(spec.scenario, method.trainer, {**method.sets, **dict(spec.sets)},
                                     {"seed": spec.seed, "t_max": spec.t_max, **sight}, f"method {spec.method!r}",
                                     origins)


def run_state(spec: RunSpec, out: str | Path, results: str | Path | None = None) -> str:
    """'done' (finished in `out`, or its record in `results`), 'partial' (a checkpoint to continue
    from) or 'new'."""
    run_dir = spec.run_dir(out)
    if is_finished(run_dir, spec.t_max) or (results is not None and is_finished(spec.run_dir(results), spec.t_max)):
        return "done"
    if has_resume(run_dir) and (run_dir / "config.yaml").is_file():
        return "partial"
    return "new"


def live_status(run_dir: Path, t_max: int) -> str:
    """'40,000/100,000 test return 0.412' from a running run's metrics.jsonl (its last whole line)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a torn last line is the one being written now
            points = read_metrics(run_dir)
    except ValueError:  # a damaged line: a status line is no place for its error, nor a reason to stop
        return "metrics.jsonl unreadable"
    if not points:
        return "starting"
    last = points[-1]
    value = (f"win {last['test/win_rate']:.2f}" if "test/win_rate" in last
             else f"return {last.get('test/return_mean', float('nan')):.3f}")
    return f"{int(last['step']):,}/{t_max:,} test {value}"


class SweepProgress:
    """One line per run as it starts and ends, with the state, the run's time and an ETA; while runs are
    going, every `every_s` seconds a line with each running run's last test point."""

    def __init__(self, specs: list[RunSpec], out: str | Path, stream=None, labels: dict[str, str] | None = None,
                 every_s: float = 20.0, results: str | Path | None = None):
        self.results = results
        self.labels = dict(labels or {})
        """run name -> a label printed before it (a sweep's '#12': the run's index in its grid)"""
        self.total = len(specs)
        self.steps_left = sum(s.t_max for s in specs)
        self.stream = sys.stderr if stream is None else stream  # looked up now: a test may swap sys.stderr
        self.t0, self.done_steps, self.finished = time.time(), 0, 0
        self.out = out
        self.every_s = every_s

    def running(self, specs: list[RunSpec]) -> None:
        parts = [f"{self.label(s)}{s.name} {live_status(s.run_dir(self.out), s.t_max)}" for s in specs]
        print(f"[{self.finished}/{self.total}] running: " + " | ".join(parts), file=self.stream, flush=True)

    def label(self, spec: RunSpec) -> str:
        return f"{self.labels[spec.name]} " if spec.name in self.labels else ""

    def running_on_nodes(self, running: dict[int, tuple[RunSpec, str]], queued: int = 0) -> None:
        """Ray's form of `running`: the running runs grouped by the node each runs on."""
        by_node: dict[str, list[RunSpec]] = {}
        for spec, node in running.values():
            by_node.setdefault(node, []).append(spec)
        parts = [f"node {node}: " + ", ".join(f"{self.label(s)}{s.name} {live_status(s.run_dir(self.out), s.t_max)}"
                                               for s in specs) for node, specs in sorted(by_node.items())]
        print(f"[{self.finished}/{self.total}] running on {len(by_node)} node{'s' if len(by_node) != 1 else ''}, "
              f"{queued} queued: " + " | ".join(parts), file=self.stream, flush=True)

    def node_lost(self, node: str, specs: list[RunSpec]) -> None:
        """Ray reports `node` dead: the runs it held wait for their retry on another node."""
        runs = ", ".join(f"{self.label(s)}{s.name}" for s in specs)
        print(f"[{self.finished}/{self.total}] node {node} lost: {runs} queued for a retry", file=self.stream,
              flush=True)

    def start(self, spec: RunSpec, verb: str = "start", where: str | None = None) -> None:
        """`where`: the node a Ray task started on."""
        on = f" on node {where}" if where else ""
        print(f"[{self.finished}/{self.total}] {verb} {self.label(spec)}{spec.name}{on} "
              f"({run_state(spec, self.out, self.results)}, "
              f"t_max {spec.t_max:,})",
              file=self.stream, flush=True)

    def end(self, spec: RunSpec, rec: dict[str, Any]) -> None:
        self.finished += 1
        self.steps_left -= spec.t_max
        if rec["state"] != "skipped":
            self.done_steps += spec.t_max
        rate = self.done_steps / max(time.time() - self.t0, 1e-9)
        eta = self.steps_left / rate if rate > 0 else float("nan")
        detail = rec.get("error", "")
        if "result" in rec:
            r = rec["result"]
            detail = (f"win rate {r['test/win_rate']:.3f}" if "test/win_rate" in r
                      else f"return {r.get('test/return_mean', float('nan')):.3f}")
        eta_text = f"{eta / 60:.1f} min" if eta == eta else "-"
        print(f"[{self.finished}/{self.total}] {rec['state']:<8} {self.label(spec)}{spec.name} "
              f"in {rec['seconds']:.0f}s {detail} "
              f"| eta {eta_text}", file=self.stream, flush=True)
