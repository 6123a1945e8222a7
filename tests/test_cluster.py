"""Sweeps on a real Ray cluster: a head and two worker nodes on this machine, each started by
`ray start` (the commands of docs/experiments.md, "On a cluster") as its own raylet with its own CPUs,
the sweep submitted with --address from a driver on the head. A sweep's runs and records land in the
shared OUT and report as the local pool's; a driver stopped and started again skips and continues; a
worker node killed while it holds a run costs only a retry on the other node that continues from the
checkpoint and ends bit for bit as an uninterrupted run; a run whose retries are spent is recorded as
failed, and the next sweep continues it.

The nodes live in a network namespace of their own whose only interface is loopback (`unshare`), with
the drivers entered into it (`nsenter`). Ray takes 127.0.0.1 there as every node's address, where on
the machine's own network it would replace 127.0.0.1 by the routable address and listen on all
interfaces; and the namespace's own ports keep the test cluster apart from any other Ray on the
machine. Each test starts and stops its cluster, bounds every wait, and kills what it started even
when it fails. They are marked `cluster`: `python -m pytest -m "not cluster"` leaves them out.
"""
import json
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
import torch

from smaclite_dsr.experiments.runs import RunSpec
from smaclite_dsr.train import checkpoint
from smaclite_dsr.train.logger import read_metrics, read_sight_log

REPO = Path(__file__).resolve().parent.parent
TOKEN = "ray get-auth-token --generate"
HEAD = "ray start --head --port 6379 --num-cpus 0"
WORKER = "ray start --address HEAD:6379"
SWEEP = "smaclite-train sweep FILE --backend ray --address HEAD:6379 --out OUT"
"""The docs' commands (docs/experiments.md, "On a cluster"), HEAD being 127.0.0.1 here. The test adds
`--block` (so that each node is a process it owns), a temp dir of its own, and one CPU a worker node
(this machine's two cores hold three nodes): one run a node at a time."""
TINY = ("{hidden_dim: 8, batch_size: 2, buffer_size: 8, test_episodes: 2, test_parallel_envs: 2, "
        "test_interval: 100, log_interval: 100, save_interval: 100}")
LBF = "lbf-8x8-2p-2f-coop"


def _ray_bin(name: str) -> str:
    return str(Path(sys.executable).with_name(name))


