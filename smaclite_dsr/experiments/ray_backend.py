"""The Ray backend of `run_all`: one training run per Ray task, every task writing its run folder
under the shared output folder (`pip install smaclite-dsr[ray]`).

    smaclite-train sweep experiments/paper-table1.yaml --backend ray --address auto --out /shared/runs

- `address` None starts a local Ray instance (or uses the one this process already started);
  `auto` or `ray://host:10001` joins a cluster. On a cluster, OUT must be a folder every node sees
  at the same path (NFS, a mounted bucket) and the package must be installed on every node.
- A task is `runner.execute` (1 CPU, one torch thread): it skips a finished run, continues a partial
  one from its checkpoint and reports a failure as a record, so a node lost mid-run is retried by Ray
  and the retry continues from the run's last checkpoint.
- Results come back in the specs' order, like the local pool's.
"""
from __future__ import annotations

from dataclasses import asdict
from pathlib import Path
from typing import Any, Callable

from smaclite_dsr.experiments.runs import RunSpec, SweepProgress

RETRIES = 2
"""Ray retries of a task whose worker or node died (a retry continues from the run's checkpoint)."""


def _import_ray():
    try:
        import ray
    except ImportError:
        raise ImportError("the Ray backend needs Ray: pip install 'smaclite-dsr[ray]' (or pip install 'ray[default]')"
                          ) from None
    return ray


def run_on_ray(specs: list[RunSpec], out: str | Path, address: str | None, progress: SweepProgress,
               execute: Callable[..., dict[str, Any]], results: str | Path | None = None) -> list[dict[str, Any]]:
    """Run every spec as its own Ray task, `execute(spec_dict, out, results)` (the runner's
    `execute_dict`); returns one record per spec, in the specs' order."""
    ray = _import_ray()
    started_here = False
    if not ray.is_initialized():
        kwargs: dict[str, Any] = {"address": address} if address else {}
        # the package must import on the workers: a local instance shares this interpreter's environment
        ray.init(**kwargs, include_dashboard=False, log_to_driver=False, logging_level="warning")
        started_here = True
    out = str(Path(out).resolve())  # the tasks' working folders differ from this one's
    results = None if results is None else str(Path(results).resolve())
    task = ray.remote(num_cpus=1, max_retries=RETRIES)(execute)
    try:
        refs = {}
        for i, spec in enumerate(specs):
            progress.start(spec, "queued")  # Ray starts it when a CPU is free
            refs[task.remote(asdict(spec), out, results)] = i
        records: dict[int, dict[str, Any]] = {}
        waiting = list(refs)
        while waiting:
            ready, waiting = ray.wait(waiting, num_returns=1)
            for ref in ready:
                i = refs[ref]
                try:
                    rec = ray.get(ref)
                except Exception as exc:  # noqa: BLE001 - a task lost for good (its retries spent)
                    rec = {"run": specs[i].name, "run_dir": str(specs[i].run_dir(out)), "state": "failed",
                           "error": f"Ray task failed: {type(exc).__name__}: {exc}", "seconds": 0.0}
                records[i] = rec
                progress.end(specs[i], rec)
        return [records[i] for i in range(len(specs))]
    finally:
        if started_here:
            ray.shutdown()

