"""The Multi-Robot Warehouse behind the package's interface: the observation built at the largest
range and masked to d (against rware's own observations), hand-built masking, the SMAC / VecEnv /
PettingZoo APIs, seeding and scenario validation."""
from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import rware  # noqa: F401  (registers the rware-* ids)
from rware.warehouse import Direction

from smaclite_dsr import load_scenario, make_env, make_vec_env, parallel_env
from smaclite_dsr.envs.gridworld import env_seeds
from smaclite_dsr.envs.rware import CELL_FEATURES, SELF_FEATURES, RWAREVecEnv, obs_length
from smaclite_dsr.scenario.grid import RWAREScenario
from smaclite_dsr.validate import ConfigError

TASKS = {"rware-tiny-2ag": "rware-tiny-2ag-v2", "rware-small-2ag": "rware-small-2ag-v2"}
TINY = "rware-tiny-2ag"
SHORT = 30  # a short episode limit keeps these tests fast (rware's own is 500)


def cells(obs: np.ndarray, r: int) -> np.ndarray:
    """The (2r+1, 2r+1, 7) sensor cells of one flattened observation, indexed [dy + r, dx + r]."""
    return obs[SELF_FEATURES:].reshape(2 * r + 1, 2 * r + 1, CELL_FEATURES)


def raw_env(name: str, sensor_range: int, max_steps: int = SHORT):
    return gym.make(TASKS[name], sensor_range=sensor_range, max_steps=max_steps).unwrapped


@pytest.mark.parametrize("name", sorted(TASKS))
def test_scenario_files(name):
    s = load_scenario(name)
    assert isinstance(s, RWAREScenario) and s.kind == "rware" and s.name == name
    assert s.episode_limit == 500 and s.return_scale == 1.0 and s.description and s.n_agents == 2
    assert s.sight_range == 5  # default d: the paper's largest; the env is built at it
    assert s.grid_size == {"rware-tiny-2ag": (11, 10), "rware-small-2ag": (20, 10)}[name]
    info = make_env(name).get_env_info()
    assert info["obs_shape"] == obs_length(5) == 8 + 7 * 11 ** 2 and info["state_shape"] == 2 * info["obs_shape"]
    assert info["n_actions"] == 5 and info["n_agents"] == 2 and info["episode_limit"] == 500
    assert make_env(name, sight_range=2, max_sight_range=3).get_env_info()["obs_shape"] == 8 + 7 * 49


@pytest.mark.parametrize("name", sorted(TASKS))
def test_full_range_equals_package_and_crop_equals_smaller_sensor(name):
    """Same seed, same actions: at d = R our observation is rware's own at sensor_range=R, and at
    d < R its centre (2d+1)^2 cells are exactly rware's at sensor_range=d, the rest 0."""
    R = 3
    envs = {d: make_vec_env(name, 1, sight_range=d, seed=4, max_sight_range=R, episode_limit=SHORT) for d in (1, 2, 3)}
    raws = {d: raw_env(name, d) for d in (1, 2, 3)}
    raw_obs = {d: np.stack(raws[d].reset(seed=env_seeds(4, 1)[0])[0]) for d in raws}
    for env in envs.values():
        env.reset()
    rng = np.random.default_rng(0)
    for t in range(2 * SHORT + 5):  # over episode ends: our autoreset follows rware's reset
        for d, env in envs.items():
            ours = env.get_obs()[0]
            if d == R:
                np.testing.assert_array_equal(ours, raw_obs[d])
            for a in range(2):
                np.testing.assert_array_equal(ours[a, :SELF_FEATURES], raw_obs[d][a, :SELF_FEATURES])
                grid = cells(ours[a], R)
                np.testing.assert_array_equal(grid[R - d:R + d + 1, R - d:R + d + 1], cells(raw_obs[d][a], d))
                outside = np.ones((2 * R + 1, 2 * R + 1), bool)
                outside[R - d:R + d + 1, R - d:R + d + 1] = False
                assert not grid[outside].any()
        acts = rng.integers(0, 5, (1, 2))
        for d, env in envs.items():
            rew, term, infos = env.step(acts)
            raw_obs[d], raw_rew, done, _, _ = raws[d].step(acts[0].tolist())
            assert rew[0] == sum(raw_rew) and term[0] == done == ((t + 1) % SHORT == 0)
            if done:
                assert infos[0]["episode_limit"] is True
                raw_obs[d] = np.stack(raws[d].reset()[0])
            else:
                raw_obs[d] = np.stack(raw_obs[d])


