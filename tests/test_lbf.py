"""Level-Based Foraging behind the package's interface: the observation function Z(s, n, d) against
lbforaging's own, sight masking on hand-built grids, the SMAC / VecEnv / PettingZoo APIs, seeding and
scenario validation."""
from __future__ import annotations

import gymnasium as gym
import lbforaging  # noqa: F401  (registers the Foraging-* ids)
import numpy as np
import pytest
from lbforaging.foraging.environment import Action

from smaclite_dsr import load_scenario, make_env, make_vec_env, parallel_env
from smaclite_dsr.envs.gridworld import env_seeds
from smaclite_dsr.envs.lbf import LBFVecEnv
from smaclite_dsr.scenario.grid import LBFScenario
from smaclite_dsr.validate import ConfigError

TASKS = {  # our scenario -> lbforaging's registered id
    "lbf-10x10-4p-2f-coop": "Foraging-10x10-4p-2f-coop-v3",
    "lbf-10x10-4p-2f": "Foraging-10x10-4p-2f-v3",
    "lbf-10x10-4p-4f-coop": "Foraging-10x10-4p-4f-coop-v3",
    "lbf-8x8-2p-2f-coop": "Foraging-8x8-2p-2f-coop-v3",
}
SMALL = "lbf-8x8-2p-2f-coop"


def random_actions(rng: np.random.Generator, avail: np.ndarray) -> np.ndarray:
    """A uniform choice among the available actions of each agent of each env."""
    return (rng.random(avail.shape) * avail).argmax(-1)


@pytest.mark.parametrize("name", sorted(TASKS))
def test_scenario_files(name):
    s = load_scenario(name)
    assert isinstance(s, LBFScenario) and s.kind == "lbf" and s.name == name
    assert s.episode_limit == 50 and s.return_scale == 1.0 and s.description
    assert s.sight_range == max(s.field_size)  # default d: the whole field, the package's own default
    env = make_env(name, sight_range=2)
    info = env.get_env_info()
    assert info["obs_shape"] == 3 * s.max_num_food + 3 * s.players
    assert info["state_shape"] == s.players * info["obs_shape"]
    assert info["n_actions"] == 6 and info["n_agents"] == s.players and info["episode_limit"] == 50


@pytest.mark.parametrize("name,d", [("lbf-10x10-4p-2f-coop", 2), ("lbf-10x10-4p-2f", 6), ("lbf-10x10-4p-4f-coop", 10),
                                    (SMALL, 3)])
def test_equals_package_observation(name, d):
    """Same seed, same actions: our obs, rewards, ends and masks are exactly those of the registered
    lbforaging env built with `sight=d`, over several episodes (our env resets itself)."""
    ours = make_vec_env(name, 1, sight_range=d, seed=11)
    raw = gym.make(TASKS[name], sight=d).unwrapped
    raw_obs, _ = raw.reset(seed=env_seeds(11, 1)[0])
    obs, _ = ours.reset()
    rng = np.random.default_rng(0)
    episodes = 0
    for _ in range(120):
        np.testing.assert_array_equal(obs[0], np.stack(raw_obs))
        for j, p in enumerate(raw.players):
            assert set(np.flatnonzero(ours.get_avail_actions()[0, j])) == {a.value for a in raw._valid_actions[p]}
        acts = random_actions(rng, ours.get_avail_actions())
        rew, term, infos = ours.step(acts)
        raw_obs, raw_rew, done, _, _ = raw.step(acts[0].tolist())
        assert rew[0] == pytest.approx(sum(raw_rew)) and term[0] == done
        if done:
            np.testing.assert_array_equal(infos[0]["final_obs"], np.stack(raw_obs))
            raw_obs, _ = raw.reset()
            episodes += 1
        obs = ours.get_obs()
    assert episodes >= 2


