"""Failing disks lose nothing: a full disk (writes that go to /dev/full, the kernel's own ENOSPC), a
read-only one (EROFS injected into the write calls) and a path through a regular file (a real one) each
end a run in one line naming the path and the cause, exit code 2, no temporary file, the last intact
checkpoint as it was, and `--resume` continuing exactly once the disk is fixed. `eval` on a damaged
model says so in one line and names the newest intact one."""
import errno
import os
from pathlib import Path

import pytest
import torch

from smaclite_dsr.cli import main
from smaclite_dsr.train import checkpoint, files
from smaclite_dsr.train.files import RunWriteError

LBF = "lbf-8x8-2p-2f-coop"
TINY = ["--set", "batch_size=4", "buffer_size=50", "hidden_dim=16", "hypernet_embed=16", "mixing_embed_dim=8",
        "test_episodes=2", "test_parallel_envs=2", "test_interval=200", "log_interval=100", "save_interval=100",
        "target_update_interval=5", "epsilon_anneal_time=500", "--no-progress"]
FULL = Path("/dev/full")
pytestmark = pytest.mark.skipif(not FULL.exists(), reason="needs /dev/full (Linux)")


def _train(out, t_max=300):
    return main([LBF, "qmix", "--sight", "4", "--t-max", str(t_max), "--out", str(out), *TINY])


def _run_dir(out):
    return out / LBF / "qmix" / "sight4" / "seed0"


def _one_error_line(err):
    lines = [line for line in err.splitlines() if "error" in line.lower()]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def _temporaries(run):
    return [p.name for p in run.rglob("*") if p.name.endswith(".tmp")]