class LoopbackCluster:
    """Ray nodes started by `ray start --block` in a network namespace with loopback only; `stop` ends
    every process they started (a node's `ray start --block` kills its own when it ends)."""

    def __init__(self):
        # a short root: Ray's socket paths under it must stay within the 107 characters of AF_UNIX
        self.root = Path(tempfile.mkdtemp(prefix="smaclite-ray-", dir="/tmp"))
        # Ray's token authentication, as on a real cluster: the docs' command, with this folder as its home
        subprocess.run([_ray_bin("ray"), *shlex.split(TOKEN)[1:]], env={**os.environ, "HOME": str(self.root)},
                       check=True, capture_output=True, timeout=120)
        self.env = {**os.environ, "RAY_AUTH_TOKEN_PATH": str(self.root / ".ray" / "auth_token"),
                    "RAY_USAGE_STATS_ENABLED": "0", "PYTHONUNBUFFERED": "1"}
        self.nodes: dict[str, subprocess.Popen] = {}
        try:
            self.holder = subprocess.Popen(["unshare", "--user", "--map-root-user", "--net", "sleep", "900"],
                                           stderr=subprocess.PIPE)
        except FileNotFoundError:
            pytest.skip("no unshare (util-linux) to give the test cluster a loopback-only network")
        time.sleep(0.2)
        up = subprocess.run(self.ns(["ip", "link", "set", "lo", "up"]), capture_output=True, text=True)
        if self.holder.poll() is not None or up.returncode != 0:
            err = (self.holder.stderr.read().decode() if self.holder.poll() is not None else "") + up.stderr
            self.stop()
            pytest.skip(f"no network namespace for the test cluster: {err.strip()}")

    def ns(self, cmd: list[str]) -> list[str]:
        return ["nsenter", "-t", str(self.holder.pid), "--user", "--net", "--preserve-credentials", *cmd]

    def start(self, name: str, command: str) -> subprocess.Popen:
        args = shlex.split(command.replace("HEAD", "127.0.0.1"))
        assert args[:2] == ["ray", "start"]
        extra = ["--block", "--disable-usage-stats"]
        if "--head" in args:
            extra += ["--temp-dir", str(self.root / "ray"), "--include-dashboard", "false"]
        else:
            extra += ["--num-cpus", "1"]
        log = open(self.root / f"{name}.log", "w")
        proc = subprocess.Popen(self.ns([_ray_bin("ray"), *args[1:], *extra]), stdout=log, stderr=subprocess.STDOUT,
                                env=self.env, start_new_session=True)
        self.nodes[name] = proc
        return proc

    def wait_started(self, names: list[str], deadline_s: float = 120.0) -> None:
        deadline = time.time() + deadline_s
        for name in names:
            log = self.root / f"{name}.log"
            while "Ray runtime started" not in log.read_text():
                if self.nodes[name].poll() is not None or time.time() > deadline:
                    raise AssertionError(f"node {name} did not start:\n{log.read_text()[-3000:]}")
                time.sleep(0.2)

    def raylet(self, name: str) -> int:
        """The pid of the node's raylet (a child of its `ray start --block`)."""
        for pid in _children(self.nodes[name].pid):
            if "/raylet/raylet " in _cmdline(pid):
                return pid
        raise AssertionError(f"node {name} has no raylet")

    def lose(self, name: str) -> None:
        """The node lost as when its machine goes down: its raylet killed, then every other process of
        the node, its workers among them. (A raylet killed alone leaves a busy worker, orphaned, to
        finish its run and report it straight to the driver, with no retry, before it sees its raylet
        gone.)"""
        tree = _descendants(self.nodes[name].pid)  # taken first: a raylet's workers outlive it, orphaned
        os.kill(self.raylet(name), signal.SIGKILL)
        for pid in [self.nodes[name].pid, *tree]:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        self.nodes[name].wait(timeout=30)

    def node_holding(self, run_dir: Path) -> str:
        """The worker node whose raylet runs the process that writes `run_dir` (named by its run.lock)."""
        pid = json.loads((run_dir / "run.lock").read_text())["pid"]
        parent = int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])  # Ray workers: raylet's
        for name in self.nodes:
            if self.nodes[name].poll() is None and self.raylet(name) == parent:
                return name
        raise AssertionError(f"the writer of {run_dir} (pid {pid}) runs under no node of the test cluster")

    def run(self, command: list[str], timeout: float, **kwargs) -> subprocess.CompletedProcess:
        return subprocess.run(self.ns(command), env=self.env, capture_output=True, text=True, timeout=timeout,
                              cwd=REPO, **kwargs)

    def popen(self, command: list[str], log: Path) -> subprocess.Popen:
        return subprocess.Popen(self.ns(command), env=self.env, stdout=subprocess.DEVNULL, stderr=open(log, "w"),
                                cwd=REPO)

    def stop(self) -> None:
        for proc in self.nodes.values():
            if proc.poll() is None:
                proc.terminate()  # ray start --block stops its node's processes
        for proc in self.nodes.values():
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                pass
        for proc in self.nodes.values():  # what a node left: its session's group (agents rename themselves)
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        for pid in _all_pids():  # and anything that left the group but names this cluster's folder
            if str(self.root) in _cmdline(pid):
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
        if self.holder.poll() is None:
            self.holder.kill()
        self.holder.wait()
        shutil.rmtree(self.root, ignore_errors=True)

    def ensure_workers(self, count: int) -> None:
        """At least `count` live worker nodes, starting new ones one at a time (nodes starting together on
        one host race for their socket names)."""
        while sum(1 for name, proc in self.nodes.items() if name != "head" and proc.poll() is None) < count:
            name = f"w{len(self.nodes)}"
            self.start(name, WORKER)
            self.wait_started([name])


def _all_pids() -> list[int]:
    return [int(p.name) for p in Path("/proc").iterdir() if p.name.isdigit()]


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _descendants(pid: int) -> list[int]:
    out, todo = [], [pid]
    while todo:
        kids = _children(todo.pop())
        out += kids
        todo += kids
    return out


def _children(pid: int) -> list[int]:
    try:
        return [int(c) for t in Path(f"/proc/{pid}/task").iterdir()
                for c in (t / "children").read_text().split()]
    except OSError:
        return []


