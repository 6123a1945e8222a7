"""Configs, buffer, the loop on real small tasks (LBF), checkpoint/resume, the CLI and its errors."""
import dataclasses
import json

import numpy as np
import pytest
import torch

from smaclite_dsr.cli import main
from smaclite_dsr.train import checkpoint
from smaclite_dsr.train.buffer import EpisodeRecorder, ReplayBuffer
from smaclite_dsr.train.config import load_run_config, parse_set, resolve_config
from smaclite_dsr.train.evaluation import run_test_episodes
from smaclite_dsr.train.logger import read_metrics
from smaclite_dsr.train.loop import Run, resolve_sight
from smaclite_dsr.train.policy import load_policy
from smaclite_dsr.train.rollout import make_envs
from smaclite_dsr.train.seeding import TEST, derive_seed
from smaclite_dsr.validate import ConfigError

LBF = "lbf-8x8-2p-2f-coop"

TINY = ["--set", "batch_size=4", "--set", "buffer_size=50", "--set", "hidden_dim=16", "--set", "hypernet_embed=16",
        "--set", "mixing_embed_dim=8", "--set", "test_episodes=4", "--set", "test_parallel_envs=2",
        "--set", "test_interval=200", "--set", "log_interval=100", "--set", "save_interval=300",
        "--set", "target_update_interval=5", "--set", "epsilon_anneal_time=500", "--no-progress"]


# ----- configuration layers ------------------------------------------------------------------------
def test_layers_defaults_trainer_env_kind_and_set():
    lbf = resolve_config(LBF, "qmix")
    smac = resolve_config("5m_vs_6m", "qmix")
    assert lbf.algo.lr == 0.0003 and lbf.algo.epsilon_anneal_time == 200_000 and lbf.test_interval == 50_000
    assert smac.algo.lr == 0.0005 and smac.algo.epsilon_anneal_time == 50_000 and smac.test_interval == 100_000
    assert lbf.algo.mixer == "qmix" and lbf.algo.hidden_dim == 128 and lbf.algo.evaluation_epsilon == 0.05
    assert resolve_config(LBF, "vdn").algo.mixer == "vdn"
    assert resolve_config(LBF, "iql").algo.mixer is None
    cfg = resolve_config(LBF, "qmix", parse_set(["lr=0.01", "sight.ucb_c=1.5", "env_args.episode_limit=20"]),
                         {"seed": 3, "t_max": 1000})
    assert cfg.algo.lr == 0.01 and cfg.sight.ucb_c == 1.5 and cfg.env_args == {"episode_limit": 20}
    assert cfg.seed == 3 and cfg.t_max == 1000
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.seed = 4  # type: ignore[misc]


def test_config_errors_name_the_key_and_the_file(tmp_path):
    with pytest.raises(ConfigError, match="--set no_such_key: no such setting"):
        parse_set(["no_such_key=1"])
    with pytest.raises(ConfigError, match="unknown trainer .nope.; known trainers: .*iql.*qmix.*vdn"):
        resolve_config(LBF, "nope")
    with pytest.raises(ConfigError, match="unknown scenario 'nowhere'; known scenarios: .*5m_vs_6m"):
        resolve_config("nowhere", "qmix")
    bad = tmp_path / "bad.yaml"
    bad.write_text("mixer: qmix\nlr: fast\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: field 'lr': expected a number, got 'fast'"):
        resolve_config(LBF, str(bad))
    bad.write_text("mixer: qmix\nbatchsize: 32\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: field 'batchsize': unknown field"):
        resolve_config(LBF, str(bad))
    bad.write_text("env_overrides:\n  starcraft: {lr: 1}\n")
    with pytest.raises(ConfigError, match="env_overrides.starcraft': unknown env kind"):
        resolve_config(LBF, str(bad))
    with pytest.raises(ConfigError, match="field 'buffer_size': expected at least batch_size"):
        resolve_config(LBF, "qmix", parse_set(["buffer_size=8"]))


# ----- episode storage -----------------------------------------------------------------------------
def test_recorder_and_buffer_pad_and_mask():
    fields = {"obs": ((2, 3), np.float32)}
    rec = EpisodeRecorder(n_envs=2, episode_limit=4, fields=fields, n_agents=2, n_actions=2)
    buf = ReplayBuffer(capacity=3, episode_limit=4, fields=fields, n_agents=2, n_actions=2, derived_state=True)
    avail = np.ones((2, 2, 2), np.int8)
    for t in range(3):
        obs = np.full((2, 2, 3), t, np.float32)
        rec.observe({"obs": obs}, avail)
        rec.act(np.zeros((2, 2), np.int64), np.array([1.0, 2.0]), np.array([t == 1, False]))
        if t == 1:  # env 0 ends after 2 steps at a true terminal
            buf.add(rec.finish(0, {"obs": np.full((2, 3), 9, np.float32)}, avail[0]))
            rec.restart([0])
    buf.add(rec.finish(1, {"obs": np.full((2, 3), 7, np.float32)}, avail[1]))  # env 1: 3 steps, a timeout
    batch = buf.sample(2, np.random.default_rng(0))
    assert batch.obs.shape == (2, 4, 2, 3) and batch.state.shape == (2, 4, 6)
    assert batch.filled.tolist() == [[1, 1, 0], [1, 1, 1]]
    assert batch.terminated.tolist() == [[0, 1, 0], [0, 0, 0]]
    assert batch.obs[0, 2, 0, 0] == 9 and batch.obs[0, 3].abs().sum() == 0  # final obs, then padding
    assert torch.equal(batch.state, batch.obs.reshape(2, 4, 6))  # state rebuilt from the observations
    restored = ReplayBuffer(capacity=3, episode_limit=4, fields=fields, n_agents=2, n_actions=2,
                            derived_state=True)
    restored.load_state_dict(buf.state_dict())
    again = restored.sample(2, np.random.default_rng(0))
    assert torch.equal(again.obs, batch.obs) and torch.equal(again.filled, batch.filled)


