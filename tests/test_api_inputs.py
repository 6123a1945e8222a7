"""Bad API input gets a clear error naming the argument and the value: sight ranges, env ids, n_envs,
seeds, a closed env, the scenario argument, PettingZoo actions (with a hypothesis property test), the
CLI's flags."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import smaclite_dsr
from smaclite_dsr.cli import main


@pytest.fixture(scope="module")
def vec():
    env = smaclite_dsr.make_vec_env("3m", 4, seed=0)
    env.reset()
    return env


@pytest.mark.parametrize("d,message", [
    ([6, 9], r"sight range: expected one value or 4 \(one per env\), got 2 values: \[6, 9\]"),
    ([[6, 9]] * 4, r"sight range: expected one value or 4 \(one per env\), got \(4, 2\)"),
    ("9", r"sight range must be a number or a list of numbers, got '9'"),
    (True, r"sight range must be a number or a list of numbers, got True"),
    ([9, True, 9, 9], r"sight range must be numbers \(not bool values\)"),
    (["9"] * 4, r"sight range must be numbers \(not str"),
    (float("nan"), r"sight range must be positive and finite, got nan"),
    (-3, r"sight range must be positive and finite, got -3"),
])
def test_bad_sight_ranges_are_named(vec, d, message):
    with pytest.raises(ValueError, match=message):
        vec.set_sight_range(d)
    with pytest.raises(ValueError, match=message):
        vec.reset(sight_range=d)
    with pytest.raises(ValueError, match=message.replace("4 \\(", "1 \\(") if "one per env" in message else message):
        smaclite_dsr.make_vec_env("3m", 1 if "one per env" in message else 4, sight_range=d)


def test_sight_ranges_per_env_and_env_ids(vec):
    with pytest.raises(ValueError, match=r"sight range must be a number or a list of numbers, got None"):
        vec.set_sight_range(None)  # (reset and make_vec_env take None as "keep" and "the scenario's")
    vec.set_sight_range([3, 6, 9, 12])
    assert vec.sight_range.tolist() == [3, 6, 9, 12]
    vec.set_sight_range([5, 7], env_ids=[1, 3])
    assert vec.sight_range.tolist() == [3, 5, 9, 7]
    with pytest.raises(ValueError, match=r"sight range: expected one value or 2 \(one per env\), got 3 values"):
        vec.set_sight_range([1, 2, 3], env_ids=[0, 1])
    for ids in ([-1], [4], [0.5], ["0"], [True]):
        with pytest.raises(ValueError, match=rf"env_ids must be integers in 0\.\.3, got {ids!r}".replace("[", r"\[")):
            vec.set_sight_range(6, env_ids=ids)
    assert vec.sight_range.tolist() == [3, 5, 9, 7]  # nothing changed


@pytest.mark.parametrize("n", [-1, 0, 1.5, "4", None, True])
def test_bad_n_envs(n):
    with pytest.raises(ValueError, match=rf"n_envs must be a positive integer, got {n!r}"):
        smaclite_dsr.make_vec_env("3m", n)
    with pytest.raises(ValueError, match="n_envs must be a positive integer"):
        smaclite_dsr.make_vec_env("lbf-8x8-2p-2f-coop", n)


@pytest.mark.parametrize("seed", [1.5, -1, "3", True])
def test_bad_seeds(vec, seed):
    with pytest.raises(ValueError, match=rf"seed must be None or a non-negative integer, got {seed!r}"):
        vec.reset(seed=seed)
    with pytest.raises(ValueError, match="seed must be None or a non-negative integer"):
        smaclite_dsr.make_env("3m", seed=seed)


def test_large_seeds_work_and_differ():
    a, b = (smaclite_dsr.make_env("3m", seed=s) for s in (2 ** 64, 2 ** 64 + 1))
    assert not np.array_equal(a.reset()[0], b.reset()[0])  # spawn jitter from the seed


def test_a_closed_env_says_so():
    for name in ("3m", "lbf-8x8-2p-2f-coop"):
        env = smaclite_dsr.make_env(name, seed=0)
        env.reset()
        env.close()
        for call in (lambda: env.step([1] * env.n_agents), env.reset, env.get_obs, env.get_avail_actions):
            with pytest.raises(RuntimeError, match=f"{env.name}: this env is closed; make a new one"):
                call()


@pytest.mark.parametrize("scenario", [None, 3, ["3m"]])
def test_make_env_names_a_bad_scenario(scenario):
    with pytest.raises(ValueError, match=rf"scenario must be a scenario name .*got {scenario!r}".replace("[", r"\[")):
        smaclite_dsr.make_env(scenario)


# ----- PettingZoo ------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def pz():
    env = smaclite_dsr.parallel_env("3m", seed=0)
    env.reset()
    return env


@pytest.mark.parametrize("actions,error,message", [
    ({"agent_0": 1, "agent_1": 1, "agent_2": 1, "agent_9": 1}, ValueError, r"unknown or inactive agents \['agent_9'\]"),
    ({"agent_0": 2.7, "agent_1": 1, "agent_2": 1}, ValueError, r"agent_0: an action is an integer in 0\.\.8, got 2\.7"),
    ({"agent_0": True, "agent_1": 1, "agent_2": 1}, ValueError, r"agent_0: an action is an integer .*got True"),
    ({"agent_0": "5", "agent_1": 1, "agent_2": 1}, ValueError, r"agent_0: an action is an integer .*got '5'"),
    ({"agent_0": 2 ** 70, "agent_1": 1, "agent_2": 1}, ValueError, r"agent_0: an action is an integer"),
    ({}, ValueError, r"missing actions for \['agent_0', 'agent_1', 'agent_2'\]"),
    ([1, 1, 1], ValueError, r"actions must be a dict of agent name -> action, got list"),
])
def test_pettingzoo_bad_actions(pz, actions, error, message):
    with pytest.raises(error, match=message):
        pz.step(actions)


def test_pettingzoo_step_before_reset_or_after_the_end():
    env = smaclite_dsr.parallel_env("3m", seed=0)
    with pytest.raises(RuntimeError, match=r"no agent is live: call reset\(\)"):
        env.step({})
    env.reset()
    while env.agents:
        obs = env._observations()
        env.step({a: int(np.flatnonzero(obs[a]["action_mask"])[0]) for a in env.agents})
    with pytest.raises(RuntimeError, match=r"no agent is live: call reset\(\)"):
        env.step({"agent_0": 1})


@settings(max_examples=100, deadline=2_000, derandomize=True)
@given(values=st.lists(st.one_of(st.integers(-3, 12), st.integers(), st.floats(), st.booleans(), st.text(max_size=2),
                                 st.none()), min_size=3, max_size=3),
       extra=st.booleans())
def test_pettingzoo_fuzzed_actions_step_or_are_refused(values, extra):
    env = smaclite_dsr.parallel_env("3m", seed=0)
    obs, _ = env.reset(seed=0)
    actions = dict(zip(env.agents, values))
    if extra:
        actions["agent_7"] = 1
    valid = not extra and all(isinstance(v, int) and not isinstance(v, bool) and 0 <= v < 9
                              and obs[a]["action_mask"][v] for a, v in actions.items())
    try:
        env.step(actions)
    except ValueError as exc:
        assert not valid, exc
        return
    assert valid, actions


# ----- the CLI ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("args,message", [
    (["--t-max", "-5"], "command line: field 't_max': expected a positive integer, got -5"),
    (["--seed", str(2 ** 64)], "command line: field 'seed': expected an integer in 0..18446744073709551615"),
    (["--set", "lr=-1"], "--set lr: field 'lr': expected a positive number, got -1.0"),
])
def test_cli_blames_the_source_of_a_bad_value(capsys, args, message):
    assert main(["3m", "qmix", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "trainers/qmix.yaml" not in err and "Traceback" not in err
