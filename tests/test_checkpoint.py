"""Nothing lost: checkpoints verified on load (checksum, readability, finite values) with a fallback to
the newest intact one, pruning by `keep_checkpoints`, one writer per run folder, torn metrics lines."""
import io
import json
import multiprocessing
import os
import socket
import subprocess
import sys
import time

import numpy as np
import pytest
import torch

from smaclite_dsr.cli import main
from smaclite_dsr.train import checkpoint
from smaclite_dsr.train.checkpoint import CheckpointError
from smaclite_dsr.train.logger import read_metrics
from smaclite_dsr.train.run_lock import LOCK_FILE, RunLock, RunLockedError

LBF = "lbf-8x8-2p-2f-coop"
TINY = ["--set", "batch_size=4", "buffer_size=50", "hidden_dim=16", "hypernet_embed=16", "mixing_embed_dim=8",
        "test_episodes=2", "test_parallel_envs=2", "test_interval=200", "log_interval=100", "save_interval=100",
        "target_update_interval=5", "epsilon_anneal_time=500", "--no-progress"]


def _state(value=1.0):
    return {"learner": {"agent": {"w": torch.full((3, 4), value)}}, "controller": {"mean": float("inf")}}


def _save(run, t, value=1.0, keep=0):
    buffer = {"size": 1, "arrays": {"obs": np.full((2, 3), value, np.float32)}}
    return checkpoint.save(run, t, _state(value), {**_state(value), "counters": {"t_env": t}}, buffer, keep)


# ----- verification ----------------------------------------------------------------------------------
def test_round_trip_and_checksums_beside_each_file(tmp_path):
    _save(tmp_path, 100)
    folder = checkpoint.checkpoint_dir(tmp_path)
    assert sorted(p.name for p in folder.iterdir()) == ["model_100.pt", "model_100.pt.sha256", "resume_100.pt",
                                                       "resume_100.pt.sha256"]
    state = checkpoint.load_resume(tmp_path)
    assert state["t_env"] == 100 and torch.equal(state["learner"]["agent"]["w"], torch.ones(3, 4))
    assert state["buffer"]["arrays"]["obs"].dtype == np.float32  # back to numpy
    assert state["controller"]["mean"] == float("inf")  # the controller's infinities are by design
    assert checkpoint.load_model(checkpoint.latest_model(tmp_path))["t_env"] == 100


def test_truncated_corrupted_and_unfinished_files_are_rejected_naming_the_file(tmp_path):
    path = _save(tmp_path, 100)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(CheckpointError, match=r"model_100.pt: damaged \(its sha256"):
        checkpoint.load_model(path)
    noise = np.random.default_rng(0).integers(0, 256, 4096, dtype=np.uint8).tobytes()
    path.write_bytes(data[:200] + noise + data[200 + 4096:])  # 4 KiB of random bytes inside it
    with pytest.raises(CheckpointError, match="model_100.pt: damaged"):
        checkpoint.load_model(path)
    # a file whose checksum matches but that torch cannot read
    path.write_bytes(b"not a checkpoint")
    checkpoint._checksum_path(path).write_text(f"{__import__('hashlib').sha256(b'not a checkpoint').hexdigest()}\n")
    with pytest.raises(CheckpointError, match="model_100.pt: unreadable"):
        checkpoint.load_model(path)
    checkpoint._checksum_path(path).unlink()
    with pytest.raises(CheckpointError, match=r"model_100.pt: no checksum file model_100.pt.sha256 \(the write"):
        checkpoint.load_model(path)


def test_non_finite_weights_or_buffers_are_refused(tmp_path):
    _save(tmp_path, 100, value=float("nan"))
    with pytest.raises(CheckpointError, match=r"resume_100.pt: non-finite values in learner.agent.w \(12 of 12"):
        checkpoint.load_resume(tmp_path)
    run = tmp_path / "b"
    buffer = {"size": 1, "arrays": {"obs": np.array([[1.0, np.inf]], np.float32)}}
    checkpoint.save(run, 5, _state(), {**_state(), "counters": {}}, buffer)
    with pytest.raises(CheckpointError, match=r"non-finite values in buffer.arrays.obs \(1 of 2 values\)"):
        checkpoint.load_resume(run)