EXPERIMENT = f"""\
name: two
seeds: 1
overrides: {TINY}
groups:
  - {{name: short, scenarios: [{LBF}], trainers: [qmix], variants: [sight=4], t_max: 100}}
  - {{name: long, scenarios: [{LBF}], trainers: [vdn], variants: [sight=4+dsr], t_max: 10000}}
"""
SHORT, LONG = RunSpec(LBF, "qmix+sight=4", 0, 100), RunSpec(LBF, "vdn+sight=4+dsr", 0, 10000)


@pytest.fixture(scope="module")
def experiment(tmp_path_factory):
    """The experiment file and the same sweep on the local pool (started at once, beside the cluster's
    start; `wait()` for its folder)."""
    root = tmp_path_factory.mktemp("experiment")
    (root / "two.yaml").write_text(EXPERIMENT)
    local = subprocess.Popen(sweep_command(root / "two.yaml", root / "local", "--workers", "2", backend="local"),
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, cwd=REPO, text=True)

    class Experiment:
        file = root / "two.yaml"

        @staticmethod
        def local_pool() -> Path:
            _, err = local.communicate(timeout=300)
            assert local.returncode == 0, err[-3000:]
            return root / "local"

    try:
        yield Experiment
    finally:
        if local.poll() is None:
            local.kill()
            local.wait()


@pytest.fixture(scope="module")
def cluster():
    pytest.importorskip("ray", reason="the cluster tests need ray (pip install -e '.[ray]')")
    c = LoopbackCluster()
    try:
        c.start("head", HEAD)
        c.wait_started(["head"])
        yield c
    finally:
        c.stop()


def sweep_command(file: Path, out: Path, *extra: str, backend: str = "ray") -> list[str]:
    args = shlex.split(SWEEP.replace("HEAD", "127.0.0.1").replace("FILE", str(file)).replace("OUT", str(out)))
    assert args[:2] == ["smaclite-train", "sweep"]
    if backend == "local":  # the same sweep on this machine's process pool
        args = [a for a in args if a not in ("--backend", "ray", "--address", "127.0.0.1:6379")]
    return [sys.executable, "-m", "smaclite_dsr.cli", *args[1:], *extra]


def wait_for(condition, what: str, timeout: float, proc: subprocess.Popen | None = None, log: Path | None = None):
    deadline = time.time() + timeout
    while not condition():
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"the sweep ended before {what}:\n{log.read_text()[-3000:] if log else ''}")
        if time.time() > deadline:
            raise AssertionError(f"no {what} within {timeout:.0f} s:\n{log.read_text()[-3000:] if log else ''}")
        time.sleep(0.05)


def freeze_writer(run_dir: Path) -> int:
    """Stop (SIGSTOP) the process that writes `run_dir`, named by its run.lock, and return its pid: a node
    about to be lost holds its run mid-way however fast the run steps, so the loss always interrupts it
    (a killed process's stop does not shield it from SIGKILL)."""
    try:
        pid = json.loads((run_dir / "run.lock").read_text())["pid"]
    except FileNotFoundError:
        raise AssertionError(f"{run_dir} finished before its node could be lost") from None
    os.kill(pid, signal.SIGSTOP)
    assert not (run_dir / "done.json").is_file(), f"{run_dir} finished before its node could be lost"
    return pid


def has_checkpoint(run_dir: Path) -> bool:
    return bool(list((run_dir / "checkpoints").glob("resume_*.pt.sha256")))  # a checksum: the file is whole


def same_run(a: Path, b: Path) -> None:
    """Two run folders with the same test points, sight choices and final weights, bit for bit."""
    assert read_metrics(a) == read_metrics(b) and len(read_metrics(a)) >= 3
    assert read_sight_log(a) == read_sight_log(b)
    x, y = (checkpoint.load_model(checkpoint.latest_model(r)) for r in (a, b))
    assert x["t_env"] == y["t_env"] and x["controller"] == y["controller"]
    for net, values in x["learner"].items():
        if isinstance(values, dict):
            for key, value in values.items():
                if isinstance(value, torch.Tensor):
                    assert torch.equal(value, y["learner"][net][key]), f"{net}.{key}"


def test_the_docs_commands_are_the_ones_the_tests_run():
    block = re.search(r"## On a cluster\n.*?```bash\n(.*?)```", (REPO / "docs" / "experiments.md").read_text(), re.S)
    lines = [line.split("#")[0].strip() for line in block.group(1).splitlines()]
    assert lines[:3] == [TOKEN, HEAD, WORKER]
    assert lines[3] == SWEEP.replace("FILE", "experiments/paper-table1.yaml").replace("OUT", "/shared/runs")


