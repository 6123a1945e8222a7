"""Learning: QMIX and VDN clearly beat a random policy on a small combat map within a CI-sized budget.

The map is SMAC's 3m (3 marines a side), written here as a scenario file; the budget is 10k env
steps with a short epsilon anneal. A random policy (epsilon 1) returns about 1.8 of 20 there; the
trained policies are asked for more than twice that, over 50 test episodes. At this budget QMIX's
test return over seeds 0-5 was 7.4, 5.0, 5.3, 7.8, 0.3 and 5.4 (seed 4 does not take off), and float
rounding alone (an exact change of the GRU's arithmetic) moved single seeds by up to 1.2: a margin
tighter than that tests the seed, not the learner.
"""
import dataclasses
import textwrap

import pytest

from smaclite_dsr.train.config import parse_set, resolve_config
from smaclite_dsr.train.evaluation import run_test_episodes
from smaclite_dsr.train.loop import Run, resolve_sight

MAP_3M = textwrap.dedent("""\
    name: 3m
    kind: combat
    description: "3 marines against 3 marines (SMAC's 3m)"
    episode_limit: 60
    map: {size: [32, 32], playable: [0, 8, 32, 24]}
    allies: [{at: [9, 16], units: {marine: 3}}]
    enemies: [{at: [23, 16], units: {marine: 3}}]
    attack_point: [9, 16]
    unit_types: []
    spawn_jitter: 0.5
    sight_range: 9
    return_scale: 20
    """)


@pytest.mark.parametrize("trainer", ["qmix", "vdn"])
def test_beats_a_random_policy_on_3m(tmp_path, trainer):
    scenario = tmp_path / "3m.yaml"
    scenario.write_text(MAP_3M)
    sets = parse_set(["epsilon_anneal_time=5000", "hidden_dim=64", "buffer_size=500", "test_interval=100000",
                      "test_episodes=50", "log_interval=100000", "save_interval=100000", "save_buffer=false"])
    cfg = resolve_sight(resolve_config(str(scenario), trainer, sets, {"t_max": 10_000, "seed": 1}))
    run = Run(cfg, tmp_path / "run", tensorboard=False)
    try:
        trained = run.train(progress=False)["test/return_mean"]
        random_learner = run.learner
        random_learner.cfg = dataclasses.replace(random_learner.cfg, evaluation_epsilon=1.0)
        random = run_test_episodes(random_learner, run.test_env, 50, 9.0, seed=7)["return_mean"]
    finally:
        run.close()
    assert trained > 2 * random, (trained, random)