def put(env: RWAREVecEnv, positions: list[tuple[int, int]], dirs: list[Direction]) -> None:
    """Hand-build env 0: agents at the given (x, y) facing the given directions, no shelf carried."""
    e = env.envs[0]
    for agent, (x, y), direction in zip(e.agents, positions, dirs):
        agent.x, agent.y, agent.dir, agent.carrying_shelf = x, y, direction, None
    env.sync()


def test_sight_masking_on_a_hand_built_grid():
    env = make_vec_env(TINY, 1, sight_range=3, seed=0)  # built at R = 5
    env.reset()
    R = 5
    # Both robots on the top highway row, robot 2 three cells east of robot 1, facing left.
    put(env, [(2, 0), (5, 0)], [Direction.DOWN, Direction.LEFT])
    seen = cells(env.get_obs()[0, 0], R)
    np.testing.assert_array_equal(seen[R, R + 3], [1, 0, 0, 1, 0, 0, 0])  # has_agent, facing LEFT
    np.testing.assert_array_equal(seen[R, R + 1], [0, 1, 0, 0, 0, 0, 0])  # an empty cell, seen
    np.testing.assert_array_equal(seen[R - 1, R], [0, 1, 0, 0, 0, 0, 0])  # off the map: encoded as empty
    assert not seen[:, R + 4:].any() and not seen[R + 4:].any()  # beyond d = 3: masked
    self_feats = env.get_obs()[0, 0, :SELF_FEATURES]
    np.testing.assert_array_equal(self_feats, [2, 0, 0, 0, 1, 0, 0, 1])  # x, y, carrying, DOWN, on highway
    env.set_sight_range(2)
    hidden = cells(env.get_obs()[0, 0], R)
    np.testing.assert_array_equal(hidden[R, R + 3], [0] * 7)  # robot 2 is now out of sight
    np.testing.assert_array_equal(hidden[R, R + 1], [0, 1, 0, 0, 0, 0, 0])
    np.testing.assert_array_equal(env.get_obs()[0, 0, :SELF_FEATURES], self_feats)
    # Robot 2 sees robot 1 three cells west at d=3, not at d=2.
    env.set_sight_range(3)
    np.testing.assert_array_equal(cells(env.get_obs()[0, 1], R)[R, R - 3], [1, 0, 1, 0, 0, 0, 0])
    # A shelf below robot 1 (the shelf block starts at row 1, columns 1-2 and 4-5).
    assert cells(env.get_obs()[0, 0], R)[R + 1, R, 5] == 1


def test_observation_length_never_depends_on_d():
    env = make_vec_env("rware-small-2ag", 2, sight_range=5, seed=1, episode_limit=SHORT)
    env.reset()
    for d in range(1, 6):
        env.set_sight_range(d)
        assert env.get_obs().shape == (2, 2, 855) and env.get_state().shape == (2, 1710)
        nonzero_cells = cells(env.get_obs()[0, 0], 5).any(-1)
        assert not nonzero_cells[np.maximum(*np.abs(np.mgrid[-5:6, -5:6])) > d].any()
    with pytest.raises(ValueError, match="maximum sight range"):
        env.set_sight_range(6)
    with pytest.raises(ValueError, match="whole number"):
        env.set_sight_range(1.5)
    with pytest.raises(ValueError, match="maximum sight range"):
        make_vec_env(TINY, 1, sight_range=4, max_sight_range=3)
    with pytest.raises(ValueError, match="max_sight_range"):
        make_vec_env(TINY, 1, max_sight_range=0)
    # A requested d above the scenario's raises the range the env is built at.
    assert make_vec_env(TINY, 1, sight_range=6).obs_dim == obs_length(6)