@pytest.mark.parametrize("as_terminal", [False, True])
def test_loop_stores_timeouts_as_non_terminal(tmp_path, as_terminal):
    cfg = resolve_config(LBF, "qmix", parse_set(["batch_size=2", "buffer_size=10", "hidden_dim=8",
                                                 "test_episodes=1", "test_parallel_envs=1",
                                                 f"timeout_as_terminal={str(as_terminal).lower()}"]),
                         {"t_max": 150})
    run = Run(resolve_sight(cfg), tmp_path / "run", tensorboard=False)
    try:
        run.train(progress=False)
        n = run.buffer.size
        assert n == 3
        lengths = run.buffer.length[:n]
        assert (lengths == 50).any()
        for i in range(n):
            term = run.buffer.arrays["terminated"][i, :lengths[i]]
            assert term[:-1].sum() == 0
            # an LBF episode that ran to its limit (50 steps) is a timeout: stored as non-terminal,
            # unless timeout_as_terminal (EPyMARL's treatment) asks for a terminal
            assert term[-1] == (1.0 if as_terminal or lengths[i] != 50 else 0.0)
    finally:
        run.close()


# ----- the CLI, checkpoints and resume -------------------------------------------------------------
def _cli(tmp_path, *extra):
    return main([LBF, "qmix", "--out", str(tmp_path), *TINY, *extra])


def test_range_the_env_cannot_serve_fails_before_training(tmp_path, capsys):
    assert _cli(tmp_path, "--dsr", "2,4,10", "--t-max", "100") == 2
    err = capsys.readouterr().err
    assert "cannot use the sight ranges 2,4,10" in err and "above the maximum sight range 8" in err
    assert "run " not in err  # refused before the run was set up
    assert not any(tmp_path.rglob("config.yaml"))
    assert main([LBF, "qmix", "--set", "lr_typo=1"]) == 2
    assert "no such setting" in capsys.readouterr().err


