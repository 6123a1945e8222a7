"""Running many training runs, resumably: each run is addressed by (scenario, method, seed, t_max)
and lives in OUT/<scenario>/<method>/seed<k>/.

- a finished run (its `done.json` records a t_max at least the one asked for) is skipped;
- a run killed mid-way (a `checkpoints/resume_<step>.pt`) continues from its last intact checkpoint;
- a run that raises is reported with its error, and the others go on.
The default backend is local processes (one `spawn`ed process per run, as many torch threads as the
run's `RunResources` give it CPUs; a worker killed from outside fails only its own run); `ray` runs one
training run per Ray task, on any node of a cluster, against a shared output folder
(the `ray` extra: `pip install -e ".[ray]"` from a checkout).
"""
from __future__ import annotations

import json
import os
import shutil
import signal
import time
import traceback
from dataclasses import asdict
from multiprocessing import get_context
from multiprocessing.connection import wait as connection_wait
from pathlib import Path
from typing import Any, Iterable

from smaclite_dsr.envs.combat import kernel_cache
from smaclite_dsr.experiments.ray_backend import run_on_ray
from smaclite_dsr.experiments.records import DONE_FILE, copy_record, is_finished
from smaclite_dsr.experiments.resources import RETRIES, RunResources
from smaclite_dsr.experiments.runs import RunSpec, SweepProgress, run_state, spec_config
from smaclite_dsr.scenario import load_scenario
from smaclite_dsr.train import config as config_mod
from smaclite_dsr.train import files
from smaclite_dsr.train.loop import resolve_sight, train
from smaclite_dsr.train.run_lock import check_free
from smaclite_dsr.validate import ConfigError


def _kind(scenario: str) -> str:
    try:
        return load_scenario(scenario).kind
    except ValueError:  # a bad scenario: its run reports the error
        return ""


def build_config(spec: RunSpec):
    """The run's config (`runs.spec_config`) with its sight set resolved against its env (`resolve_sight`)."""
    return resolve_sight(spec_config(spec))


RESUMABLE = ("t_max", "torch_threads", "device")
"""Settings a continued run takes from the sweep that continues it (its budget; its threads and device,
from the resources its task is given), so no drift."""


def config_drift(spec: RunSpec, out: str | Path) -> list[str]:
    """Settings in which an existing run folder differs from what the sweep asks for (RESUMABLE aside):
    such a run is kept (skipped or continued) as it is, so say so."""
    run_dir = spec.run_dir(out)
    if not (run_dir / "config.yaml").is_file():
        return []
    try:
        old = config_mod.load_run_config(run_dir).to_dict()
        new = build_config(spec).to_dict()
    except (ConfigError, ValueError):
        return []
    diffs = []
    for key in sorted(set(old) | set(new)):
        if key in RESUMABLE or old.get(key) == new.get(key):
            continue
        diffs.append(f"{key}: {old.get(key)!r} there, {new.get(key)!r} asked")
    return diffs


def execute(spec: RunSpec, out: str | Path, results: str | Path | None = None,
            resources: RunResources | None = None) -> dict[str, Any]:
    """Run (or continue, or skip) one training run; never raises: failures come back as a record.
    With `results`, a run whose record is there is skipped, and a finished run's record is copied there
    (`experiments.records`). With `resources`, the run trains with their threads and device (a resumed
    run with those of the task that resumes it)."""
    t0 = time.time()
    run_dir = spec.run_dir(out)
    record: dict[str, Any] = {"run": spec.name, "run_dir": str(run_dir), "started": t0}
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
        if resources is not None:
            cfg = resources.apply(cfg)
        result = train(cfg, run_dir, resume=state == "partial", progress=False)
        files.write_atomic([(run_dir / DONE_FILE,
                             json.dumps({"t_max": spec.t_max, "result": result}, indent=1).encode())])
        keep_record(spec, out, results)
        ended = time.time()
        return {**record, "state": "resumed" if state == "partial" else "done", "result": result,
                "seconds": ended - t0, "ended": ended}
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


def execute_dict(spec: dict, out: str, results: str | None = None, resources: dict | None = None) -> dict[str, Any]:
    """`execute` on plain values, as a worker process or a Ray task receives them."""
    return execute(RunSpec(**{**spec, "sets": tuple(tuple(p) for p in spec["sets"])}), out, results,
                   None if resources is None else RunResources(**resources))


def run_all(specs: Iterable[RunSpec], out: str | Path, workers: int | None = None, backend: str = "local",
            address: str | None = None, stream=None, labels: dict[str, str] | None = None,
            results: str | Path | None = None, resources: RunResources | None = None,
            retries: int = RETRIES, status_every: float = 20.0) -> list[dict[str, Any]]:
    """Run every spec (skipping finished ones, continuing partial ones); returns one record per spec,
    in the specs' order. `labels`: run name -> a label for its progress lines (a sweep's index).
    `results`: a folder of records (see `execute`). `resources`: what each run is given (None: each
    trains as its config says, the local pool running the CPU count at a time). `retries`: Ray's retries
    of a run whose node or worker was lost. `status_every`: seconds between the lines of running runs."""
    specs = list(specs)
    if backend not in ("local", "ray"):
        raise ValueError(f"backend must be 'local' or 'ray', got {backend!r}")
    if backend == "local" and resources is not None and resources.gpus:
        raise ConfigError(f"--gpus-per-run {resources.gpus:g}: GPUs are a Ray resource (--backend ray); on the "
                          "local pool, --set device=cuda trains every run on this machine's GPU")
    progress = SweepProgress(specs, out, stream, labels, every_s=status_every, results=results)
    if backend == "local" and any(_kind(scenario) in kernel_cache.KINDS for scenario in {s.scenario for s in specs}):
        # once here, so the workers load the cache rather than each compile
        kernel_cache.compile_with_notice(progress.stream)
    records: dict[int, dict[str, Any]] = {}
    for i, spec in enumerate(specs):  # finished runs are skipped here, without starting a worker
        if run_state(spec, out, results) == "done":
            keep_record(spec, out, results)
            records[i] = {"run": spec.name, "run_dir": str(spec.run_dir(out)), "state": "skipped", "seconds": 0.0}
            progress.end(spec, records[i])
    pending = [(i, spec) for i, spec in enumerate(specs) if i not in records]
    if backend == "ray" and pending:
        for (i, _), rec in zip(pending, run_on_ray([spec for _, spec in pending], out, address, progress,
                                                   execute_dict, results, resources, retries)):
            records[i] = rec
    if backend == "local" and pending:
        cpus = resources.cpus if resources is not None else 1
        _run_local(specs, pending, records, out, max(1, workers or (os.cpu_count() or 1) // cpus), progress,
                   results, resources)
    return [records[i] for i in range(len(specs))]


def _worker(spec: dict, out: str, results: str | None, resources: dict | None, conn) -> None:
    """A run in its own process: its record goes back through `conn` (a pipe only it writes)."""
    conn.send(execute_dict(spec, out, results, resources))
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
               out: str | Path, workers: int, progress: SweepProgress, results_dir: str | Path | None = None,
               resources: RunResources | None = None) -> None:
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
                proc = ctx.Process(target=_worker, args=(asdict(spec), str(out),
                                                         None if results_dir is None else str(results_dir),
                                                         None if resources is None else asdict(resources), writer),
                                   daemon=False)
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