def test_resume_falls_back_to_the_newest_intact_checkpoint_with_a_message(tmp_path):
    _save(tmp_path, 100, value=1.0)
    _save(tmp_path, 200, value=2.0)
    newest = checkpoint.checkpoint_dir(tmp_path) / "resume_200.pt"
    newest.write_bytes(newest.read_bytes()[:-100])
    out = io.StringIO()
    state = checkpoint.load_resume(tmp_path, stream=out)
    assert state["t_env"] == 100 and float(state["learner"]["agent"]["w"][0, 0]) == 1.0
    assert "resume_200.pt: damaged" in out.getvalue() and "resuming from resume_100.pt (step 100)" in out.getvalue()
    older = checkpoint.checkpoint_dir(tmp_path) / "resume_100.pt"
    older.write_bytes(b"")
    with pytest.raises(CheckpointError, match="no intact checkpoint to resume from: .*resume_200.pt: damaged.*"
                                              "resume_100.pt: damaged"):
        checkpoint.load_resume(tmp_path)


def test_keep_checkpoints_prunes_old_model_files_and_two_resume_files_stay(tmp_path):
    for t in (100, 200, 300, 400):
        _save(tmp_path, t, keep=2)
    names = sorted(p.name for p in checkpoint.checkpoint_dir(tmp_path).glob("*.pt"))
    assert names == ["model_300.pt", "model_400.pt", "resume_300.pt", "resume_400.pt"]
    assert not list(checkpoint.checkpoint_dir(tmp_path).glob("*100.pt.sha256"))
    for t in (100, 200, 300):
        _save(tmp_path / "all", t)
    assert len(list(checkpoint.checkpoint_dir(tmp_path / "all").glob("model_*.pt"))) == 3  # 0 keeps all