def test_resume_continues_exactly_like_an_uninterrupted_run(tmp_path, capsys, monkeypatch):
    full, part = tmp_path / "full", tmp_path / "part"
    assert _cli(full, "--dsr", "2,4,8", "--t-max", "600") == 0
    run_full = full / LBF / "qmix" / "dsr2-4-8" / "seed0"
    run_part = part / LBF / "qmix" / "dsr2-4-8" / "seed0"
    # kill the second run after its checkpoint at 300, once it has logged a test point at 400
    original = Run.log_summaries

    def killed(self, *args):
        if self.counters.t_env >= 450:
            raise KeyboardInterrupt
        return original(self, *args)

    monkeypatch.setattr(Run, "log_summaries", killed)
    assert _cli(part, "--dsr", "2,4,8", "--t-max", "600") == 130
    monkeypatch.setattr(Run, "log_summaries", original)
    assert [r["step"] for r in read_metrics(run_part)][-1] == 400
    assert checkpoint.load_resume(run_part)["t_env"] == 300
    # the same command again refuses to overwrite the run
    assert _cli(part, "--dsr", "2,4,8", "--t-max", "600") == 2
    assert "--resume" in capsys.readouterr().err
    assert main(["--resume", str(run_part), "--no-progress"]) == 0
    assert read_metrics(run_part) == read_metrics(run_full)
    assert [r["step"] for r in read_metrics(run_full)] == [50, 200, 400, 600]
    a = checkpoint.load_model(checkpoint.latest_model(run_full))
    b = checkpoint.load_model(checkpoint.latest_model(run_part))
    assert a["t_env"] == b["t_env"] == 600
    for key, value in a["learner"]["agent"].items():
        assert torch.equal(value, b["learner"]["agent"][key]), key
    assert a["controller"] == b["controller"]
    # eval on the finished run
    capsys.readouterr()
    assert main(["eval", str(run_full), "--episodes", "4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out["t_env"] == 600 and out["episodes"] == 4 and out["sight_range"] in (2.0, 4.0, 8.0)


def _replay_last_test(run, capsys) -> None:
    """A finished run's policy, restored by `load_policy` and by `smaclite-train eval`, plays the run's
    last test point again (the same seed, envs and episodes) and gets the numbers the run logged."""
    points, cfg = read_metrics(run), load_run_config(run)
    last, seed = points[-1], derive_seed(cfg.seed, TEST, len(points) - 1)
    logged = (last["test/return_mean"], last["test/return_std"], last["test/ep_length_mean"])
    ranges = ({k[len("sight/eval_range_"):]: v for k, v in last.items() if k.startswith("sight/eval_range_")}
              or last["sight/eval_range"])
    policy = load_policy(run)
    assert policy.t_env == last["step"] == cfg.t_max and policy.eval_ranges() == ranges
    env = make_envs(cfg, min(cfg.test_parallel_envs, cfg.test_episodes), seed=seed)
    try:
        result = run_test_episodes(policy.learner, env, cfg.test_episodes, policy.eval_sight(), seed)
    finally:
        env.close()
    assert (result["return_mean"], result["return_std"], result["ep_length_mean"]) == logged
    assert result.get("win_rate") == last.get("test/win_rate")
    capsys.readouterr()
    assert main(["eval", str(run), "--seed", str(seed), "--json"]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert (out["return_mean"], out["return_std"], out["ep_length_mean"]) == logged
    assert out["episodes"] == cfg.test_episodes and out["sight_range"] == ranges and out["t_env"] == cfg.t_max


def test_load_policy_and_eval_replay_the_last_test_point(tmp_path, capsys):
    assert _cli(tmp_path, "--dsr", "2,4,8", "--t-max", "400") == 0
    _replay_last_test(tmp_path / LBF / "qmix" / "dsr2-4-8" / "seed0", capsys)


def test_load_policy_and_eval_replay_the_last_test_point_per_type(tmp_path, capsys):
    """Per-type DSR: each test episode's agents play their groups' best ranges, in `Run` and in eval alike."""
    assert main(["3s5z", "qmix", "--dsr-per-type", "stalker=3,9", "zealot=3,9", "--t-max", "300",
                 "--out", str(tmp_path), "--set", "env_args.episode_limit=30", *TINY]) == 0
    _replay_last_test(tmp_path / "3s5z" / "qmix" / "dsrtype_stalker3-9_zealot3-9" / "seed0", capsys)


def test_same_seed_same_metrics_and_event_files(tmp_path):
    for name in ("a", "b"):
        assert _cli(tmp_path / name, "--t-max", "250", "--schedule", "2,4,8") == 0
    rows = [read_metrics(tmp_path / n / LBF / "qmix" / "schedule2-4-8" / "seed0") for n in ("a", "b")]
    assert rows[0] == rows[1] and len(rows[0]) >= 2
    run = tmp_path / "a" / LBF / "qmix" / "schedule2-4-8" / "seed0"
    assert list(run.glob("events.out.tfevents.*"))
    cfg = load_run_config(run)
    assert cfg.sight.mode == "schedule" and cfg.algo.batch_size == 4


@pytest.mark.parametrize("trainer", ["vdn", "iql"])
def test_smoke_run_per_trainer(tmp_path, trainer):
    assert main([LBF, trainer, "--out", str(tmp_path), *TINY, "--t-max", "250", "--sight", "4"]) == 0
    run = tmp_path / LBF / trainer / "sight4" / "seed0"
    cfg = load_run_config(run)
    assert cfg.algo.mixer == ("vdn" if trainer == "vdn" else None) and cfg.sight.ranges == (4.0,)
    assert [r["sight/eval_range"] for r in read_metrics(run)] == [4.0, 4.0, 4.0]


def test_generalisation_test_on_larger_teams(tmp_path):
    """CAMA's test: the policy trained on dt-sz's 3-5 units a side also plays teams of 6 and 7."""
    sets = parse_set(["batch_size=2", "buffer_size=8", "hidden_dim=8", "attn_embed_dim=8", "hypernet_embed=8",
                      "training_iters=1", "parallel_envs=2", "test_episodes=2", "test_parallel_envs=2",
                      "test_interval=100000", "env_args.test_sizes=[6, 7]", "env_args.episode_limit=20",
                      "test_generalisation=true"])
    cfg = resolve_sight(resolve_config("dt-sz", "im_qatten", sets, {"t_max": 60}))
    run = Run(cfg, tmp_path / "run", tensorboard=False)
    try:
        assert run.gen_env.n_agents == run.env.n_agents == 7  # both padded to the largest team
        result = run.train(progress=False)
        teams = run.gen_env.get_env_info()
    finally:
        run.close()
    assert 0.0 <= result["test/gen_win_rate"] <= 1.0 and "test/gen_return_mean" in result
    assert "test/win_rate" in result and teams["n_agents"] == 7
    lbf = resolve_sight(resolve_config(LBF, "qmix", parse_set(["test_generalisation=true"])))
    with pytest.raises(ValueError, match="not a dynamic-team map"):
        Run(lbf, tmp_path / "lbf", tensorboard=False)