def test_smac_api_vec_env_and_timeouts():
    env = make_env(TINY, sight_range=2, seed=3, episode_limit=SHORT, max_sight_range=3)
    obs, state = env.reset()
    assert obs.shape == (2, 351) and obs.dtype == np.float32 and state.dtype == np.float32
    assert np.array_equal(state, obs.reshape(-1)) and np.array_equal(env.get_obs_agent(0), obs[0])
    avail = env.get_avail_actions()
    assert avail.dtype == np.int8 and avail.shape == (2, 5) and avail.all()
    for t in range(SHORT):
        reward, terminated, info = env.step([1, 2])
        assert isinstance(reward, float) and terminated == (t == SHORT - 1)
    assert info["episode_limit"] is True and info["episode"]["length"] == SHORT
    assert info["episode"]["sight_range"] == 2
    assert env.vec.action_name(4) == "TOGGLE_LOAD"
    env.reset()
    with pytest.raises(ValueError, match="out of range"):
        env.step([0, 5])

    vec = make_vec_env(TINY, 3, sight_range=[1, 2, 3], seed=0, episode_limit=10, max_sight_range=3)
    vec.reset()
    rng = np.random.default_rng(0)
    ends = 0
    for t in range(25):
        rew, term, infos = vec.step(rng.integers(0, 5, (3, 2)))
        assert rew.shape == (3,) and rew.dtype == np.float64 and term.shape == (3,)
        for i in np.flatnonzero(term):
            assert infos[i]["episode_limit"] and infos[i]["episode"]["sight_range"] == i + 1
            assert infos[i]["final_obs"].shape == (2, 351)
            ends += 1
    assert ends == 6


def test_pettingzoo_parallel_api():
    from pettingzoo.test import parallel_api_test

    env = parallel_env(TINY, sight_range=1, seed=0, episode_limit=25, max_sight_range=2)
    parallel_api_test(env, num_cycles=60)
    obs, _ = env.reset(seed=2, options={"sight_range": 2})
    assert obs["agent_1"]["observation"].shape == (183,) and obs["agent_1"]["action_mask"].all()


def test_determinism_under_a_seed():
    def run(seed):
        env = make_vec_env(TINY, 2, sight_range=2, seed=seed, episode_limit=20, max_sight_range=2)
        out = [env.reset()[0]]
        rng = np.random.default_rng(0)
        for _ in range(45):
            rew, term, _ = env.step(rng.integers(0, 5, (2, 2)))
            out += [env.get_obs(), rew, term]
        return out, env

    (a, env), (b, _) = run(8), run(8)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    assert not np.array_equal(a[0][0], a[0][1])  # the envs of a batch differ
    assert not np.array_equal(run(9)[0][0], a[0])
    np.testing.assert_array_equal(env.reset(seed=8)[0], a[0])  # a reseed replays the first episode


def test_bad_yaml_is_rejected_with_file_and_field(tmp_path):
    base = {"name": "t", "kind": "rware", "shelf_columns": "3", "shelf_rows": "1", "column_height": "8",
            "n_agents": "2"}
    good = tmp_path / "ok.yaml"
    good.write_text("".join(f"{k}: {v}\n" for k, v in base.items()))
    s = load_scenario(good)
    assert s.request_queue_size == 2 and s.sight_range == 1 and s.episode_limit == 500
    cases = {
        "shelf_columns: 2": "field 'shelf_columns': expected an odd number",
        "n_agents: 0": "field 'n_agents': expected a positive integer, got 0",
        "n_agents: 500": "field 'n_agents': expected at most 110 agents",
        "request_queue_size: 40": "field 'request_queue_size': expected at most 32",
        "reward_type: best": "field 'reward_type': expected one of",
        "sight_range: 0": "field 'sight_range': expected a positive number",
        "sight_range: 1.5": "field 'sight_range': expected a whole number",
        "msg_bits: 2": "field 'msg_bits': unknown field",
    }
    for line, message in cases.items():
        key, value = line.split(": ", 1)
        path = tmp_path / f"bad_{key}.yaml"
        path.write_text("".join(f"{k}: {v}\n" for k, v in {**base, key: value}.items()))
        with pytest.raises(ConfigError) as err:
            load_scenario(path)
        assert str(path) in str(err.value) and message in str(err.value), str(err.value)
    with pytest.raises(ConfigError, match="field 'kind'"):
        load_scenario(TINY, kind="foraging")
    with pytest.raises(TypeError, match="unknown option"):
        make_vec_env(load_scenario(TINY), 1, colour="red")
