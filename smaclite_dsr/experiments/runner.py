"""Running many training runs, resumably: each run is addressed by (scenario, method, seed, t_max)
and lives in OUT/<scenario>/<method>/seed<k>/.

- a finished run (its `done.json` records a t_max at least the one asked for) is skipped;
- a run killed mid-way (a `checkpoints/resume_<step>.pt`) continues from its last intact checkpoint;
- a run that raises is reported with its error, and the others go on.
The default backend is local processes (one `spawn`ed process per run, one torch thread each; a
worker killed from outside fails only its own run); `ray` runs one training run per Ray task against
a shared output folder (`pip install smaclite-dsr[ray]`).
"""
from __future__ import annotations

import json
import os
import shutil
import signal
import sys
import time
import traceback
from dataclasses import asdict, dataclass
from multiprocessing import get_context
from multiprocessing.connection import wait as connection_wait
from pathlib import Path
from typing import Any, Iterable

from smaclite_dsr.envs.combat import kernel_cache
from smaclite_dsr.scenario import scenario_label
from smaclite_dsr.experiments.methods import agent_unit_types, parse_method
from smaclite_dsr.experiments.ray_backend import run_on_ray
from smaclite_dsr.experiments.records import DONE_FILE, copy_record, is_finished
from smaclite_dsr.train import files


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
        return Path(out) / scenario_label(self.scenario) / self.method / f"seed{self.seed}"


def _kind(scenario: str) -> str:
    from smaclite_dsr.scenario import load_scenario

    try:
        return load_scenario(scenario).kind
    except ValueError:  # a bad scenario: its run reports the error
        return ""


def build_config(spec: RunSpec):
    """The run's resolved config: the method's trainer and modifiers, the spec's overrides and budget."""
    from smaclite_dsr.scenario import load_scenario
    from smaclite_dsr.train import config as config_mod
    from smaclite_dsr.train.loop import resolve_sight

    method = parse_method(spec.method)
    scen = load_scenario(spec.scenario)
    # the method owns mode, ranges, groups, controller and cost (over the settings); the constants come
    # from the settings (+ucb_c=, --set sight.ucb_c=, sight.progress_window, ...)
    sight = {f"sight.{k}": v for k, v in method.sight_items(scen.kind, scen.sight_range, agent_unit_types(scen)).items()}
    cfg = config_mod.resolve_config(spec.scenario, method.trainer, {**method.sets, **dict(spec.sets)},
                                    {"seed": spec.seed, "t_max": spec.t_max, **sight}, f"method {spec.method!r}")
    return resolve_sight(cfg)


def run_state(spec: RunSpec, out: str | Path, results: str | Path | None = None) -> str:
    """'done' (finished in `out`, or its record in `results`), 'partial' (a checkpoint to continue
    from) or 'new'."""
    from smaclite_dsr.train.checkpoint import has_resume

    run_dir = spec.run_dir(out)
    if is_finished(run_dir, spec.t_max) or (results is not None and is_finished(spec.run_dir(results), spec.t_max)):
        return "done"
    if has_resume(run_dir) and (run_dir / "config.yaml").is_file():
        return "partial"
    return "new"


def execute(spec: RunSpec, out: str | Path, results: str | Path | None = None) -> dict[str, Any]:
    """Run (or continue, or skip) one training run; never raises: failures come back as a record.
    With `results`, a run whose record is there is skipped, and a finished run's record is copied there
    (`experiments.records`)."""
    from smaclite_dsr.train import config as config_mod
    from smaclite_dsr.train.loop import train
    from smaclite_dsr.train.run_lock import check_free

    t0 = time.time()
    run_dir = spec.run_dir(out)
    record: dict[str, Any] = {"run": spec.name, "run_dir": str(run_dir)}
    try:
        check_free(run_dir)  # another sweep writing this run: neither delete nor join it
        state = run_state(spec, out, results)
        if state == "done":
            keep_record(spec, out, results)
            return {**record, "state": "skipped", "seconds": 0.0}
        if state == "partial":
            cfg = config_mod.replace(config_mod.load_run_config(run_dir), t_max=spec.t_max)
        else:
            cfg = build_config(spec)
            if run_dir.exists():
                shutil.rmtree(run_dir)  # a run that died before its first checkpoint starts over
        result = train(cfg, run_dir, resume=state == "partial", progress=False)
        files.write_atomic([(run_dir / DONE_FILE, json.dumps({"t_max": spec.t_max, "result": result}, indent=1).encode())])
        keep_record(spec, out, results)
        return {**record, "state": "resumed" if state == "partial" else "done", "result": result,
                "seconds": time.time() - t0}
    except BaseException as exc:  # noqa: BLE001 - a failed run is reported, not fatal to the others
        if isinstance(exc, KeyboardInterrupt):
            raise
        return {**record, "state": "failed", "error": f"{type(exc).__name__}: {exc}",
                "traceback": traceback.format_exc(), "seconds": time.time() - t0}


def keep_record(spec: RunSpec, out: str | Path, results: str | Path | None) -> None:
    """Copy a run finished in `out` to `results` unless its record is there already."""
    if results is None or is_finished(spec.run_dir(results), spec.t_max):
        return
    if is_finished(spec.run_dir(out), spec.t_max):
        copy_record(spec.run_dir(out), spec.run_dir(results))


def execute_dict(spec: dict, out: str, results: str | None = None) -> dict[str, Any]:
    return execute(RunSpec(**{**spec, "sets": tuple(tuple(p) for p in spec["sets"])}), out, results)


