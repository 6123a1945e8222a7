"""Nothing different: a reseeded combat env plays as a fresh one, and a combat-map run killed after a
checkpoint and resumed ends with the uninterrupted run's metrics and weights, bit for bit."""
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import torch

from smaclite_dsr import make_vec_env
from smaclite_dsr.cli import main
from smaclite_dsr.train import checkpoint
from smaclite_dsr.train.logger import read_metrics, read_sight_log
from smaclite_dsr.train.loop import Run

QMIX_TINY = ["--set", "batch_size=4", "buffer_size=40", "hidden_dim=16", "hypernet_embed=16", "mixing_embed_dim=8",
             "test_episodes=4", "test_parallel_envs=2", "test_interval=300", "log_interval=150",
             "save_interval=300", "target_update_interval=5", "epsilon_anneal_time=600", "--no-progress"]
MAPPO_TINY = ["--set", "parallel_envs=3", "batch_size=3", "buffer_size=3", "hidden_dim=16", "test_episodes=3",
              "test_parallel_envs=3", "test_interval=400", "log_interval=200", "save_interval=400", "--no-progress"]


def _play(env, steps, seed):
    rng = np.random.default_rng(seed)
    frames = []
    for _ in range(steps):
        u = rng.random(env.get_avail_actions().shape) * env.get_avail_actions()
        env.step(u.argmax(-1))
        frames.append((env.get_obs().copy(), env.world.pos.copy(), env.world.hp.copy()))
    return frames


@pytest.mark.parametrize("scenario", ["3m", "MMM2", "3s5z", "dt-sz"])
def test_a_seeded_reset_after_play_equals_a_fresh_env(scenario):
    fresh = make_vec_env(scenario, 3, seed=0)
    fresh.reset(seed=5)
    expected = _play(fresh, 40, 1)
    used = make_vec_env(scenario, 3, seed=0)
    used.reset(seed=3)
    _play(used, 97, 2)  # contacts, deaths, autoresets: the pymunk spaces now carry history
    used.reset(seed=5)
    for t, (a, b) in enumerate(zip(expected, _play(used, 40, 1))):
        for x, y in zip(a, b):
            np.testing.assert_array_equal(x, y, err_msg=f"{scenario}: step {t + 1} differs from a fresh env")


def _run_dir(out, trainer, variant="sight9"):
    return out / "3m" / trainer / variant / "seed0"


def _same_final_weights(a_dir, b_dir):
    a, b = (checkpoint.load_model(checkpoint.latest_model(r)) for r in (a_dir, b_dir))
    assert a["t_env"] == b["t_env"]
    for net in ("agent", "mixer", "critic"):
        for key, value in a["learner"].get(net, {}).items():
            assert torch.equal(value, b["learner"][net][key]), f"{net}.{key}"
    assert a["controller"] == b["controller"]
    return a["t_env"]


def test_qmix_on_3m_killed_by_sigkill_after_a_checkpoint_resumes_exactly(tmp_path):
    args = ["3m", "qmix", "--sight", "9", "--t-max", "1500", *QMIX_TINY]
    assert main([*args, "--out", str(tmp_path / "full")]) == 0
    part = _run_dir(tmp_path / "part", "qmix")
    proc = subprocess.Popen([sys.executable, "-m", "smaclite_dsr.cli", *args, "--out", str(tmp_path / "part")],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.time() + 120
    while not list((part / "checkpoints").glob("resume_*.pt.sha256")) and proc.poll() is None \
            and time.time() < deadline:  # the first complete checkpoint
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)  # no handler runs: whatever was half-written stays half-written
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, proc.stderr.read().decode()
    killed_at = checkpoint.load_resume(part)["t_env"]
    assert killed_at < 1500
    assert main(["--resume", str(part), "--no-progress"]) == 0
    full = _run_dir(tmp_path / "full", "qmix")
    assert read_metrics(part) == read_metrics(full) and read_sight_log(part) == read_sight_log(full)
    assert [r["step"] for r in read_metrics(full)][-1] >= 1500
    assert _same_final_weights(full, part) >= 1500


@pytest.mark.parametrize("overlap", [False, True])
def test_mappo_on_3m_stopped_after_a_checkpoint_resumes_exactly(tmp_path, monkeypatch, overlap):
    """Also with the collection overlapped with the updates: stopped while a round is in flight."""
    args = ["3m", "mappo", "--sight", "9", "--t-max", "1600", *MAPPO_TINY, "--set", f"overlap_collection={overlap}"]
    assert main([*args, "--out", str(tmp_path / "full")]) == 0
    original = Run.log_summaries

    def stopped(self, *a):  # the loop's equivalent of a kill: it stops after the checkpoint at 400
        if self.counters.t_env >= 600:
            raise KeyboardInterrupt
        return original(self, *a)

    monkeypatch.setattr(Run, "log_summaries", stopped)
    assert main([*args, "--out", str(tmp_path / "part")]) == 130
    monkeypatch.setattr(Run, "log_summaries", original)
    part, full = _run_dir(tmp_path / "part", "mappo"), _run_dir(tmp_path / "full", "mappo")
    assert 400 <= checkpoint.load_resume(part)["t_env"] < 600
    assert main(["--resume", str(part), "--no-progress"]) == 0
    assert read_metrics(part) == read_metrics(full) and len(read_metrics(full)) >= 4
    assert read_sight_log(part) == read_sight_log(full) and len(read_sight_log(full)) >= 8
    assert _same_final_weights(full, part) >= 1600
