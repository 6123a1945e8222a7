"""Bad API input gets a clear error naming the argument and the value: sight ranges, env ids, n_envs,
seeds, a closed env, the scenario argument, PettingZoo actions (with a hypothesis property test), the
CLI's flags."""
import re
import time

import gymnasium
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import smaclite_dsr
from smaclite_dsr.cli import main
from smaclite_dsr.validate import ConfigError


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
    (["--t-max", "-5"], "argument --t-max: expected a positive integer in 1..1,000,000,000,000, got -5"),
    (["--seed", str(2 ** 64)], "argument --seed: expected a seed in 0..18,446,744,073,709,551,615, got 18,446,"),
    (["--set", "lr=-1"], "--set lr: field 'lr': expected a positive number, got -1.0"),
])
def test_cli_blames_the_source_of_a_bad_value(capsys, args, message):
    assert main(["3m", "qmix", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "trainers/qmix.yaml" not in err and "Traceback" not in err


# ----- size-like inputs: bounded where they are taken (issue 24) ----------------------------------------
@pytest.mark.parametrize("name", ["3m", "lbf-8x8-2p-2f-coop", "rware-tiny-2ag"])
@pytest.mark.parametrize("n", [1025, 10 ** 5, 10 ** 7, 2 ** 63, 2 ** 70])
def test_huge_n_envs_are_refused_at_once(name, n):
    start = time.perf_counter()
    with pytest.raises(ValueError, match=rf"n_envs must be at most 1,024 \(the bound for one VecEnv\), got {n}$"):
        smaclite_dsr.make_vec_env(name, n)
    assert time.perf_counter() - start < 2.0


@pytest.mark.parametrize("d", [2 ** 63, 2 ** 70, 1e308, 128, 1000, 12])
def test_grid_sight_beyond_the_grid_is_refused(d):
    start = time.perf_counter()
    with pytest.raises(ValueError, match=rf"sight range {re.escape(repr(d))} is above this environment's "
                                         r"maximum sight range 11$"):
        smaclite_dsr.make_env("rware-tiny-2ag", sight_range=d)  # an 11x10 warehouse
    with pytest.raises(ValueError, match=rf"sight range {re.escape(repr(d))} is above this environment's "
                                         r"maximum sight range 8$"):
        smaclite_dsr.make_env("lbf-8x8-2p-2f-coop", sight_range=d)
    assert time.perf_counter() - start < 2.0
    assert smaclite_dsr.make_env("rware-tiny-2ag", sight_range=11).get_env_info()["obs_shape"] == 8 + 7 * 23 ** 2
    with pytest.raises(ValueError, match=r"max_sight_range must be a whole number of grid cells in 1\.\.11 "
                                         r"\(the largest side of the 11x10 warehouse sees all of it\), got 12"):
        smaclite_dsr.make_env("rware-tiny-2ag", sight_range=3, max_sight_range=12)


def test_grid_sight_beyond_the_grid_is_refused_in_a_scenario_file():
    with pytest.raises(ConfigError, match=r"rware-tiny-2ag.yaml \(with overrides \['sight_range'\]\): "
                                          r"field 'sight_range': expected at most 11 \(the largest side of the 11x10 "
                                          r"grid; that range already sees the whole grid\), got 65"):
        smaclite_dsr.load_scenario("rware-tiny-2ag", sight_range=65)


@pytest.mark.parametrize("d", [2 ** 63, 2 ** 70, 1025, 1e308])
def test_combat_sight_is_bounded_as_in_scenario_files(d):
    with pytest.raises(ValueError, match=rf"sight range {re.escape(repr(d))} is above this environment's "
                                         r"maximum sight range 1024$"):
        smaclite_dsr.make_env("3m", sight_range=d)
    with pytest.raises(ConfigError, match=r"field 'sight_range': expected a number <= 1024"):
        smaclite_dsr.load_scenario("3m", sight_range=d)
    env = smaclite_dsr.make_env("3m", sight_range=1024)
    assert env.get_env_info()["max_sight_range"] == 1024
    with pytest.raises(ValueError, match=rf"sight range {re.escape(repr(d))} is above"):
        env.set_sight_range(d)


@pytest.mark.parametrize("name,food,message", [
    ("lbf-10x10-4p-2f", 65, r"field 'max_num_food': expected at most 16 food on a 10x10 field \(lbforaging keeps food "
                            r"off the border and apart: one per 2x2 block of the interior\), got 65"),
    ("lbf-8x8-2p-2f-coop", 10, r"field 'max_num_food': expected at most 9 food on a 8x8 field"),
])
def test_lbf_food_and_players_are_bounded_with_sense(name, food, message):
    with pytest.raises(ConfigError, match=message):
        smaclite_dsr.load_scenario(name, max_num_food=food)
    assert smaclite_dsr.load_scenario(name, max_num_food=food - 1 if food < 20 else 16).max_num_food > 0
    with pytest.raises(ConfigError, match=r"field 'players': expected at most 49 players on a 10x10 field"):
        smaclite_dsr.load_scenario("lbf-10x10-4p-2f", players=50)
    with pytest.raises(ConfigError, match=r"field 'max_num_food': expected at most 10 food with 40 players "
                                          r"\(players and food take at most half of the 100 cells\), got 16"):
        smaclite_dsr.load_scenario("lbf-10x10-4p-2f", players=40, max_num_food=16)
    with pytest.raises(ConfigError, match=r"field 'min_food_level': expected at most 3 with max_food_level null "
                                          r"\(food levels are drawn up to the sum of the 3 lowest player levels, "
                                          r"which can be 3\)"):
        smaclite_dsr.load_scenario("lbf-10x10-4p-2f", min_food_level=4)  # lbforaging's reset: "low >= high"


@pytest.mark.parametrize("name", ["3m", "dt-sz", "lbf-8x8-2p-2f-coop", "rware-tiny-2ag"])
def test_per_agent_2d_ranges_on_every_env_kind(name):
    env = smaclite_dsr.make_vec_env(name, 2, seed=0)
    env.reset()
    n = env.n_agents
    env.set_agent_sight_ranges([[4] * n, [2] * n])
    assert env.sight_ranges.tolist() == [[4] * n, [2] * n]
    env.set_agent_sight_ranges([[3] * n], env_ids=[1])
    assert env.sight_ranges.tolist() == [[4] * n, [3] * n]
    single = smaclite_dsr.make_env(name, seed=0)
    single.reset()
    single.vec.set_agent_sight_ranges([[4] * n])
    assert single.sight_ranges.tolist() == [4] * n
    with pytest.raises(ValueError, match="use set_agent_sight_ranges for one range per agent"):
        env.set_sight_range([[4] * n, [2] * n])


@pytest.mark.parametrize("actions,shown", [
    ([2 ** 63] * 3, "9223372036854775808"), ([2 ** 70, 1, 1], "1180591620717411303424"),
    ([1, 1, 2 ** 64 - 1], "18446744073709551615"), ([-2 ** 63 - 1, 1, 1], "-9223372036854775809"),
])
def test_out_of_range_actions_show_the_value_given(actions, shown):
    env = smaclite_dsr.make_env("3m", seed=0)
    env.reset()
    agent = next(i for i, a in enumerate(actions) if a != 1)
    with pytest.raises(ValueError, match=rf"agent {agent}: action {shown} is out of range 0\.\.8$"):
        env.step(actions)
    with pytest.raises(ValueError, match=rf"action {shown} is out of range"):
        env.vec.step(np.asarray([actions], dtype=object))
    gym_env = gymnasium.make("smaclite_dsr/3m-v0")  # the gymnasium env (gymma's) says the same
    gym_env.reset(seed=0)
    with pytest.raises(ValueError, match=rf"agent {agent}: action {shown} is out of range 0\.\.8$"):
        gym_env.step(actions)


@pytest.mark.parametrize("seed", ["x", -1, 1.5, True])
def test_gymnasium_seeds_are_refused_with_a_value_error(seed):
    env = gymnasium.make("smaclite_dsr/3m-v0")
    with pytest.raises(ValueError, match=rf"seed must be None or a non-negative integer, got {seed!r}"):
        env.reset(seed=seed)
    with pytest.raises(ValueError, match=rf"seed must be None or a non-negative integer, got {seed!r}"):
        env.unwrapped.seed(seed)


def test_grid_worlds_refuse_more_observation_work_than_a_step_can_do_in_milliseconds():
    """rware builds each robot's (2R+1)^2 window and lbforaging each player's observation in Python:
    64 robots at R = 5 took 40 ms a step and 64 players with 3,969 food 190 ms, so a 20-step episode of
    2 envs would take seconds. The bounds keep every registered task of the packages."""
    with pytest.raises(ConfigError, match=r"field 'sight_range': expected at most 4,096 observation cells a step "
                                          r"\(n_agents x \(2R\+1\)\^2, here 64 x 121 = 7,744\): with 64 robots, a "
                                          r"range of at most 3, got 5"):
        smaclite_dsr.load_scenario("rware-tiny-2ag", n_agents=64)
    assert smaclite_dsr.load_scenario("rware-small-2ag", n_agents=19, sight_range=6).n_agents == 19
    with pytest.raises(ValueError, match=r"rware-small-2ag: max_sight_range \(the sensor range the env is built at: "
                                         r"the larger of the scenario's and the sight range asked for\) 11: at most "
                                         r"4,096 observation cells a step"):
        smaclite_dsr.make_env("rware-small-2ag", n_agents=19, sight_range=11)
    with pytest.raises(ConfigError, match=r"field 'players': expected players x \(players \+ max_num_food\) at most "
                                          r"2,048 \(here 49 x 50 = 2,450; lbforaging"):
        smaclite_dsr.load_scenario("lbf-10x10-4p-2f", players=49, max_num_food=1)
    with pytest.raises(ConfigError, match=r"field 'max_num_food': expected players x \(players \+ max_num_food\) at "
                                          r"most 2,048 \(here 32 x 96 = 3,072"):
        smaclite_dsr.load_scenario("lbf-10x10-4p-2f", players=32, max_num_food=64, field_size=30)
    assert smaclite_dsr.load_scenario("lbf-10x10-4p-2f", players=9, max_num_food=9, field_size=20).players == 9