def live_status(run_dir: Path, t_max: int) -> str:
    """'40,000/100,000 test return 0.412' from a running run's metrics.jsonl (its last whole line)."""
    path = run_dir / "metrics.jsonl"
    last = None
    if path.is_file():
        for line in reversed(path.read_text().splitlines()):
            try:
                last = json.loads(line)
                break
            except json.JSONDecodeError:  # a line being written
                continue
    if last is None:
        return "starting"
    value = (f"win {last['test/win_rate']:.2f}" if "test/win_rate" in last
             else f"return {last.get('test/return_mean', float('nan')):.3f}")
    return f"{int(last['step']):,}/{t_max:,} test {value}"


class Progress:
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

    def start(self, spec: RunSpec, verb: str = "start") -> None:
        print(f"[{self.finished}/{self.total}] {verb} {self.label(spec)}{spec.name} ({run_state(spec, self.out, self.results)}, "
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
        print(f"[{self.finished}/{self.total}] {rec['state']:<8} {self.label(spec)}{spec.name} in {rec['seconds']:.0f}s {detail} "
              f"| eta {eta_text}", file=self.stream, flush=True)


def run_all(specs: Iterable[RunSpec], out: str | Path, workers: int | None = None, backend: str = "local",
            address: str | None = None, stream=None, labels: dict[str, str] | None = None,
            results: str | Path | None = None) -> list[dict[str, Any]]:
    """Run every spec (skipping finished ones, continuing partial ones); returns one record per spec,
    in the specs' order. `labels`: run name -> a label for its progress lines (a sweep's index).
    `results`: a folder of records (see `execute`)."""
    specs = list(specs)
    if backend not in ("local", "ray"):
        raise ValueError(f"backend must be 'local' or 'ray', got {backend!r}")
    progress = Progress(specs, out, stream, labels, results=results)
    if backend == "local" and any(_kind(scenario) in kernel_cache.KINDS for scenario in {s.scenario for s in specs}):
        kernel_cache.compile_with_notice(progress.stream)  # once here, so the workers load the cache rather than each compile
    records: dict[int, dict[str, Any]] = {}
    for i, spec in enumerate(specs):  # finished runs are skipped here, without starting a worker
        if run_state(spec, out, results) == "done":
            keep_record(spec, out, results)
            records[i] = {"run": spec.name, "run_dir": str(spec.run_dir(out)), "state": "skipped", "seconds": 0.0}
            progress.end(spec, records[i])
    pending = [(i, spec) for i, spec in enumerate(specs) if i not in records]
    if backend == "ray" and pending:
        for (i, _), rec in zip(pending, run_on_ray([spec for _, spec in pending], out, address, progress, execute_dict, results)):
            records[i] = rec
    if backend == "local" and pending:
        _run_local(specs, pending, records, out, max(1, workers or os.cpu_count() or 1), progress, results)
    return [records[i] for i in range(len(specs))]


def _worker(spec: dict, out: str, results: str | None, conn) -> None:
    """A run in its own process: its record goes back through `conn` (a pipe only it writes)."""
    conn.send(execute_dict(spec, out, results))
    conn.close()


def _died(code: int | None) -> str:
    if code is not None and code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f"signal {-code}"
        return f"worker died: killed by {name}"
    return f"worker died: exit code {code} without a result"


def _run_local(specs: list[RunSpec], pending: list[tuple[int, RunSpec]], records: dict[int, dict[str, Any]],
               out: str | Path, workers: int, progress: Progress, results_dir: str | Path | None = None) -> None:
    """At most `workers` runs at a time, each in its own `spawn`ed process with its own pipe. A process
    that dies without a record (kill -9, out of memory) fails only its own run (its checkpoints stay:
    the next sweep continues it); the others run on. (A `ProcessPoolExecutor` breaks as a whole and
    fails every run it holds.)"""
    ctx = get_context("spawn")
    running: dict[int, tuple[Any, Any, int]] = {}  # sentinel -> (process, reading end, spec index)
    results: dict[int, dict[str, Any]] = {}
    try:
        while pending or running:
            while pending and len(running) < workers:
                i, spec = pending.pop(0)
                reader, writer = ctx.Pipe(duplex=False)
                proc = ctx.Process(target=_worker, args=(asdict(spec), str(out), None if results_dir is None else str(results_dir), writer), daemon=False)
                progress.start(spec)
                proc.start()
                writer.close()  # the child holds the writing end: EOF on the reader when it dies
                running[proc.sentinel] = (proc, reader, i)
            readers = {reader: i for _, reader, i in running.values() if i not in results}
            ready_list = connection_wait([*running, *readers], timeout=progress.every_s)
            if not ready_list:  # nothing ended for a while: say where the running runs are
                progress.running([specs[i] for _, _, i in running.values()])
            for ready in ready_list:
                if ready in readers:  # read a record as soon as it comes (a large one would block the child)
                    try:
                        results[readers[ready]] = ready.recv()
                    except (EOFError, OSError):
                        pass
                    continue
                proc, reader, i = running.pop(ready)
                proc.join()
                if i not in results and reader.poll():
                    try:
                        results[i] = reader.recv()
                    except (EOFError, OSError):
                        pass
                reader.close()
                rec = results.pop(i, None) or {"run": specs[i].name, "run_dir": str(specs[i].run_dir(out)),
                                                "state": "failed", "error": _died(proc.exitcode), "seconds": 0.0}
                records[i] = rec
                progress.end(specs[i], rec)
    finally:
        for proc, reader, _ in running.values():  # interrupted: stop the runs still going
            proc.terminate()
            proc.join()
            reader.close()


def summary_line(records: list[dict[str, Any]]) -> str:
    counts: dict[str, int] = {}
    for r in records:
        counts[r["state"]] = counts.get(r["state"], 0) + 1
    return ", ".join(f"{n} {state}" for state, n in sorted(counts.items()))

