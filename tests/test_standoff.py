"""benchmarks/standoff.py: the nearest-enemy gaps it measures, against a hand computation, and its line for
a real (tiny) QMIX run on 3m."""
import importlib.util
import re
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from smaclite_dsr.cli import main

SCRIPT = Path(__file__).resolve().parent.parent / "benchmarks" / "standoff.py"
spec = importlib.util.spec_from_file_location("standoff", SCRIPT)
standoff = importlib.util.module_from_spec(spec)
spec.loader.exec_module(standoff)


def test_nearest_gaps_by_hand():
    # one env: agents at (0, 0) and (10, 0); enemies at (3, 4) (range 5) and (10, 8) (range 6), and a dead
    # one at (0, 1); every radius 0.5, so gaps are centre distances less 1
    view = SimpleNamespace(
        n_agents=2, pos=np.array([[[0.0, 0.0], [10.0, 0.0], [3.0, 4.0], [10.0, 8.0], [0.0, 1.0]]]),
        alive=np.array([[True, True, True, True, False]]), radius=np.full((1, 5), 0.5),
        attack_range=np.array([[5.0, 5.0, 5.0, 6.0, 9.0]]))
    gap, reach = standoff.nearest_gaps(view)
    # agent 0: enemy at distance 5 (gap 4, range 5); agent 1: (3, 4) at sqrt(49 + 16) ~ 8.06, (10, 8) at 8
    assert np.allclose(gap, [[4.0, 7.0]]) and reach.tolist() == [[5.0, 6.0]]
    view.alive[0, 1] = False
    assert np.isinf(standoff.nearest_gaps(view)[0][0, 1])


def test_a_line_for_a_model(tmp_path):
    tiny = ["--set", "batch_size=4", "--set", "buffer_size=50", "--set", "hidden_dim=16", "--set", "hypernet_embed=16",
            "--set", "mixing_embed_dim=8", "--set", "test_episodes=2", "--set", "test_parallel_envs=2",
            "--set", "test_interval=150", "--set", "save_interval=150", "--no-progress"]
    assert main(["3m", "qmix", "--out", str(tmp_path), "--t-max", "300", *tiny]) == 0
    run = next(tmp_path.glob("3m/qmix/*/seed0"))
    out = subprocess.run([sys.executable, str(SCRIPT), str(run), "--episodes", "12"], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    line = out.stdout.strip()
    m = re.search(r"within its reach (\S+), out of reach within 9 (\S+), beyond 9 (\S+)$", line)
    assert m or re.search(r"no episode of 12 timed out$", line), line
    if m:
        assert abs(sum(float(x) for x in m.groups()) - 1) < 0.02
