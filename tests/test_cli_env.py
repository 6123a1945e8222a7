"""`smaclite-train scenarios` and `smaclite-train replay`, run as a user runs them."""
import subprocess
import sys

from PIL import Image


def cli(*args):
    return subprocess.run([sys.executable, "-m", "smaclite_dsr.cli", *args], capture_output=True, text=True)


def test_scenarios_lists_maps_with_sizes():
    out = cli("scenarios", "--state", "global")
    assert out.returncode == 0, out.stderr
    line = next(l for l in out.stdout.splitlines() if l.startswith("MMM2 "))
    assert line.split()[:7] == ["MMM2", "combat", "10", "18", "176", "322", "180"]


def test_replay_writes_an_animated_gif(tmp_path):
    path = tmp_path / "replay.gif"
    out = cli("replay", "3s5z", "--out", str(path), "--seed", "1", "--sight", "6")
    assert out.returncode == 0, out.stderr
    assert "d=6" in out.stdout
    with Image.open(path) as gif:
        assert gif.n_frames > 5


def test_replay_unknown_scenario_lists_known():
    out = cli("replay", "4m_vs_5m")
    assert out.returncode != 0
    assert "unknown scenario '4m_vs_5m'" in out.stderr and "8m_vs_9m" in out.stderr
