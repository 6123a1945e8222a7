"""`smaclite-train scenarios` and `smaclite-train replay`, run as a user runs them."""
import re
import subprocess
import sys

from PIL import Image

from smaclite_dsr.scenario import scenario_path


def cli(*args):
    return subprocess.run([sys.executable, "-m", "smaclite_dsr.cli", *args], capture_output=True, text=True)


def test_scenarios_lists_maps_with_sizes():
    out = cli("scenarios", "--state", "global")
    assert out.returncode == 0, out.stderr
    line = next(row for row in out.stdout.splitlines() if row.startswith("MMM2 "))
    assert line.split()[:7] == ["MMM2", "combat", "10", "18", "176", "322", "180"]


def test_replay_writes_an_animated_gif(tmp_path):
    path = tmp_path / "replay.gif"
    out = cli("replay", "3s5z", "--out", str(path), "--seed", "1", "--sight", "6")
    assert out.returncode == 0, out.stderr
    assert "d=6" in out.stdout
    frames, steps = re.search(r"\((\d+) frames, (\d+) steps\)", out.stdout).groups()
    assert int(frames) == int(steps) + 1  # the start, then one frame after each step
    with Image.open(path) as gif:
        assert gif.n_frames == int(frames)


def test_replay_of_a_dynamic_team_map_and_bad_suffix(tmp_path):
    short = tmp_path / "dt-short.yaml"  # dt-sz with a 20-step limit, to keep the test short
    short.write_text(scenario_path("dt-sz").read_text().replace("episode_limit: 150", "episode_limit: 20"))
    out = cli("replay", str(short), "--out", str(tmp_path / "dt.gif"), "--seed", "0", "--policy", "stop")
    assert out.returncode == 0, out.stderr
    assert "(21 frames, 20 steps)" in out.stdout
    bad = cli("replay", "3m", "--out", str(tmp_path / "replay.avi"))
    assert bad.returncode != 0 and "a replay is a .gif or an .mp4 file" in bad.stderr


def test_replay_unknown_scenario_lists_known():
    out = cli("replay", "4m_vs_5m")
    assert out.returncode != 0
    assert "unknown scenario '4m_vs_5m'" in out.stderr and "8m_vs_9m" in out.stderr
