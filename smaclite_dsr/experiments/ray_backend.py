"""The Ray backend of `run_all`: one training run per Ray task, every task writing its run folder
under the shared output folder (the `ray` extra: `pip install -e ".[ray]"` from a checkout;
docs/experiments.md, "On a cluster").

    smaclite-train sweep experiments/paper-table1.yaml --backend ray --address HEAD:6379 --out /shared/runs

- `address` None starts a local Ray instance (or uses the one this process already started);
  `HOST:PORT`, `auto` or `ray://host:10001` joins a cluster. On a cluster, OUT must be a folder every
  node sees at the same path (NFS, a mounted bucket) and the package must be installed on every node.
- A task asks for its `RunResources` (`--cpus-per-run`, `--gpus-per-run`); a request that no node of
  the cluster could meet is refused before anything is submitted (Ray would hold it forever).
- A task is `runner.execute`: it skips a finished run, continues a partial one from its checkpoint and
  reports a failure as a record. Before it, a run lock held on a machine that is no node of the
  cluster any more is cleared (`clear_lost_lock`: the lock alone cannot see another host's processes).
  A task whose worker or node dies is retried by Ray (`retries` times) on any node, and the retry
  continues from the run's last checkpoint; one whose retries are spent is recorded as failed with
  Ray's reason, and its checkpoints stay for the next sweep.
- Each task says on which node it starts (to a log held by an actor on the head, which the driver
  reads without consuming), so the progress lines show the runs of each node, and a retry where it went.
  The task sends its note without waiting for it: a Ray task blocked in `ray.get` lends its CPU to
  another task, so a node of N CPUs would run more than N runs at once. A node Ray reports dead is
  dropped from the progress lines at once, its runs shown as waiting for their retry.
- Each record says on which node (its id) the run ran, beside the start and end times the runner
  records, and the sweep's plan file keeps them: a node's runs can be checked never to overlap.
- Results come back in the specs' order, like the local pool's. Nothing outlives the driver: a driver
  stopped and started again submits afresh, and finished runs are skipped, partial ones continued.
"""
from __future__ import annotations

import socket
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any, Callable

from smaclite_dsr.experiments.resources import RETRIES, RunResources
from smaclite_dsr.experiments.runs import RunSpec, SweepProgress
from smaclite_dsr.train.run_lock import LOCK_FILE, read_holder
from smaclite_dsr.validate import ConfigError


def _import_ray():
    try:
        import ray
    except ImportError:
        raise ImportError("the Ray backend needs Ray: pip install -e '.[ray]' in the checkout, or the wheel with "
                          "[ray] (or pip install 'ray[default]')") from None
    return ray


def _task(execute: Callable[..., dict[str, Any]], spec: dict, out: str, results: str | None, resources: dict,
          notes, index: int) -> dict[str, Any]:
    """One run on a Ray worker: say where it starts (progress only, sent without waiting: a task that
    waits on `ray.get` gives its CPU to another task, and a lost note never fails the run), then run it."""
    import ray

    node = ray.get_runtime_context().get_node_id()
    try:
        notes.add.remote((index, node))
    except Exception:  # noqa: BLE001
        pass
    try:
        hosts = {n.get("NodeManagerHostname") for n in ray.nodes() if n.get("Alive")}
        run_dir = RunSpec(**{**spec, "sets": tuple(tuple(p) for p in spec["sets"])}).run_dir(out)
        clear_lost_lock(run_dir, hosts)
    except Exception:  # noqa: BLE001 - the run's own lock check still speaks
        pass
    return {**execute(spec, out, results, resources), "node": node}


class StartNotes:
    """The tasks' 'started on node X' notes in the order they came, held by an actor: tasks add, the
    driver reads what came since its last read. Reading removes nothing, so a read that fails (a
    node being lost can make an actor call fail) loses no note: the next read gets it."""

    def __init__(self):
        self.notes: list[tuple[int, str]] = []

    def add(self, note: tuple[int, str]) -> None:
        self.notes.append(note)

    def since(self, k: int) -> list[tuple[int, str]]:
        return self.notes[k:]


def clear_lost_lock(run_dir: Path, alive_hosts: set[str]) -> bool:
    """Remove the run's lock if a process on another machine holds it and that machine is no node of
    the cluster any more (a lost node's run, retried here): the run lock cannot see whether a process
    on another host lives, and would otherwise refuse the retry. Returns whether it removed one."""
    holder = read_holder(run_dir)
    if not holder or holder.get("host") in (socket.gethostname(), None) or holder.get("host") in alive_hosts:
        return False
    (Path(run_dir) / LOCK_FILE).unlink(missing_ok=True)
    return True


def fitting_nodes(resources: RunResources, nodes: list[dict]) -> list[dict]:
    """The alive nodes (as `ray.nodes()` lists them) whose totals can hold one task of `resources`."""
    return [n for n in nodes if n.get("Alive") and n["Resources"].get("CPU", 0) >= resources.cpus
            and n["Resources"].get("GPU", 0) >= resources.gpus]


def check_fits(resources: RunResources, nodes: list[dict], address: str | None) -> None:
    if not fitting_nodes(resources, nodes):
        have = "; ".join(f"{n['NodeManagerAddress']}: {n['Resources'].get('CPU', 0):g} CPU, "
                         f"{n['Resources'].get('GPU', 0):g} GPU" for n in nodes if n.get("Alive"))
        raise ConfigError(f"--cpus-per-run {resources.cpus} --gpus-per-run {resources.gpus:g}: no node of the Ray "
                          f"cluster at {address or 'this machine'} has that much ({have or 'no nodes'}); ask for "
                          "less, or start a node that has it")