def test_sight_changes_between_episodes_without_rebuild():
    """An env built at d=8, switched to d=3 after a reset, observes exactly what an env built with
    sight=3 observes, from the first observation of the episode on."""
    ours = make_vec_env(SMALL, 1, sight_range=8, seed=5)
    ours.reset()
    ours.set_sight_range(3)
    raw = gym.make(TASKS[SMALL], sight=3).unwrapped
    raw_obs, _ = raw.reset(seed=env_seeds(5, 1)[0])
    rng = np.random.default_rng(1)
    for _ in range(30):
        np.testing.assert_array_equal(ours.get_obs()[0], np.stack(raw_obs))
        acts = random_actions(rng, ours.get_avail_actions())
        _, term, _ = ours.step(acts)
        raw_obs, _, done, _, _ = raw.step(acts[0].tolist())
        if done:
            raw_obs, _ = raw.reset()


def place(env: LBFVecEnv, players: list[tuple[int, int]], foods: dict[tuple[int, int], int], levels=None, i: int = 0):
    """Hand-build env i's grid: players at the given (row, col), food of the given levels."""
    e = env.envs[i]
    e.field[:] = 0
    for (r, c), lvl in foods.items():
        e.field[r, c] = lvl
    e._food_spawned = e.field.sum()  # rewards are normalised by the food placed at the episode's start
    for k, (p, pos) in enumerate(zip(e.players, players)):
        p.position = pos
        p.level = 1 if levels is None else levels[k]
    env.sync([i])


def test_sight_masking_food_and_players():
    env = make_vec_env("lbf-10x10-4p-2f", 1, sight_range=3, seed=0)
    env.reset()
    # Player 0 in the middle; food 3 cells east; player 1 three cells north; players 2, 3 far away.
    place(env, [(5, 5), (2, 5), (9, 0), (9, 1)], {(5, 8): 2})
    obs = env.get_obs()[0, 0]
    food, players = obs[:6].reshape(2, 3), obs[6:].reshape(4, 3)
    # d=3: the window is rows/cols 2..8, so coordinates are relative to (2, 2).
    np.testing.assert_array_equal(food[0], [3, 6, 2])
    np.testing.assert_array_equal(food[1], [-1, -1, 0])
    np.testing.assert_array_equal(players[0], [3, 3, 1])  # self first
    np.testing.assert_array_equal(players[1], [0, 3, 1])  # player 1, 3 cells north
    np.testing.assert_array_equal(players[2:], [[-1, -1, 0]] * 2)
    env.set_sight_range(2)
    obs = env.get_obs()[0, 0]
    np.testing.assert_array_equal(obs[:6], [-1, -1, 0] * 2)  # the food is hidden
    np.testing.assert_array_equal(obs[6:9], [2, 2, 1])  # own coordinates are window-relative
    np.testing.assert_array_equal(obs[9:], [-1, -1, 0] * 3)  # player 1 is hidden


def test_border_quirk_players_seen_up_to_2d():
    """lbforaging's quirk, kept on purpose: near a border, players up to 2d cells away along the
    clipped axis are seen (food uses the clipped window and is exact)."""
    env = make_vec_env("lbf-10x10-4p-2f", 1, sight_range=2, seed=0)
    env.reset()
    place(env, [(0, 5), (4, 5), (9, 9), (9, 0)], {(3, 5): 1})
    obs = env.get_obs()[0, 0]
    np.testing.assert_array_equal(obs[:6], [-1, -1, 0] * 2)  # food 3 rows down: hidden
    np.testing.assert_array_equal(obs[6:12], [0, 2, 1, 4, 2, 1])  # self, then player 1, 4 rows down: seen


def test_observation_length_never_depends_on_d():
    env = make_vec_env("lbf-10x10-4p-4f-coop", 2, seed=3)
    env.reset()
    for d in range(1, 11):
        env.set_sight_range(d)
        assert env.get_obs().shape == (2, 4, 24) and env.get_state().shape == (2, 96)
    with pytest.raises(ValueError, match="maximum sight range"):
        env.set_sight_range(11)
    with pytest.raises(ValueError, match="whole number"):
        env.set_sight_range(2.5)
    with pytest.raises(ValueError, match="whole number"):
        make_vec_env(SMALL, 1, sight_range=1.5)