@pytest.mark.cluster
def test_a_sweep_on_three_nodes_reports_as_the_local_pool_and_a_restarted_driver_continues(cluster, experiment,
                                                                                         tmp_path):
    cluster.ensure_workers(2)
    short, long = SHORT.run_dir(tmp_path / "out"), LONG.run_dir(tmp_path / "out")
    # a GPU asked of a cluster without one is refused at once, naming the request and what the nodes
    # have (Ray would hold the tasks forever)
    refused = cluster.popen(sweep_command(experiment.file, tmp_path / "refused", "--gpus-per-run", "1"),
                            tmp_path / "refused.log")
    first = tmp_path / "first.log"
    driver = cluster.popen(sweep_command(experiment.file, tmp_path / "out", "--status-every", "1"), first)
    try:
        wait_for(lambda: (short / "done.json").is_file() and has_checkpoint(long), "finished short run and "
                 "checkpointed long one", 200, driver, first)
        driver.send_signal(signal.SIGINT)  # Ctrl-C on the driver, while the long run goes on
        driver.wait(timeout=60)
        assert refused.wait(timeout=120) == 2
    finally:
        for proc in (driver, refused):
            if proc.poll() is None:
                proc.kill()
    text = first.read_text()
    starts = dict(re.findall(r"start #\d+ (\S+) on node (\S+) ", text))
    assert set(starts) == {SHORT.name, LONG.name}, text[-3000:]
    assert len(set(starts.values())) == 2  # one run a node: each has the one CPU a run asks for
    assert re.search(r"running on 2 nodes, 0 queued: node \S+: #\d+ \S+ .* \| node \S+: #\d+ ", text), text[-3000:]
    assert not (long / "done.json").is_file()
    assert re.search(r"error: --cpus-per-run 1 --gpus-per-run 1: no node of the Ray cluster at 127.0.0.1:6379 has "
                     r"that much \(.*127.0.0.1: 1 CPU, 0 GPU.*\); ask for less", (tmp_path / "refused.log").read_text())

    again = cluster.run(sweep_command(experiment.file, tmp_path / "out"), timeout=300)
    assert again.returncode == 0, again.stderr[-3000:]
    assert re.search(rf"skipped +#0 {re.escape(SHORT.name)}", again.stderr), again.stderr[-3000:]
    assert re.search(rf"start #1 {re.escape(LONG.name)} on node \S+ \(partial, ", again.stderr)
    assert re.search(rf"resumed +#1 {re.escape(LONG.name)}", again.stderr)
    assert "two: 1 resumed, 1 skipped" in again.stderr

    local = experiment.local_pool()
    same_run(long, LONG.run_dir(local))
    for name in ("table1.csv", "results.csv", "statistics.csv", "results.md"):
        assert (tmp_path / "out" / "report" / name).read_text() == (local / "report" / name).read_text()


@pytest.mark.cluster
def test_a_lost_node_costs_a_retry_and_spent_retries_a_rerun(cluster, experiment, tmp_path):
    cluster.ensure_workers(2)
    folder = LONG.run_dir(tmp_path / "out")
    sweep = sweep_command(experiment.file, tmp_path / "out", "--only", "long")

    def checkpoints() -> list[int]:
        return sorted(int(p.name.split("_")[1].split(".")[0]) for p in (folder / "checkpoints").glob("resume_*.sha256"))

    # no retries left: a node lost mid-run fails the run, with Ray's reason; its checkpoint stays
    log = tmp_path / "spent.log"
    driver = cluster.popen(sweep + ["--retries", "0"], log)
    try:
        wait_for(lambda: checkpoints() and (folder / "run.lock").is_file(), "checkpoint", 150, driver, log)
        freeze_writer(folder)
        first = cluster.node_holding(folder)
        cluster.lose(first)
        assert driver.wait(timeout=180) == 1, log.read_text()[-3000:]
    finally:
        if driver.poll() is None:
            driver.kill()
    text = log.read_text()
    assert re.search(r"failed +#1 \S+ in 0s Ray task lost \(0 retries spent\): \w+: .*node", text), text[-3000:]
    plan = json.loads((tmp_path / "out" / "sweep_two.json").read_text())
    assert plan["runs"][0]["state"] == "failed" and "Ray task lost" in plan["runs"][0]["error"]
    cluster.ensure_workers(2)  # a node in its place

    # the next sweep continues the run; a node lost under it now costs a retry on another node, which
    # continues from the newer checkpoint
    lost_at = checkpoints()[-1]
    log = tmp_path / "lost.log"
    driver = cluster.popen(sweep, log)
    try:
        wait_for(lambda: checkpoints()[-1] > lost_at and (folder / "run.lock").is_file(), "newer checkpoint", 150,
                 driver, log)
        writer = freeze_writer(folder)
        second = cluster.node_holding(folder)
        cluster.lose(second)
        wait_for(lambda: not _alive(writer), "end of the lost node's worker", 30)
        assert driver.wait(timeout=180) == 0, log.read_text()[-3000:]
    finally:
        if driver.poll() is None:
            driver.kill()
    text = log.read_text()
    starts = re.findall(r"(start|retry) #1 \S+ on node (\S+) \((\w+),", text)
    assert [(verb, state) for verb, _, state in starts] == [("start", "partial"), ("retry", "partial")], text[-3000:]
    assert starts[0][1] != starts[1][1] and first != second
    assert re.search(r"resumed +#1 ", text) and "two: 1 resumed" in text

    same_run(folder, LONG.run_dir(experiment.local_pool()))  # bit for bit the uninterrupted run


