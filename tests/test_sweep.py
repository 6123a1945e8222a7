"""Experiment sweeps: grid expansion, selection and scaling; resuming a killed run and skipping finished
ones on the local pool; failures that do not stop a sweep; the Ray backend; the Table-1 report on
runs with known numbers. (tests/test_experiments.py covers methods, `execute` and `compare`.)"""
import io
import json
import os
import re
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from smaclite_dsr.cli import main as cli_main
from smaclite_dsr.experiments import experiment_file, runner, sweep
from smaclite_dsr.experiments.records import discover
from smaclite_dsr.experiments.runner import run_all
from smaclite_dsr.experiments.runs import RunSpec, run_state
from smaclite_dsr.experiments.settings import group
from smaclite_dsr.experiments.tables import paper_rows, paper_table
from smaclite_dsr.validate import ConfigError

TINY = {"hidden_dim": 8, "batch_size": 2, "buffer_size": 8, "test_episodes": 4, "test_interval": 200,
        "save_interval": 200, "log_interval": 200, "test_parallel_envs": 2}
LBF = "lbf-8x8-2p-2f-coop"
REPO = Path(__file__).resolve().parent.parent


def write_file(tmp_path, text, name="exp.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


GRID = """
    name: grid
    seeds: 2
    overrides: {test_episodes: 4}
    groups:
      - name: lbf
        scenarios: [lbf-8x8-2p-2f-coop, lbf-10x10-4p-2f]
        trainers: [qmix, vdn]
        variants: [sight=6, sight=6+dsr]
        t_max: 100000
        overrides: {test_interval: 20000}
      - name: smac
        scenarios: [5m_vs_6m]
        trainers: [qmix]
        variants: [default, "schedule=3,6,9"]
        seeds: [7]
"""


def test_grid_expands_in_order_with_indices_scaling_and_selection(tmp_path):
    exp = experiment_file.load_experiment(write_file(tmp_path, GRID))
    runs = sweep.expand(exp)
    assert len(runs) == 2 * 2 * 2 * 2 + 2 and [r.index for r in runs] == list(range(18))
    names = [r.name for r in runs]
    assert names[:5] == ["lbf-8x8-2p-2f-coop/qmix+sight=6/seed0", "lbf-8x8-2p-2f-coop/qmix+sight=6/seed1",
                         "lbf-8x8-2p-2f-coop/qmix+sight=6+dsr/seed0", "lbf-8x8-2p-2f-coop/qmix+sight=6+dsr/seed1",
                         "lbf-8x8-2p-2f-coop/vdn+sight=6/seed0"]
    assert names[-2:] == ["5m_vs_6m/qmix/seed7", "5m_vs_6m/qmix+schedule=3,6,9/seed7"]
    assert names == [r.name for r in sweep.expand(exp)]  # deterministic
    first, smac = runs[0].spec, runs[-1].spec
    assert first.t_max == 100000 and dict(first.sets) == {"test_episodes": 4, "test_interval": 20000}
    assert smac.t_max == 2050000  # no t_max in the group: the trainer file's for the kind

    # --scale: the budget and the step-counted settings, not the ones given on the command line
    scaled = sweep.expand(exp, scale=0.01, sets={"test_episodes": 2, "log_interval": 500})
    dsr = dict(scaled[2].spec.sets)
    assert scaled[2].spec.t_max == 1000 and dsr["test_interval"] == 200 and dsr["log_interval"] == 500
    assert dsr["epsilon_anneal_time"] == 2000 and dsr["sight.ucb_window"] == 50 and dsr["test_episodes"] == 2
    assert "save_interval" not in dsr and "sight.ucb_window" not in dict(scaled[0].spec.sets)
    assert scaled[-1].spec.t_max == 20500

    # --only: indices and ranges, globs on the name, substrings; a union
    assert [r.index for r in sweep.select(runs, ["0-2,17"])] == [0, 1, 2, 17]
    assert [r.index for r in sweep.select(runs, ["5m_vs_6m/*"])] == [16, 17]
    assert len(sweep.select(runs, ["*+dsr/*"])) == 8
    assert [r.index for r in sweep.select(runs, ["*/seed7", "lbf-10x10-4p-2f/vdn+sight=6/"])] == [12, 13, 16, 17]
    assert sweep.select(runs, []) == runs


@pytest.mark.parametrize("body, message", [
    ("groups: [{scenarios: [lbf-8x8-2p-2f-coop], trainers: [qmix], varients: [default]}]",
     r"exp.yaml: field 'groups\[0\].varients': unknown field"),
    ("groups: [{scenarios: [lbf-8x8-2p-2f-coop], trainers: [qmix], variants: [sight=6+dsr2]}]",
     r"exp.yaml: field 'groups\[0\].variants\[0\]'.*unknown modifier 'dsr2'"),
    ("groups: [{scenarios: [no-such-map], trainers: [qmix]}]", r"exp.yaml: field 'groups\[0\].scenarios\[0\]'"),
    ("groups: [{scenarios: [lbf-8x8-2p-2f-coop], trainers: [qmox]}]",
     r"exp.yaml: field 'groups\[0\].trainers\[0\]'.*unknown trainer 'qmox'"),
    ("groups: [{scenarios: [lbf-8x8-2p-2f-coop], trainers: [qmix], overrides: {learning_rate: 1}}]",
     r"exp.yaml: field 'groups\[0\].overrides.learning_rate': no such setting"),
    ("seeds: 0\ngroups: []", r"exp.yaml: field 'seeds': expected a number of seeds in 1..10,000"),
    ("groups: [{scenarios: [lbf-8x8-2p-2f-coop], trainers: [qmix], t_max: -5}]",
     r"exp.yaml: field 'groups\[0\].t_max': expected a positive integer"),
])
def test_experiment_file_errors_name_the_file_and_field(tmp_path, body, message):
    with pytest.raises(ConfigError, match=message):
        experiment_file.load_experiment(write_file(tmp_path, body))


def test_a_bad_experiment_file_or_option_is_answered_before_torch_loads(tmp_path):
    """`sweep_args.check` reads the file with the scenario and trainer files alone: the message is the
    one `load_experiment` gives, and neither torch nor a simulator has been imported when it is printed."""
    bad = write_file(tmp_path, "groups: [{scenarios: [lbf-8x8-2p-2f-coop], trainers: [qmix], variants: [x+dsr2]}]")
    code = f"""
import sys
from smaclite_dsr.cli import main
rcs = [main(["sweep", {str(bad)!r}]), main(["sweep", {str(tmp_path / "none.yaml")!r}]),
       main(["sweep", {str(REPO / "experiments" / "cpu-dilemma.yaml")!r}, "--seeds", "0"]),
       main(["sweep", {str(REPO / "experiments" / "cpu-dilemma.yaml")!r}, "--set", "lrr=1"])]
print(rcs, [m for m in ("torch", "numba", "pymunk", "lbforaging", "rware") if m in sys.modules])
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.strip() == "[2, 2, 2, 2] []", out.stderr[-2000:]
    with pytest.raises(ConfigError) as bad_error:
        experiment_file.load_experiment(bad)
    lines = out.stderr.splitlines()
    assert lines[0] == f"smaclite-train sweep: error: {bad_error.value}"
    assert lines[1].startswith(f"smaclite-train sweep: error: {tmp_path / 'none.yaml'}: cannot read file")
    assert lines[2] == "smaclite-train sweep: error: argument --seeds: expected a number of seeds in 1..10,000, got 0"
    assert lines[3].startswith("smaclite-train sweep: error: --set lrr: no such setting")


def test_a_run_in_two_groups_is_an_error(tmp_path):
    exp = experiment_file.load_experiment(write_file(tmp_path, """
        groups:
          - {name: a, scenarios: [lbf-8x8-2p-2f-coop], trainers: [qmix], variants: [sight=4]}
          - {name: b, scenarios: [lbf-8x8-2p-2f-coop], trainers: [qmix], variants: [sight=4], overrides: {lr: 0.1}}
    """))
    with pytest.raises(ConfigError, match=r"groups\[1\] \(b\): run lbf-8x8-2p-2f-coop/qmix\+sight=4/seed0 is also in"):
        sweep.expand(exp, check=False)


def test_the_papers_experiment_files_expand():
    counts = {}
    for path in sorted((REPO / "experiments").glob("paper-*.yaml")):
        exp = experiment_file.load_experiment(path)  # scenarios, trainers and variants checked
        # every configuration resolves (the algorithms file's 100 are left to its trainers' own tests)
        planned = sweep.expand(exp, check=exp.name != "paper-algorithms")
        counts[exp.name] = len(planned)
        # the paper trained LBF under EPyMARL's gym wrapper, which reports every action as available
        for run in planned:
            assert (dict(run.spec.sets).get("env_args.avail_actions") == "all") == run.spec.scenario.startswith("lbf-")
    assert counts == {"paper-table1": (3 * 4 + 2 * 4 + 6 * 6) * 5, "paper-sight-dilemma": (4 + 3 + 4 + 8) * 5,
                      "paper-algorithms": (3 * 4 + 2 * 4) * 5 * 5, "paper-ablation": (2 + 6 + 4 + 4) * 5}
    runs = sweep.expand(experiment_file.load_experiment(REPO / "experiments" / "paper-table1.yaml"))
    by_name = {r.name: r.spec for r in runs}
    assert by_name["rware-tiny-2ag/qmix+sight=3+dsr/seed4"].t_max == 20050000
    assert dict(by_name["MMM2/qmix+sight=21/seed0"].sets)["test_interval"] == 100000
    ablation = sweep.expand(experiment_file.load_experiment(REPO / "experiments" / "paper-ablation.yaml"))
    from smaclite_dsr.experiments.runner import build_config
    cfg = build_config(next(r.spec for r in ablation if "ucb_c=0.5" in r.name))
    assert cfg.sight.ucb_c == 0.5 and cfg.sight.ranges == (2, 4, 6, 8, 10)
    cfg = build_config(next(r.spec for r in ablation if "ucb_window=1000" in r.name))
    assert cfg.sight.ucb_window == 1000 and cfg.sight.ucb_c == 2


def test_a_killed_run_continues_from_its_checkpoint_and_a_finished_one_is_skipped(tmp_path):
    spec = RunSpec(LBF, "qmix+dsr", 0, 1200, tuple(TINY.items()))
    code = ("import sys; from smaclite_dsr.experiments.runner import execute; "
            "from smaclite_dsr.experiments.runs import RunSpec; "
            f"execute(RunSpec({LBF!r}, 'qmix+dsr', 0, 1200, {tuple(TINY.items())!r}), sys.argv[1])")
    proc = subprocess.Popen([sys.executable, "-c", code, str(tmp_path)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    folder = spec.run_dir(tmp_path) / "checkpoints"
    deadline = time.time() + 240
    while not list(folder.glob("resume_*.pt.sha256")) and proc.poll() is None and time.time() < deadline:
        time.sleep(0.05)  # a checksum appears once its checkpoint is complete
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert list(folder.glob("resume_*.pt.sha256")), proc.stderr.read().decode()[-2000:]
    if run_state(spec, tmp_path) == "done":
        pytest.skip("the run finished before it could be killed")
    assert run_state(spec, tmp_path) == "partial"
    killed_at = [json.loads(x)["step"] for x in (spec.run_dir(tmp_path) / "metrics.jsonl").read_text().splitlines()]

    other = RunSpec(LBF, "qmix", 1, 200, tuple(TINY.items()))
    records = run_all([spec, other], tmp_path, workers=2)
    assert [r["state"] for r in records] == ["resumed", "done"]
    steps = [json.loads(x)["step"] for x in (spec.run_dir(tmp_path) / "metrics.jsonl").read_text().splitlines()]
    assert steps[0] == killed_at[0] and steps == sorted(steps) and len(set(steps)) == len(steps)
    assert steps[-1] >= 1200 and killed_at[-1] < 1200
    assert [r["state"] for r in run_all([spec, other], tmp_path, workers=1)] == ["skipped", "skipped"]
    # asking again with other settings keeps the run as it is, and the sweep says in what it differs
    changed = RunSpec(LBF, "qmix", 1, 200, tuple({**TINY, "lr": 0.1}.items()))
    assert runner.config_drift(other, tmp_path) == []
    assert [d for d in runner.config_drift(changed, tmp_path) if d.startswith("lr:")] == ["lr: 0.0003 there, 0.1 asked"]


def test_killing_one_worker_fails_only_its_own_run(tmp_path):
    import threading

    victim, healthy = (RunSpec(LBF, "qmix+sight=4", seed, t, tuple(TINY.items())) for seed, t in ((0, 1500), (1, 800)))
    out = io.StringIO()
    result = {}
    thread = threading.Thread(target=lambda: result.update(records=run_all([victim, healthy], tmp_path, workers=2,
                                                                          stream=out)))
    thread.start()
    lock = victim.run_dir(tmp_path) / "run.lock"
    deadline = time.time() + 240
    while not (lock.is_file() and (healthy.run_dir(tmp_path) / "run.lock").is_file()) and time.time() < deadline:
        time.sleep(0.05)  # both runs are training, each in its own worker, which its lock file names
    os.kill(json.loads(lock.read_text())["pid"], signal.SIGKILL)
    thread.join(timeout=300)
    killed, ok = result["records"]
    assert killed["state"] == "failed" and killed["error"] == "worker died: killed by SIGKILL"
    assert ok["state"] == "done" and (healthy.run_dir(tmp_path) / "done.json").is_file()
    assert re.search(r"failed +lbf-8x8-2p-2f-coop/qmix\+sight=4/seed0 .*killed by SIGKILL", out.getvalue())
    again = run_all([victim, healthy], tmp_path, workers=2, stream=out)  # the next sweep takes the run up again
    assert [r["state"] for r in again] in (["resumed", "skipped"], ["done", "skipped"])


def test_a_run_another_process_writes_is_neither_deleted_nor_joined(tmp_path):
    from smaclite_dsr.experiments.runner import execute
    from smaclite_dsr.train.run_lock import RunLock

    spec = RunSpec(LBF, "qmix+sight=4", 0, 200, tuple(TINY.items()))
    (spec.run_dir(tmp_path) / "keep.txt").parent.mkdir(parents=True)
    (spec.run_dir(tmp_path) / "keep.txt").write_text("a live run's file")
    lock = RunLock(spec.run_dir(tmp_path)).acquire()
    try:
        rec = execute(spec, tmp_path)
    finally:
        lock.release()
    assert rec["state"] == "failed" and f"is being written by pid {os.getpid()}" in rec["error"]
    assert (spec.run_dir(tmp_path) / "keep.txt").is_file()


def test_sweep_command_goes_on_past_a_failing_run_and_resumes(tmp_path):
    sets = "{" + ", ".join(f"{k}: {v}" for k, v in TINY.items()) + "}"
    path = write_file(tmp_path, f"""
        name: tiny
        seeds: 2
        overrides: {sets}
        groups:
          - name: ok
            scenarios: [{LBF}]
            trainers: [qmix]
            variants: [sight=4, sight=4+dsr]
            t_max: 200
          - name: broken          # passes every check, then fails in training
            scenarios: [{LBF}]
            trainers: [vdn]
            t_max: 200
            overrides: {{device: "cuda:99"}}
            seeds: 1
    """)
    out = tmp_path / "runs"
    cmd = [sys.executable, "-m", "smaclite_dsr.cli", "sweep", str(path), "--out", str(out), "--workers", "2",
           "--only", "*/seed0"]
    first = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert first.returncode == 1, first.stderr[-3000:]
    err = first.stderr
    assert "#0 " in err and "#2 " in err and "#1 " not in err.split("into")[1].split("[")[0]  # the plan, printed
    assert "tiny: 2 done, 1 failed" in err and re.search(r"failed +#4 lbf-8x8-2p-2f-coop/vdn/seed0 in", err)
    assert "cuda" in err.split("failed ")[-1]
    for method in ("qmix+sight=4", "qmix+sight=4+dsr"):
        assert (out / LBF / method / "seed0" / "done.json").is_file()
    assert not (out / LBF / "qmix+sight=4" / "seed1").exists()  # not chosen by --only
    plan = json.loads((out / "sweep_tiny.json").read_text())
    assert [r["index"] for r in plan["runs"]] == [0, 2, 4]
    table = (out / "report" / "table1.md").read_text()
    assert "| LBF | lbf-8x8-2p-2f-coop-4s | qmix | return_mean |" in table
    results = (out / "report" / "results.md").read_text()
    assert "| lbf-8x8-2p-2f-coop | vdn | - | 0 | failed: 1 of 1 seeds (errors in sweep_*.json) |" in results
    assert "| LBF | lbf-8x8-2p-2f-coop-8s | vdn | return_mean | failed | - |" in table
    assert "cuda:99" in [r for r in plan["runs"] if r["index"] == 4][0]["error"]

    again = subprocess.run(cmd + ["--no-report"], capture_output=True, text=True, timeout=600)
    assert again.returncode == 1 and "2 skipped" in again.stderr and "1 failed" in again.stderr


def test_ray_backend_runs_two_tiny_runs(tmp_path):
    ray = pytest.importorskip("ray", reason="the Ray backend needs ray (pip install -e '.[ray]')")
    specs = [RunSpec(LBF, "qmix", 0, 200, tuple(TINY.items())), RunSpec(LBF, "iql+dsr", 0, 200, tuple(TINY.items()))]
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        records = run_all(specs, tmp_path, backend="ray")
        assert [r["state"] for r in records] == ["done", "done"], records
        assert [r["run"] for r in records] == [s.name for s in specs]
        for s in specs:
            assert (s.run_dir(tmp_path) / "done.json").is_file()
        assert [r["state"] for r in run_all(specs, tmp_path, backend="ray")] == ["skipped", "skipped"]
    finally:
        ray.shutdown()


def test_run_resources_are_a_ray_request_and_the_runs_threads_and_device():
    from smaclite_dsr.experiments.ray_backend import check_fits, fitting_nodes
    from smaclite_dsr.experiments.resources import RunResources
    from smaclite_dsr.experiments.runner import build_config

    cfg = build_config(RunSpec(LBF, "qmix", 0, 200, (("device", "cpu"),)))
    assert RunResources().ray_options() == {"num_cpus": 1, "num_gpus": 0.0}
    assert RunResources(4, 0.5).ray_options() == {"num_cpus": 4, "num_gpus": 0.5}  # two runs a GPU
    assert (RunResources(3).apply(cfg).torch_threads, RunResources(3).apply(cfg).device) == (3, "cpu")
    assert (RunResources(2, 1).apply(cfg).torch_threads, RunResources(2, 1).apply(cfg).device) == (2, "cuda")
    for cpus, gpus, message in ((0, 0, "--cpus-per-run: expected a positive whole number of CPUs, got 0"),
                                (1.5, 0, "--cpus-per-run: expected a positive whole number of CPUs, got 1.5"),
                                (1, -1, "--gpus-per-run: expected 0, a fraction of one GPU or a whole number"),
                                (1, 1.5, "--gpus-per-run: .* got 1.5")):
        with pytest.raises(ConfigError, match=message):
            RunResources(cpus, gpus)

    def node(address, cpus, gpus=0, alive=True):
        return {"NodeManagerAddress": address, "Alive": alive, "Resources": {"CPU": cpus, "GPU": gpus}}

    nodes = [node("10.0.0.1", 0), node("10.0.0.2", 8, 1), node("10.0.0.3", 16, 4, alive=False)]
    assert [n["NodeManagerAddress"] for n in fitting_nodes(RunResources(8, 1), nodes)] == ["10.0.0.2"]
    check_fits(RunResources(2, 0.25), nodes, "10.0.0.1:6379")
    with pytest.raises(ConfigError, match=re.escape(
            "--cpus-per-run 4 --gpus-per-run 2: no node of the Ray cluster at 10.0.0.1:6379 has that much "
            "(10.0.0.1: 0 CPU, 0 GPU; 10.0.0.2: 8 CPU, 1 GPU); ask for less, or start a node that has it")):
        check_fits(RunResources(4, 2), nodes, "10.0.0.1:6379")  # the dead node's GPUs do not count


def test_a_lock_left_by_a_machine_no_longer_in_the_cluster_is_cleared_for_the_retry(tmp_path):
    """The run lock cannot tell whether a process on another host lives; a Ray retry can: a holder whose
    host is no live node's is a lost node's run."""
    import socket

    from smaclite_dsr.experiments.ray_backend import clear_lost_lock

    lock = tmp_path / "run.lock"
    for host, alive, cleared in (("lost-host", {"node-2"}, True), ("node-2", {"node-2"}, False),
                                 (socket.gethostname(), set(), False)):  # this host's pids: the lock's own check
        lock.write_text(json.dumps({"pid": 12345, "host": host, "started": 0.0, "command": "x"}))
        assert clear_lost_lock(tmp_path, alive) == cleared and lock.exists() != cleared
    assert not clear_lost_lock(tmp_path / "no-run", set())


def test_a_run_given_a_gpu_asks_torch_for_cuda(tmp_path):
    """What a task given a GPU does, short of a GPU: its run picks `cuda`, which torch here refuses."""
    import torch

    from smaclite_dsr.experiments.resources import RunResources
    from smaclite_dsr.experiments.runner import execute

    if torch.cuda.is_available():
        pytest.skip("a CUDA device is here: tests/test_cuda.py trains on it")
    rec = execute(RunSpec(LBF, "qmix", 0, 200, tuple(TINY.items())), tmp_path, resources=RunResources(1, 1))
    assert rec["state"] == "failed" and rec["error"] == ("ValueError: device 'cuda' asked for, but torch sees no "
                                                         "CUDA device")


@pytest.mark.parametrize("flags, message", [
    (["--gpus-per-run", "1"], "--gpus-per-run 1: GPUs are a Ray resource (--backend ray); on the local pool, "
                              "--set device=cuda trains every run on this machine's GPU"),
    (["--set", "torch_threads=2"], "--set torch_threads: a sweep gives each run --cpus-per-run CPUs and as many "
                                   "torch threads"),
    (["--backend", "ray", "--retries", "-1"], "argument --retries: expected a number of retries in 0..1,000, got -1"),
    (["--status-every", "0"], "argument --status-every: expected seconds in (0, 86400], got '0'"),
])
def test_sweep_resource_flags_are_checked(tmp_path, capsys, flags, message):
    path = write_file(tmp_path, f"groups: [{{scenarios: [{LBF}], trainers: [qmix], t_max: 200}}]")
    assert cli_main(["sweep", str(path), "--out", str(tmp_path / "runs"), *flags]) == 2
    assert capsys.readouterr().err.strip() == f"smaclite-train sweep: error: {message}"
    assert not (tmp_path / "runs").exists()


# ----- the report on runs with known numbers ----------------------------------------------------------
def fake_run(root, scenario, method, seed, final, sight, metric, t_max=100, done=True):
    d = root / scenario / method / f"seed{seed}"
    d.mkdir(parents=True)
    mode = "dsr" if "dsr" in method else "fixed"
    (d / "config.yaml").write_text(yaml.safe_dump({"t_max": t_max, "scenario": scenario,
                                                   "sight": {"mode": mode, "ranges": sight}}))
    lines = [{"step": 50, metric: 0.0}, {"step": 100 if done else t_max // 2, metric: final}]
    (d / "metrics.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines))
    if done:
        (d / "done.json").write_text(json.dumps({"t_max": t_max}))


def test_report_table1_on_known_numbers(tmp_path, capsys):
    ret, win = "test/return_mean", "test/win_rate"
    lbf, smac = "lbf-10x10-4p-2f", "8m_vs_9m"
    for seed, (a, b) in enumerate([(0.2, 0.5), (0.4, 0.7), (0.9, 0.6)]):
        fake_run(tmp_path, lbf, "qmix+sight=6", seed, a, [6], ret)
        fake_run(tmp_path, lbf, "qmix+sight=6+dsr", seed, b, [2, 4, 6], ret)
        fake_run(tmp_path, lbf, "qmix+schedule=2,4,6", seed, 1.0, [2, 4, 6], ret)  # not a Table-1 column
    fake_run(tmp_path, smac, "qmix", 0, 0.25, [9], win)  # the scenario's own d, from the config
    fake_run(tmp_path, smac, "qmix", 1, 0.75, [9], win)
    fake_run(tmp_path, smac, "qmix+dsr", 0, 0.5, [3, 6, 9], win)
    fake_run(tmp_path, smac, "qmix+dsr", 1, 0.1, [3, 6, 9], win, t_max=200, done=False)  # still running
    plan = [{"index": i, "name": f"{smac}/{m}/seed{k}", "scenario": smac, "method": m, "seed": k, "t_max": 100}
            for i, (m, k) in enumerate([(m, k) for m in ("qmix", "qmix+dsr", "qmix+sight=21") for k in (0, 1)])]
    (tmp_path / "sweep_t.json").write_text(json.dumps({"runs": plan}))

    rows = {r["setting"]: r for r in paper_table(paper_rows(group(discover(tmp_path))))}
    assert set(rows) == {"lbf-10x10-4p-2f-6s", "8m_vs_9m-9s"}
    r = rows["lbf-10x10-4p-2f-6s"]
    assert r["env"] == "LBF" and r["metric"] == "return_mean" and r["trainer"] == "qmix" and r["d"] == 6
    assert (r["without_dsr_mean"] == pytest.approx(0.5)
            and r["without_dsr_std"] == pytest.approx(np.std([0.2, 0.4, 0.9])))
    assert r["with_dsr_mean"] == pytest.approx(0.6) and r["with_dsr_std"] == pytest.approx(np.std([0.5, 0.7, 0.6]))
    assert r["best"] == "w/ DSR" and r["with_dsr_seeds"] == 3
    s = rows["8m_vs_9m-9s"]
    assert s["env"] == "SMAC" and s["metric"] == "win_rate" and s["without_dsr_mean"] == pytest.approx(0.5)
    assert s["with_dsr_mean"] == pytest.approx(0.3) and s["with_dsr_std"] == pytest.approx(0.2)
    assert s["best"] == "w/o DSR"

    assert cli_main(["report", str(tmp_path), "--note", "Command: `x`", "--note", "Machine: y"]) == 0
    printed = capsys.readouterr().out
    table = (tmp_path / "report" / "table1.md").read_text()
    assert table in printed
    assert ("| LBF | lbf-10x10-4p-2f-6s | qmix | return_mean | 0.500 ± 0.294 | **0.600 ± 0.082** | "
            "0.998 ± 0.004 | 0.987 ± 0.010 |") in table  # the paper's Table 1 beside ours
    assert ("| SMAC | 8m_vs_9m-9s | qmix | win_rate | **0.500 ± 0.250** | 0.300 ± 0.200 "
            "(partial: 1 of 2 seeds finished) |") in table
    assert "| SMAC | 8m_vs_9m-21s | qmix | win_rate | missing | - |" in table  # asked for, never run
    csv_rows = (tmp_path / "report" / "table1.csv").read_text().splitlines()
    assert len(csv_rows) == 1 + 3
    results = (tmp_path / "report" / "results.md").read_text()
    assert "| lbf-10x10-4p-2f | qmix+schedule=2,4,6 | 1.000 ± 0.000 | 3 | complete |" in results
    assert "| 8m_vs_9m | qmix+sight=21 | - | 0 | missing: 0 of 2 seeds run |" in results
    report = (tmp_path / "report" / "report.md").read_text()
    assert "## Table 1" in report and "settings/setting_8m_vs_9m-9s_qmix.png" in report
    assert "\n\nCommand: `x`\n\nMachine: y\n\n" in report  # each note its own paragraph
    assert (tmp_path / "report" / "settings" / "setting_lbf-10x10-4p-2f-6s_qmix.png").stat().st_size > 1000
    assert "13 runs found" in report and "(12 finished)" in report and "15 runs expected" in report


def test_curves_align_seeds_that_tested_at_different_steps():
    from smaclite_dsr.experiments.records import RunData
    from smaclite_dsr.experiments.settings import Setting

    def run(steps, values):
        return RunData("s", "m", 0, REPO, 110, np.array(steps), {"test/x": np.array(values, float)}, True)

    steps, mean, std, count = Setting("s", "m", [run([50, 100], [0, 1]), run([60, 110], [0, 2])]).curve("test/x")
    assert steps.tolist() == [50, 60, 100, 110] and count.tolist() == [1, 2, 2, 1]
    assert mean == pytest.approx([0, 0.1, 1.3, 2]) and std == pytest.approx([0, 0.1, 0.3, 0])


def test_curves_show_the_papers_means_where_it_has_the_setting(tmp_path):
    from smaclite_dsr.experiments.figures import plot_curves
    from smaclite_dsr.experiments.paper import table1_cells
    from smaclite_dsr.experiments.records import RunData
    from smaclite_dsr.experiments.settings import Setting
    from smaclite_dsr.experiments.tables import paper_references

    def setting(scenario, method, sight_set):
        run = RunData(scenario, method, 0, tmp_path, 100, np.array([50, 100]),
                      {"test/win_rate": np.array([0.1, 0.2]), "test/return_mean": np.array([1.0, 2.0])}, True,
                      sight_set=sight_set)
        return Setting(scenario, method, [run])

    calib = [setting("3s_vs_5z", "qmix+sight=9+timeout_terminal", (9.0,))]  # EPyMARL's timeout rule: the paper's
    assert paper_references(calib, "test/win_rate") == [("paper, QMIX w/o DSR at d = 9: 0.716", 0.716)]
    assert paper_references(calib, "test/return_mean") == []  # Table 1 gives SMAC's win rates only
    assert table1_cells("3s_vs_5z", "qmix+timeout_terminal", 9) == ("0.716 ± 0.143", "0.676 ± 0.065")
    assert table1_cells("3s_vs_5z", "qmix+cama", 9) is None and table1_cells("3s_vs_5z", "vdn", 9) is None
    flagship = [setting("lbf-10x10-4p-4f-coop", "qmix+sight=10", (10.0,)),
                setting("lbf-10x10-4p-4f-coop", "qmix+sight=10+dsr", (2.0, 4.0, 6.0, 8.0, 10.0)),
                setting("lbf-10x10-4p-4f-coop", "qmix+schedule=2,10", (2.0, 10.0))]  # no column of Table 1
    assert paper_references(flagship, "test/return_mean") == [("paper, QMIX w/o DSR at d = 10: 0.338", 0.338),
                                                             ("paper, QMIX w/ DSR at d = 10: 0.798", 0.798)]
    assert paper_references([setting("3m", "qmix+sight=9", (9.0,))], "test/win_rate") == []  # not in Table 1
    path = plot_curves(flagship, "test/return_mean", tmp_path / "c.png",
                       references=paper_references(flagship, "test/return_mean"))
    assert path.stat().st_size > 1000
