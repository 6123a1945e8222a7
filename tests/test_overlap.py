"""`overlap_collection`: the parallel runner's rounds played in a collector process while the learner
updates. The lag is exactly one update; what cannot be overlapped is refused with a reason. (That a
stopped overlapped run resumes exactly is in test_resume.py, that it learns in test_ppo.py.)"""
import dataclasses

import pytest
import torch

from smaclite_dsr.sight import spec_from_cli
from smaclite_dsr.train.config import parse_set, resolve_config
from smaclite_dsr.train.loop import Run, resolve_sight
from smaclite_dsr.validate import ConfigError

LBF = "lbf-8x8-2p-2f-coop"


def _run(tmp_path, trainer, sets, t_max, sight=None):
    cfg = resolve_config(LBF, trainer, parse_set(["overlap_collection=true", *sets]), {"t_max": t_max})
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