class _Nodes:
    """Node ids to short labels, '<address>/<first 6 hex of the id>' (several nodes may share an address)."""

    def __init__(self, ray):
        self.ray, self.labels = ray, {}

    def label(self, node_id: str) -> str:
        if node_id not in self.labels:
            for n in self.ray.nodes():
                self.labels[n["NodeID"]] = f"{n.get('NodeName') or n['NodeManagerAddress']}/{n['NodeID'][:6]}"
        return self.labels.get(node_id, node_id[:6])


HEAD_RESOURCE = "node:__internal_head__"
"""The resource Ray gives the head node alone."""


def _start_notes(ray, nodes: list[dict]):
    """The `StartNotes` actor, taking no CPU from the runs, pinned to the head (whose loss ends the
    sweep anyway), so that losing a worker node loses no notes: on several nodes of one address (a
    test cluster, or a machine running several raylets) the driver's own node may be a worker's."""
    from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

    heads = [n["NodeID"] for n in nodes if n.get("Alive") and HEAD_RESOURCE in n["Resources"]]
    if heads:
        strategy = NodeAffinitySchedulingStrategy(heads[0], soft=False)
    else:
        strategy = NodeAffinitySchedulingStrategy(ray.get_runtime_context().get_node_id(), soft=True)
    return ray.remote(num_cpus=0)(StartNotes).options(scheduling_strategy=strategy).remote()


def dead_nodes(ray, node_ids: set[str]) -> list[str]:
    """Those of `node_ids` that Ray reports dead (none when it cannot answer now)."""
    try:
        alive = {n["NodeID"] for n in ray.nodes() if n.get("Alive")}
    except Exception:  # noqa: BLE001
        return []
    return sorted(node_ids - alive)


def _read_notes(ray, notes, seen: int) -> list[tuple[int, str]]:
    """The notes after the first `seen`; none when the actor cannot answer now (they stay for later)."""
    try:
        return ray.get(notes.since.remote(seen), timeout=10)
    except Exception:  # noqa: BLE001 - the actor lost or slow: only the progress lines lose their nodes
        return []


def run_on_ray(specs: list[RunSpec], out: str | Path, address: str | None, progress: SweepProgress,
               execute: Callable[..., dict[str, Any]], results: str | Path | None = None,
               resources: RunResources | None = None, retries: int = RETRIES) -> list[dict[str, Any]]:
    """Run every spec as its own Ray task, `execute(spec_dict, out, results, resources_dict)` (the
    runner's `execute_dict`); returns one record per spec, in the specs' order."""
    ray = _import_ray()
    resources = resources or RunResources()
    if retries < 0:
        raise ConfigError(f"--retries: expected a whole number >= 0, got {retries}")
    started_here = False
    if not ray.is_initialized():
        kwargs: dict[str, Any] = {"address": address} if address else {}
        # the package must import on the workers: a local instance shares this interpreter's environment
        ray.init(**kwargs, include_dashboard=False, log_to_driver=False, logging_level="warning")
        started_here = True
    out = str(Path(out).resolve())  # the tasks' working folders differ from this one's
    results = None if results is None else str(Path(results).resolve())
    waiting: list = []
    try:
        cluster = ray.nodes()
        check_fits(resources, cluster, address)
        notes, seen = _start_notes(ray, cluster), 0
        nodes = _Nodes(ray)
        task = ray.remote(max_retries=retries, **resources.ray_options())(_task)
        refs = {}
        for i, spec in enumerate(specs):
            progress.start(spec, "queued")  # Ray starts it when a node has the resources free
            refs[task.options(name=spec.name).remote(execute, asdict(spec), out, results, asdict(resources),
                                                     notes, i)] = i
        records: dict[int, dict[str, Any]] = {}
        where: dict[int, str] = {}  # a started run's node id, until it ends or its node is lost
        started: set[int] = set()
        waiting = list(refs)
        last_line = time.time()
        while waiting:
            ready, waiting = ray.wait(waiting, num_returns=1, timeout=1.0)
            for node_id in dead_nodes(ray, set(where.values())) if where else ():
                # Ray reports it dead (before a retry's note can move its runs): they wait for a retry
                lost = [i_ for i_, n in where.items() if n == node_id]
                progress.node_lost(nodes.label(node_id), [specs[i_] for i_ in lost])
                for i_ in lost:
                    del where[i_]
            new_notes = _read_notes(ray, notes, seen)
            seen += len(new_notes)
            for i, node_id in new_notes:
                if i in records:
                    continue
                verb = "retry" if i in started else "start"  # a second start: its first node or worker was lost
                started.add(i)
                where[i] = node_id
                progress.start(specs[i], verb, where=nodes.label(node_id))
            for ref in ready:
                i = refs[ref]
                try:
                    rec = ray.get(ref)
                except Exception as exc:  # noqa: BLE001 - a task lost for good (its retries spent)
                    reason = (str(exc).strip().splitlines() or [""])[0]
                    rec = {"run": specs[i].name, "run_dir": str(specs[i].run_dir(out)), "state": "failed",
                           "error": f"Ray task lost ({retries} retries spent): {type(exc).__name__}: {reason}",
                           "seconds": 0.0}
                records[i] = rec
                where.pop(i, None)
                progress.end(specs[i], rec)
            if time.time() - last_line >= progress.every_s and where:
                progress.running_on_nodes({i_: (specs[i_], nodes.label(n)) for i_, n in where.items()},
                                          queued=len(waiting) - len(where))
                last_line = time.time()
        return [records[i] for i in range(len(specs))]
    except BaseException:
        for ref in waiting:  # stopped (Ctrl-C) or broken: stop the runs still going; their checkpoints stay
            try:
                ray.cancel(ref, force=True)
            except Exception:  # noqa: BLE001
                pass
        raise
    finally:
        if started_here:
            ray.shutdown()
