"""One sight range per agent: every agent's observation (and entity mask, and attack mask with
`attack_requires_sight`) is exactly what it sees in the same state under a shared range equal to its
own; the concatenated-observation state follows; sizes never change."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import smaclite_dsr

ranges = st.integers(min_value=1, max_value=12)


def played(scenario, n_envs=2, steps=6, **kw):
    env = smaclite_dsr.make_vec_env(scenario, n_envs, seed=3, **kw)
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(steps):  # move off the spawn so that distances vary
        avail = env.get_avail_actions()
        env.step((rng.random(avail.shape) * avail).argmax(-1))
    return env


@pytest.fixture(scope="module")
def mmm2():
    return played("MMM2", attack_requires_sight=True)


@settings(max_examples=15, deadline=None)
@given(st.lists(ranges, min_size=10, max_size=10))
def test_combat_each_agent_sees_at_its_own_range(mmm2, row):
    env = mmm2
    env.set_agent_sight_ranges(row)
    obs, state, avail, mask = env.get_obs(), env.get_state(), env.get_avail_actions(), env.get_obs_mask()
    assert obs.shape == (2, 10, env.obs_dim) and state.shape == (2, env.state_dim)
    np.testing.assert_array_equal(state, obs.reshape(2, -1))  # the concat-obs state uses the same ranges
    for d in set(row):
        env.set_sight_range(d)
        agents = [a for a, r in enumerate(row) if r == d]
        np.testing.assert_array_equal(obs[:, agents], env.get_obs()[:, agents])
        np.testing.assert_array_equal(avail[:, agents], env.get_avail_actions()[:, agents])
        np.testing.assert_array_equal(mask[:, agents], env.get_obs_mask()[:, agents])


def test_shared_range_is_the_per_agent_case_with_all_equal(mmm2):
    mmm2.set_sight_range([4, 7])
    obs = mmm2.get_obs().copy()
    np.testing.assert_array_equal(mmm2.sight_ranges, [[4] * 10, [7] * 10])
    mmm2.set_agent_sight_ranges([[4] * 10, [7] * 10])
    np.testing.assert_array_equal(mmm2.get_obs(), obs)
    assert mmm2.sight_range.tolist() == [4, 7]


def test_one_env_rows_and_episode_info():
    env = smaclite_dsr.make_vec_env("3s5z", 2, seed=0)
    env.reset()
    env.set_agent_sight_ranges([3, 3, 3, 9, 9, 9, 9, 9], env_ids=[1])
    assert env.sight_ranges[0].tolist() == [9] * 8 and env.sight_ranges[1].tolist() == [3] * 3 + [9] * 5
    ended = {}
    while 1 not in ended:
        avail = env.get_avail_actions()
        _, terminated, infos = env.step(avail.argmax(-1))
        ended.update({i: infos[i]["episode"] for i in np.flatnonzero(terminated)})
    assert ended[1]["sight_ranges"] == [3] * 3 + [9] * 5 and ended[1]["sight_range"] == 9


def test_single_env_takes_ranges_per_agent():
    env = smaclite_dsr.make_env("3s5z", seed=0)
    env.reset()
    env.set_agent_sight_ranges([3, 3, 3, 9, 9, 9, 9, 9])
    assert env.sight_ranges.tolist() == [3] * 3 + [9] * 5 and env.sight_range == 9
    assert env.get_obs().shape == (8, env.get_obs_size())


def test_bad_per_agent_ranges_are_rejected_by_shape():
    env = smaclite_dsr.make_vec_env("3s5z", 2, seed=0)
    with pytest.raises(ValueError, match=r"expected 8 ranges \(one per agent\) or an array of shape \(2, 8\), got "
                                         r"shape \(3,\)"):
        env.set_agent_sight_ranges([3, 6, 9])
    with pytest.raises(ValueError, match="positive and finite"):
        env.set_agent_sight_ranges([3, 6, 9, 0, 1, 1, 1, 1])
    with pytest.raises(ValueError, match="set_agent_sight_ranges"):
        env.set_sight_range(np.full((2, 8), 3.0))


def test_agent_types_name_the_slots():
    env = smaclite_dsr.make_vec_env("MMM2", 1, seed=0)
    env.reset()
    names = [env.unit_type_names[t] for t in env.agent_type_ids()[0]]
    assert sorted(set(names)) == ["marauder", "marine", "medivac"] and names.count("marine") == 7
    dt = smaclite_dsr.make_vec_env("dt-MMM", 4, seed=0)
    dt.reset()
    ids = dt.agent_type_ids()
    absent = ~dt._present[:, :dt.n_agents]
    assert np.all(ids[absent] == -1) and np.all(ids[~absent] >= 0)


@pytest.mark.parametrize("scenario", ["lbf-10x10-4p-2f", "rware-tiny-2ag"])
def test_grid_each_agent_sees_at_its_own_range(scenario):
    env = played(scenario, steps=8)
    n = env.n_agents
    row = ([1, 3, 2, 5] if n == 4 else [1, 3])[:n]
    row = [min(r, int(env.max_sight_range)) for r in row]
    env.set_agent_sight_ranges(row)
    obs = env.get_obs().copy()
    np.testing.assert_array_equal(env.get_state(), obs.reshape(2, -1))
    for d in set(row):
        env.set_sight_range(d)
        agents = [a for a, r in enumerate(row) if r == d]
        np.testing.assert_array_equal(obs[:, agents], env.get_obs()[:, agents])
    # the ranges hold through steps: after a step, each agent is still observed at its own range
    env.set_agent_sight_ranges(row)
    acts = np.zeros((2, n), dtype=np.int64)
    env.step(acts)
    stepped = env.get_obs().copy()
    twin_obs = {}
    twin = played(scenario, steps=8)
    twin.step(acts)
    for d in set(row):
        twin.set_sight_range(d)
        twin_obs[d] = twin.get_obs().copy()
    for a, d in enumerate(row):
        np.testing.assert_array_equal(stepped[:, a], twin_obs[d][:, a])
