"""`overlap_collection`: the parallel runner's rounds played in a collector process while the learner
updates. The lag is exactly one update, a stopped run resumes exactly, and the policy still learns."""
import dataclasses

import pytest
import torch

from smaclite_dsr.cli import main
from smaclite_dsr.sight import spec_from_cli
from smaclite_dsr.train import checkpoint, parse_set, resolve_config, resolve_sight
from smaclite_dsr.train.evaluation import run_test_episodes
from smaclite_dsr.train.logger import read_metrics
from smaclite_dsr.train.loop import Run
from smaclite_dsr.validate import ConfigError

LBF = "lbf-8x8-2p-2f-coop"
MAPPO_TINY = ["--set", "overlap_collection=true", "parallel_envs=3", "batch_size=3", "buffer_size=3", "hidden_dim=16",
              "test_episodes=3", "test_parallel_envs=3", "test_interval=400", "log_interval=200", "save_interval=400",
              "--no-progress"]


def _run(tmp_path, trainer, sets, t_max, seed=0, scenario=LBF, sight=None):
    cfg = resolve_config(scenario, trainer, parse_set(["overlap_collection=true", *sets]), {"t_max": t_max, "seed": seed})
    if sight:
        cfg = dataclasses.replace(cfg, sight=spec_from_cli(None, sight, None, None, None, base=cfg.sight))
    return Run(resolve_sight(cfg), tmp_path / trainer, tensorboard=False)


def test_overlap_needs_the_parallel_runner():
    with pytest.raises(ConfigError, match="overlap_collection.*unless runner is parallel"):
        resolve_config(LBF, "qmix", parse_set(["overlap_collection=true"]))


def test_per_type_ranges_are_refused_with_a_reason(tmp_path):
    cfg = resolve_config("MMM2", "mappo", parse_set(["overlap_collection=true"]), {"t_max": 10})
    cfg = dataclasses.replace(cfg, sight=spec_from_cli(None, None, None, None, None, base=cfg.sight,
                                                       per_type=["marine=3,6", "marauder=3,6", "medivac=6,9"]))
    with pytest.raises(ValueError, match="overlap_collection: per-type sight ranges are not supported"):
        Run(resolve_sight(cfg), tmp_path / "run", tensorboard=False)


def test_each_round_is_played_by_the_weights_from_before_the_previous_update(tmp_path):
    run = _run(tmp_path, "mappo", ["hidden_dim=8", "test_episodes=2", "test_parallel_envs=2"], t_max=1, sight="2,4,8")
    try:
        sent, before_update = [], []
        start_round, train = run.collector.start_round, run.learner.train

        def spy_round(weights, ranges, t_env):
            sent.append({k: torch.from_numpy(v.copy()) for k, v in weights["agent"].items()})
            return start_round(weights, ranges, t_env)

        def spy_train(batch, episode):
            before_update.append({k: v.detach().clone() for k, v in run.learner.agent.state_dict().items()})
            return train(batch, episode)

        run.collector.start_round, run.learner.train = spy_round, spy_train
        run.cfg = dataclasses.replace(run.cfg, t_max=1500)  # at least 3 rounds of 10 episodes of <= 50 steps
        run.train(progress=False)
    finally:
        run.close()
    # one round per update; round 0 is played at once, and round k + 1 starts before update k, with the
    # weights from before update k (the synchronous loop would play it with the weights after it)
    rounds = len(sent)
    assert rounds >= 3 and len(before_update) == rounds
    assert all(torch.equal(sent[0][name], before_update[0][name]) for name in sent[0])
    for k in range(rounds - 1):
        assert all(torch.equal(sent[k + 1][name], before_update[k][name]) for name in sent[k + 1]), k
    assert not all(torch.equal(sent[2][name], sent[1][name]) for name in sent[1])  # the updates moved the policy


def test_a_stopped_overlapped_run_resumes_exactly(tmp_path, monkeypatch):
    args = ["3m", "mappo", "--sight", "9", "--t-max", "1600", *MAPPO_TINY]
    assert main([*args, "--out", str(tmp_path / "full")]) == 0
    original = Run.log_summaries

    def stopped(self, *a):  # stops after the checkpoint at 400, with a round in flight in the collector
        if self.counters.t_env >= 600:
            raise KeyboardInterrupt
        return original(self, *a)

    monkeypatch.setattr(Run, "log_summaries", stopped)
    assert main([*args, "--out", str(tmp_path / "part")]) == 130
    monkeypatch.setattr(Run, "log_summaries", original)
    part, full = (tmp_path / p / "3m" / "mappo" / "sight9" / "seed0" for p in ("part", "full"))
    assert 400 <= checkpoint.load_resume(part)["t_env"] < 600
    assert main(["--resume", str(part), "--no-progress"]) == 0
    assert read_metrics(part) == read_metrics(full) and len(read_metrics(full)) >= 4
    a, b = (checkpoint.load_model(checkpoint.latest_model(r)) for r in (full, part))
    assert a["t_env"] == b["t_env"] >= 1600
    for net in ("agent", "critic"):
        for key, value in a["learner"][net].items():
            assert torch.equal(value, b["learner"][net][key]), f"{net}.{key}"


def test_overlapped_mappo_clearly_beats_a_random_policy_on_small_lbf(tmp_path):
    """As tests/test_ppo.py's check of the synchronous loop (30k env steps, the shipped trainer file,
    seed 0), with the collection overlapped."""
    run = _run(tmp_path, "mappo", ["test_episodes=40", "test_interval=1000000", "log_interval=1000000",
                                   "save_interval=1000000", "save_buffer=false"], t_max=30_000)
    try:
        untrained = run_test_episodes(run.learner, run.test_env, 40, 8.0, seed=7)["return_mean"]
        run.train(progress=False)
        trained = run_test_episodes(run.learner, run.test_env, 40, 8.0, seed=7)["return_mean"]
    finally:
        run.close()
    assert untrained <= 0.05 and trained >= 0.1 and trained >= 4 * max(untrained, 0.01), (untrained, trained)