def test_smac_api_and_episode_ends():
    env = make_env(SMALL, sight_range=4, seed=2)
    obs, state = env.reset()
    assert obs.shape == (2, 12) and obs.dtype == np.float32
    assert state.dtype == np.float32 and np.array_equal(state, obs.reshape(-1))
    assert np.array_equal(env.get_obs_agent(1), obs[1]) and env.get_obs_size() == 12
    assert env.get_state_size() == 24 and env.get_total_actions() == 6
    avail = env.get_avail_actions()
    assert avail.dtype == np.int8 and avail.shape == (2, 6) and avail[:, Action.NONE.value].all()
    assert np.array_equal(env.get_avail_agent_actions(0), avail[0])
    # A timeout: the players stay put for 50 steps.
    for t in range(50):
        reward, terminated, info = env.step([0, 0])
        assert reward == 0.0 and terminated == (t == 49)
    assert info["episode_limit"] is True and info["episode"]["length"] == 50
    with pytest.raises(RuntimeError):
        env.step([0, 0])
    # A natural end: two level-1 players load the last food (level 2) together.
    env.reset()
    place(env.vec, [(4, 3), (4, 5)], {(4, 4): 2}, levels=[1, 1])
    assert env.get_avail_actions()[:, Action.LOAD.value].all()
    with pytest.raises(ValueError, match="not available"):
        env.step([Action.NORTH.value, Action.WEST.value])  # player 1 cannot walk into the food
    reward, terminated, info = env.step([Action.LOAD.value, Action.LOAD.value])
    assert terminated and info["episode_limit"] is False and reward == pytest.approx(1.0)
    assert info["episode"]["return"] == pytest.approx(1.0)


def test_every_action_available_as_epymarl():
    """`avail_actions: all` reports every action available (EPyMARL's gym wrapper); the package turns an
    invalid one into NONE, so the transitions equal those of the masked env with NONE in its place."""
    masked = make_vec_env(SMALL, 2, sight_range=4, seed=3)
    everything = make_vec_env(SMALL, 2, sight_range=4, seed=3, avail_actions="all")
    masked.reset()
    everything.reset()
    rng = np.random.default_rng(0)
    invalid_seen = 0
    for _ in range(150):
        avail = masked.get_avail_actions()
        assert everything.get_avail_actions().all()
        acts = rng.integers(0, 6, size=(2, 2))
        valid = np.where(np.take_along_axis(avail, acts[..., None], -1)[..., 0] == 1, acts, Action.NONE.value)
        invalid_seen += int((valid != acts).sum())
        r1, t1, _ = masked.step(valid)
        r2, t2, _ = everything.step(acts)
        np.testing.assert_array_equal(masked.get_obs(), everything.get_obs())
        np.testing.assert_array_equal(r1, r2)
        np.testing.assert_array_equal(t1, t2)
    assert invalid_seen > 20
    with pytest.raises(ConfigError, match="field 'avail_actions': expected one of"):
        make_vec_env(SMALL, 1, avail_actions="some")


def test_vec_env_autoreset_and_returns():
    env = make_vec_env("lbf-10x10-4p-2f", 4, sight_range=[2, 4, 6, 8], seed=7)
    obs, state = env.reset()
    assert obs.shape == (4, 4, 18) and state.shape == (4, 72) and env.get_avail_actions().shape == (4, 4, 6)
    assert list(env.sight_range) == [2, 4, 6, 8]
    rng = np.random.default_rng(0)
    ends = []
    for _ in range(120):
        rew, term, infos = env.step(random_actions(rng, env.get_avail_actions()))
        assert rew.shape == (4,) and term.dtype == bool and len(infos) == 4
        for i in np.flatnonzero(term):
            ep = infos[i]["episode"]
            assert 0.0 <= ep["return"] <= 1.0 + 1e-9 and ep["length"] <= 50
            assert ep["sight_range"] == [2, 4, 6, 8][i]
            assert infos[i]["final_obs"].shape == (4, 18) and infos[i]["final_state"].shape == (72,)
            ends.append(ep["length"])
    assert len(ends) >= 8  # every env ran at least two episodes
    assert env.action_name(5) == "LOAD"