def test_a_run_with_keep_checkpoints_and_a_damaged_newest_checkpoint_resumes(tmp_path, capsys):
    args = [LBF, "qmix", "--sight", "4", "--out", str(tmp_path), *TINY, "--set", "keep_checkpoints=2"]
    assert main([*args, "--t-max", "500"]) == 0
    run = tmp_path / LBF / "qmix" / "sight4" / "seed0"
    folder = checkpoint.checkpoint_dir(run)
    assert sorted(p.name for p in folder.glob("model_*.pt")) == ["model_400.pt", "model_500.pt"]
    newest = folder / "resume_500.pt"
    newest.write_bytes(newest.read_bytes()[:1000])
    capsys.readouterr()
    assert main(["--resume", str(run), "--t-max", "600", "--no-progress"]) == 0
    err = capsys.readouterr().err
    assert "resume_500.pt: damaged" in err and "resuming from resume_400.pt (step 400)" in err
    assert [r["step"] for r in read_metrics(run)] == [50, 200, 400, 600]
    for path in folder.glob("resume_*.pt"):
        path.write_bytes(b"garbage")
    assert main(["--resume", str(run), "--t-max", "700", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "no intact checkpoint to resume from" in err and "resume_600.pt: damaged" in err
    assert "Traceback" not in err
    assert main([LBF, "qmix", "--set", "keep_checkpoints=-1"]) == 2
    assert "field 'keep_checkpoints': expected an integer >= 0" in capsys.readouterr().err


# ----- one writer per run ----------------------------------------------------------------------------
def test_a_live_holder_is_named_and_a_stale_lock_is_taken_over(tmp_path):
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        record = {"pid": holder.pid, "host": socket.gethostname(), "started": time.time(),
                  "command": "smaclite-train x"}
        (tmp_path / LOCK_FILE).write_text(json.dumps(record))
        with pytest.raises(RunLockedError, match=f"being written by pid {holder.pid} on {socket.gethostname()} "
                                                 r"since .* \(smaclite-train x\)"):
            RunLock(tmp_path).acquire()
    finally:
        holder.kill()
        holder.wait()
    out = io.StringIO()
    lock = RunLock(tmp_path, stream=out).acquire()  # the holder is dead now: its lock is stale
    assert f"taking over the stale lock of pid {holder.pid}" in out.getvalue()
    assert json.loads((tmp_path / LOCK_FILE).read_text())["pid"] == os.getpid()
    with pytest.raises(RunLockedError, match=f"pid {os.getpid()}"):
        RunLock(tmp_path).acquire()  # one writer, even within a process
    lock.release()
    assert not (tmp_path / LOCK_FILE).exists()
    (tmp_path / LOCK_FILE).write_text('{"pid": 12')  # torn by a crash: stale
    RunLock(tmp_path, stream=out).acquire().release()
    assert "an unreadable lock" in out.getvalue()


def _contend(root, barrier, results, trials):
    """One contender of `test_a_stale_lock_has_one_taker`: at each trial, try to take the stale lock
    together with the others, report, and hold a won lock until the main process has checked it."""
    for trial in range(trials):
        barrier.wait()
        try:
            lock = RunLock(root / str(trial), stream=io.StringIO()).acquire()
        except RunLockedError:
            lock = None
        results.put((trial, os.getpid(), lock is not None))
        barrier.wait()  # every contender has tried
        barrier.wait()  # the main process has read the lock file
        if lock is not None:
            lock.release()


def test_a_stale_lock_has_one_taker(tmp_path):
    """100 synchronised trials, 4 processes taking over the same stale lock at once: one wins each time,
    the others are refused naming it, and the lock file names the winner."""
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    pid, trials, n = int(dead.stdout), 100, 4
    for trial in range(trials):
        (tmp_path / str(trial)).mkdir()
        record = {"pid": pid, "host": socket.gethostname(), "started": time.time(), "command": "gone"}
        (tmp_path / str(trial) / LOCK_FILE).write_text(json.dumps(record))
    ctx = multiprocessing.get_context("fork")
    barrier, results = ctx.Barrier(n + 1), ctx.Queue()
    workers = [ctx.Process(target=_contend, args=(tmp_path, barrier, results, trials)) for _ in range(n)]
    for w in workers:
        w.start()
    try:
        for trial in range(trials):
            barrier.wait(timeout=60)
            barrier.wait(timeout=60)
            outcomes = [results.get(timeout=60) for _ in range(n)]
            winners = [p for t, p, won in outcomes if won]
            assert {t for t, _, _ in outcomes} == {trial}
            assert len(winners) == 1, f"trial {trial}: {len(winners)} processes hold the lock"
            assert json.loads((tmp_path / str(trial) / LOCK_FILE).read_text())["pid"] == winners[0]
            barrier.wait(timeout=60)
    finally:
        for w in workers:
            w.join(timeout=60)
            if w.is_alive():
                w.kill()
    assert [w.exitcode for w in workers] == [0] * n
    assert not any(p.name.endswith(".tmp") for p in tmp_path.rglob("*"))


def test_two_identical_commands_one_writes_the_other_names_it(tmp_path):
    cmd = [sys.executable, "-m", "smaclite_dsr.cli", LBF, "qmix", "--sight", "4", "--t-max", "1500",
           "--out", str(tmp_path), *TINY]
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    results = [(p.wait(timeout=300), p.stderr.read()) for p in procs]
    codes = sorted(code for code, _ in results)
    assert codes == [0, 2], results
    loser = next(err for code, err in results if code == 2)
    assert "is being written by pid" in loser and "Traceback" not in loser
    run = tmp_path / LBF / "qmix" / "sight4" / "seed0"
    steps = [r["step"] for r in read_metrics(run)]
    assert steps == sorted(set(steps)) and steps[-1] == 1500  # every test point once
    assert not (run / LOCK_FILE).exists()  # released at the end


def test_resume_while_the_run_is_live_fails_and_a_torn_metrics_line_is_dropped(tmp_path, capsys):
    assert main([LBF, "qmix", "--sight", "4", "--t-max", "300", "--out", str(tmp_path), *TINY]) == 0
    run = tmp_path / LBF / "qmix" / "sight4" / "seed0"
    before = read_metrics(run)
    lock = RunLock(run).acquire()
    assert main(["--resume", str(run), "--t-max", "400", "--no-progress"]) == 2
    lock.release()
    assert f"is being written by pid {os.getpid()}" in capsys.readouterr().err
    with (run / "metrics.jsonl").open("a") as fh:
        fh.write('{"step": 400, "test/return_me')  # a run killed while writing a line
    with pytest.warns(UserWarning, match=r"metrics.jsonl: dropped its torn last line 4"):
        assert read_metrics(run) == before
    with pytest.warns(UserWarning, match="torn last line"):
        assert main(["--resume", str(run), "--t-max", "400", "--no-progress"]) == 0
    assert [r["step"] for r in read_metrics(run)] == [50, 200, 300, 400]
    lines = (run / "metrics.jsonl").read_text().splitlines()
    (run / "metrics.jsonl").write_text("\n".join([lines[0], "{oops", *lines[1:]]) + "\n")
    with pytest.raises(ValueError, match=r"metrics.jsonl: line 2 is not a test point"):
        read_metrics(run)
