"""benchmarks/value_check.py: the discounted return it puts beside Q_tot, against a hand computation,
and its line for every model of a real (tiny) QMIX run on 3m."""
import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import torch

from smaclite_dsr.cli import main

SCRIPT = Path(__file__).resolve().parent.parent / "benchmarks" / "value_check.py"
spec = importlib.util.spec_from_file_location("value_check", SCRIPT)
value_check = importlib.util.module_from_spec(spec)
spec.loader.exec_module(value_check)


def test_discounted_returns_by_hand():
    rewards = torch.tensor([[1.0, 2.0, 3.0], [1.0, 1.0, 0.0]])
    filled = torch.tensor([[1.0, 1.0, 1.0], [1.0, 1.0, 0.0]])
    ends = torch.tensor([[0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])  # the second episode: a bootstrapped timeout
    g = value_check.discounted_returns(rewards, ends, filled, 0.5, tail=torch.tensor([99.0, 10.0]))
    # 1st: 3; 2 + 0.5 * 3; 1 + 0.5 * 3.5 (its terminal ignores the tail). 2nd: 1 + 0.5 * 10; 1 + 0.5 * 6
    assert g.tolist() == [[2.75, 3.5, 3.0], [4.0, 6.0, 0.0]]
    assert value_check.discounted_returns(rewards, ends, filled, 0.5)[1].tolist() == [1.5, 1.0, 0.0]


def test_a_line_for_every_model_of_a_run(tmp_path):
    tiny = ["--set", "batch_size=4", "--set", "buffer_size=50", "--set", "hidden_dim=16", "--set", "hypernet_embed=16",
            "--set", "mixing_embed_dim=8", "--set", "test_episodes=2", "--set", "test_parallel_envs=2",
            "--set", "test_interval=150", "--set", "save_interval=150", "--set", "timeout_as_terminal=true",
            "--no-progress"]
    assert main(["3m", "qmix", "--out", str(tmp_path), "--t-max", "300", *tiny]) == 0
    run = next(tmp_path.glob("3m/qmix/*/seed0"))
    out = subprocess.run([sys.executable, str(SCRIPT), str(run), "--episodes", "12"], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.strip().splitlines()
    assert len(lines) == len(list((run / "checkpoints").glob("model_*.pt"))) >= 2
    for line in lines:
        m = re.search(r"win (\S+), length (\S+), .*Q_tot at the first step against earned (-?[\d.]+) vs (-?[\d.]+)",
                      line)
        assert m, line
        assert 0 <= float(m.group(1)) <= 1 and 1 <= float(m.group(2)) <= 60  # 3m's episode limit


def test_a_run_of_another_learner_is_refused(tmp_path):
    assert main(["lbf-8x8-2p-2f-coop", "mappo", "--out", str(tmp_path), "--t-max", "200", "--set", "test_interval=100",
                 "--set", "save_interval=100", "--set", "test_episodes=2", "--no-progress"]) == 0
    run = next(tmp_path.glob("lbf-8x8-2p-2f-coop/mappo/*/seed0"))
    out = subprocess.run([sys.executable, str(SCRIPT), str(run)], capture_output=True, text=True, timeout=300)
    assert out.returncode == 1 and "reads Q-learning runs" in out.stderr