FOUR = f"""\
name: four
seeds: 4
overrides: {TINY}
groups:
  - {{name: g, scenarios: [{LBF}], trainers: [vdn], variants: [sight=4], t_max: 3000}}
"""


@pytest.mark.cluster
def test_a_one_cpu_node_runs_one_run_at_a_time_and_a_lost_node_leaves_the_progress_lines(tmp_path):
    """A head and a worker of one CPU each, four runs of one CPU: no node ever runs two at once (by the
    runs' own start and end times and nodes, in the plan file), and once the driver sees the worker
    dead its lines never name it again."""
    pytest.importorskip("ray", reason="the cluster tests need ray (pip install -e '.[ray]')")
    (tmp_path / "four.yaml").write_text(FOUR)
    c = LoopbackCluster()
    try:
        c.start("head", HEAD.replace("--num-cpus 0", "--num-cpus 1"))
        c.wait_started(["head"])
        c.ensure_workers(1)
        out, log = tmp_path / "out", tmp_path / "four.log"
        driver = c.popen(sweep_command(tmp_path / "four.yaml", out, "--cpus-per-run", "1", "--status-every", "1"),
                         log)
        try:
            # two runs started, one on each node: lose the worker while its run is going
            wait_for(lambda: len(re.findall(r"\bstart #\d+ \S+ on node", log.read_text())) >= 2, "two starts", 200,
                     driver, log)
            holding = [d for d in (s.run_dir(out) for s in (RunSpec(LBF, "vdn+sight=4", k, 3000) for k in range(4)))
                       if (d / "run.lock").is_file() and c.node_holding(d) == "w1"]
            assert holding, log.read_text()[-3000:]
            freeze_writer(holding[0])
            c.lose("w1")
            assert driver.wait(timeout=400) == 0, log.read_text()[-3000:]
        finally:
            if driver.poll() is None:
                driver.kill()
    finally:
        c.stop()
    text = log.read_text()
    # the run on the lost node: retried elsewhere; from the driver's first sight of the loss (its
    # 'lost' line, or the retry's start when Ray moved the run before the driver saw the node dead)
    # no line names the dead node
    retry = re.search(r"retry #(\d+) \S+ on node (\S+)", text)
    assert retry, text[-3000:]
    dead = re.search(rf"start #{retry.group(1)} \S+ on node (\S+)", text).group(1)
    assert dead != retry.group(2)
    lost = re.search(rf"node {re.escape(dead)} lost: .* queued for a retry", text)
    seen = min(m.start() for m in (lost, retry) if m is not None)
    assert f"node {dead}:" not in text[seen:], text[-3000:]
    runs = json.loads((out / "sweep_four.json").read_text())["runs"]
    assert [r["state"] for r in runs].count("done") + [r["state"] for r in runs].count("resumed") == 4
    by_node: dict[str, list[tuple[float, float]]] = {}
    for r in runs:
        by_node.setdefault(r["node"], []).append((r["started"], r["ended"]))
    for node, spans in by_node.items():
        spans.sort()
        for (_, end), (start, _) in zip(spans, spans[1:]):
            assert start >= end, f"node {node} ran two runs at once: {spans}"