def test_pettingzoo_parallel_api():
    from pettingzoo.test import parallel_api_test

    env = parallel_env(SMALL, sight_range=3, seed=0)
    parallel_api_test(env, num_cycles=120)
    obs, _ = env.reset(seed=1, options={"sight_range": 2})
    assert obs["agent_0"]["observation"].shape == (12,) and env.env.sight_range == 2


def trajectory(env, steps: int, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    out = [env.get_obs().copy()]
    for _ in range(steps):
        rew, term, _ = env.step(random_actions(rng, env.get_avail_actions()))
        out += [env.get_obs().copy(), rew.copy(), term.copy()]
    return out


def test_determinism_under_a_seed():
    runs = []
    for _ in range(2):
        env = make_vec_env("lbf-10x10-4p-2f-coop", 3, sight_range=6, seed=42)
        env.reset()
        runs.append(trajectory(env, 110, seed=0))  # over two episodes: autoreset reproduces too
    for a, b in zip(*runs):
        np.testing.assert_array_equal(a, b)
    assert not np.array_equal(runs[0][0][0], runs[0][0][1])  # the envs of a batch differ
    other = make_vec_env("lbf-10x10-4p-2f-coop", 3, sight_range=6, seed=43)
    assert not np.array_equal(other.reset()[0], runs[0][0])
    # lbforaging's reset keeps the last episode's positions; a reseed starts as a fresh env would.
    env = make_vec_env("lbf-10x10-4p-2f-coop", 1, sight_range=6)
    first = env.reset(seed=9)[0]
    trajectory(env, 30, seed=1)
    np.testing.assert_array_equal(env.reset(seed=9)[0], first)


def test_bad_yaml_is_rejected_with_file_and_field(tmp_path):
    good = (tmp_path / "ok.yaml")
    good.write_text("name: t\nkind: lbf\nfield_size: [6, 7]\nplayers: 2\nmax_num_food: 1\nsight_range: 3\n")
    s = load_scenario(good)
    assert s.field_size == (6, 7) and s.sight_range == 3 and s.episode_limit == 50 and not s.force_coop
    cases = {
        "players: -1": "field 'players': expected a positive integer, got -1",
        "sight_range: 2.5": "field 'sight_range': expected a whole number",
        "sight_range: 12": "field 'sight_range': expected at most 7",
        "field_size: [6]": "field 'field_size': expected an integer or a list",
        "force_coop: 1": "field 'force_coop': expected true or false",
        "max_food_level: 0": "field 'max_food_level'",
        "colour: red": "field 'colour': unknown field",
    }
    base = {"name": "t", "kind": "lbf", "field_size": "[6, 7]", "players": "2", "max_num_food": "1"}
    for line, message in cases.items():
        key = line.split(":")[0]
        fields = {**base, key: line.split(": ", 1)[1]}
        path = tmp_path / f"bad_{key}.yaml"
        path.write_text("".join(f"{k}: {v}\n" for k, v in fields.items()))
        with pytest.raises(ConfigError) as err:
            load_scenario(path)
        assert str(path) in str(err.value) and message in str(err.value), str(err.value)
    missing = tmp_path / "missing.yaml"
    missing.write_text("name: t\nkind: lbf\nplayers: 2\nmax_num_food: 1\n")
    with pytest.raises(ConfigError, match="field 'field_size': missing required field"):
        load_scenario(missing)
    with pytest.raises(ConfigError, match="field 'players'"):
        load_scenario(SMALL, players="two")