def _same_weights(a, b):
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same_weights(a[k], b[k]) for k in a)
    if isinstance(a, torch.Tensor):
        return torch.equal(a, b)
    return a == b


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted run that every resumed one must equal."""
    out = tmp_path_factory.mktemp("reference")
    assert _train(out) == 0
    return _run_dir(out)


def _assert_resumes_exactly(run, reference, capsys):
    assert main(["--resume", str(run), "--no-progress"]) == 0
    capsys.readouterr()
    assert (run / "metrics.jsonl").read_text() == (reference / "metrics.jsonl").read_text()
    mine, theirs = (checkpoint.load_model(r / "checkpoints" / "model_300.pt") for r in (run, reference))
    assert _same_weights(mine["learner"], theirs["learner"])
    assert not _temporaries(run)


def test_a_full_disk_at_a_checkpoint(tmp_path, capsys, reference):
    run = _run_dir(tmp_path)
    (run / "checkpoints").mkdir(parents=True)
    (run / "checkpoints" / "model_200.pt.tmp").symlink_to(FULL)  # that write goes to a full device
    assert _train(tmp_path) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line == (f"smaclite-train: error: cannot write {run}/checkpoints/model_200.pt: No space left on device; "
                    f"the checkpoints are as they were (the newest, resume_100.pt); once that is fixed, continue "
                    f"with smaclite-train --resume {run}")
    assert not _temporaries(run) and not (run / "run.lock").exists()
    assert sorted(p.name for p in (run / "checkpoints").iterdir()) == [
        "model_100.pt", "model_100.pt.sha256", "resume_100.pt", "resume_100.pt.sha256"]
    checkpoint.verify(run / "checkpoints" / "resume_100.pt")  # intact
    _assert_resumes_exactly(run, reference, capsys)


def test_a_full_disk_at_a_test_point_before_any_checkpoint(tmp_path, capsys):
    run = _run_dir(tmp_path)
    run.mkdir(parents=True)
    (run / "metrics.jsonl").symlink_to(FULL)
    assert _train(tmp_path) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line == (f"smaclite-train: error: cannot write {run}/metrics.jsonl: No space left on device; no checkpoint "
                    "was written yet; once that is fixed, run the command again with --overwrite")
    assert not _temporaries(run) and not (run / "run.lock").exists()
    (run / "metrics.jsonl").unlink()
    assert main([LBF, "qmix", "--sight", "4", "--t-max", "300", "--out", str(tmp_path), "--overwrite", *TINY]) == 0


def test_a_disk_turned_read_only_mid_run(tmp_path, capsys, monkeypatch, reference):
    """A disk that goes read-only after the first checkpoint (ext4 remounts read-only on errors): every
    open for writing fails with EROFS."""
    real_open, real_path_open, real_mkdir = open, Path.open, Path.mkdir
    state = {"read_only": False}

    def refuse(path):
        raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(path))

    def fake_open(path, mode="r", *args, **kwargs):
        if state["read_only"] and any(c in mode for c in "wax+"):
            refuse(path)
        fh = real_open(path, mode, *args, **kwargs)
        state["read_only"] = str(path).endswith("resume_100.pt.sha256.tmp")  # after the first checkpoint
        return fh

    monkeypatch.setattr(files, "open", fake_open, raising=False)
    monkeypatch.setattr(Path, "open", lambda self, mode="r", *a, **k: (
        refuse(self) if state["read_only"] and any(c in mode for c in "wax+") else real_path_open(self, mode, *a, **k)))
    monkeypatch.setattr(Path, "mkdir", lambda self, *a, **k: (
        refuse(self) if state["read_only"] and not self.exists() else real_mkdir(self, *a, **k)))
    assert _train(tmp_path) == 2
    run = _run_dir(tmp_path)
    line = _one_error_line(capsys.readouterr().err)
    assert line.startswith(f"smaclite-train: error: cannot write {run}/") and ": Read-only file system; " in line
    assert line.endswith(f"the checkpoints are as they were (the newest, resume_100.pt); once that is fixed, continue "
                         f"with smaclite-train --resume {run}")
    assert not _temporaries(run)
    monkeypatch.undo()  # the disk is fixed
    checkpoint.verify(run / "checkpoints" / "resume_100.pt")
    _assert_resumes_exactly(run, reference, capsys)


def test_out_under_a_regular_file(tmp_path, capsys):
    blocker = tmp_path / "notes.txt"
    blocker.write_text("a file, not a folder\n")
    assert main([LBF, "qmix", "--t-max", "300", "--out", str(blocker / "runs"), *TINY]) == 2
    line = _one_error_line(capsys.readouterr().err)
    # refused as the command line is parsed, before the run's config is read
    assert line == f"smaclite-train: error: argument --out: {blocker / 'runs'}: {blocker} is a file, not a folder"
    assert blocker.read_text() == "a file, not a folder\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_a_failed_write_leaves_the_files_of_that_name_as_they_were(tmp_path):
    """The final checkpoint of a run can have the step of the one before: if writing it fails, the
    earlier pair (file and checksum) stays intact."""
    state = {"learner": {"w": torch.ones(3)}, "controller": {}}
    checkpoint.save(tmp_path, 100, state, state, None)
    folder = checkpoint.checkpoint_dir(tmp_path)
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    (folder / "model_100.pt.sha256.tmp").symlink_to(FULL)  # the second file of the model's pair fails
    with pytest.raises(RunWriteError, match=r"cannot write .*model_100\.pt\.sha256: No space left on device"):
        checkpoint.save(tmp_path, 100, {**state, "learner": {"w": torch.zeros(3)}}, state, None)
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before
    checkpoint.verify(folder / "model_100.pt")
    checkpoint.verify(folder / "resume_100.pt")


def test_eval_on_a_damaged_model_names_the_newest_intact_one(tmp_path, capsys, reference):
    run = reference
    models = run / "checkpoints"
    newest = models / "model_300.pt"
    original = newest.read_bytes()
    try:
        newest.write_bytes(original[:-10])  # torn
        assert main(["eval", str(run), "--episodes", "2"]) == 2
        line = _one_error_line(capsys.readouterr().err)
        assert line.startswith(f"smaclite-train eval: error: {newest}: damaged (its sha256 ")
        assert line.endswith(f"; the newest intact model before it is model_200.pt (step 200): evaluate that one "
                             f"with --model {models / 'model_200.pt'}")
        assert main(["eval", str(run), "--episodes", "2", "--model", str(models / "model_200.pt")]) == 0
        assert "model_200.pt (step 200)" in capsys.readouterr().out
        for step in (100, 200):
            (models / f"model_{step}.pt.sha256").rename(models / f"model_{step}.pt.sha256.away")
        assert main(["eval", str(run), "--episodes", "2"]) == 2
        assert _one_error_line(capsys.readouterr().err).endswith(f"; no older intact model in {models}")
    finally:
        newest.write_bytes(original)
        for step in (100, 200):
            away = models / f"model_{step}.pt.sha256.away"
            if away.exists():
                away.rename(models / f"model_{step}.pt.sha256")
