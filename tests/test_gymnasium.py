"""The gymnasium adapter: registration, gymnasium's checker, the unavailable-action rule, and the env
driven exactly as EPyMARL's `gymma` wrapper drives it (src/envs/gymma.py and src/envs/wrappers.py)."""
from __future__ import annotations

import shutil

import gymnasium
import numpy as np
import pytest
from gymnasium.spaces import flatdim, flatten
from gymnasium.utils.env_checker import check_env
from gymnasium.wrappers import TimeLimit

import smaclite_dsr
from smaclite_dsr.envs import GymnasiumEnv
from smaclite_dsr.scenario import known_scenarios, scenario_path

# gymnasium's checker warns that `seed()` exists; it does because gymma calls env.unwrapped.seed(seed)
pytestmark = pytest.mark.filterwarnings("ignore:.*Official support for the `seed` function is dropped")


def test_every_shipped_scenario_is_registered():
    for name in known_scenarios():
        spec = gymnasium.spec(f"smaclite_dsr/{name}-v0")
        assert spec.kwargs == {"scenario": name}
    assert "smaclite_dsr/scenario-v0" in gymnasium.registry


def test_make_by_module_prefixed_id_with_kwargs():
    env = gymnasium.make("smaclite_dsr:smaclite_dsr/3s5z-v0", sight_range=6, state="global")
    u = env.unwrapped
    assert (u.n_agents, u.sight_range, u.state_dim) == (8, 6.0, 216)  # SMAC's 3s5z global state size
    assert isinstance(env.action_space, gymnasium.spaces.Tuple) and len(env.action_space) == 8
    assert all(isinstance(s, gymnasium.spaces.Discrete) and s.n == 14 for s in env.action_space)
    assert all(isinstance(s, gymnasium.spaces.Box) and s.shape == (128,) for s in env.observation_space)
    obs, info = env.reset(seed=0)
    assert isinstance(obs, tuple) and len(obs) == 8 and obs[0].shape == (128,)
    np.testing.assert_array_equal(info["action_mask"], u.get_avail_actions())
    assert u.get_state().shape == (216,)
    obs, _ = env.reset(options={"sight_range": 3})
    assert u.sight_range == 3.0 and np.array_equal(np.stack(obs), u.get_obs())


def test_make_from_a_yaml_path_and_scenario_overrides(tmp_path):
    path = tmp_path / "mine.yaml"
    shutil.copy(scenario_path("3m"), path)
    env = gymnasium.make("smaclite_dsr/scenario-v0", scenario=str(path), episode_limit=4, spawn_jitter=0)
    env.reset(seed=1)
    steps = []
    for _ in range(4):
        steps.append(env.step([1, 1, 1]))  # everyone stops: no fight, the limit ends the episode
    _, reward, terminated, truncated, info = steps[-1]
    assert [s[2] or s[3] for s in steps] == [False, False, False, True]
    assert (terminated, truncated, info["episode_limit"]) == (False, True, True)
    assert "action_mask" not in info and "action_mask" in steps[0][4]
    with pytest.raises(TypeError, match="smaclite_dsr/scenario-v0 needs the scenario"):
        gymnasium.make("smaclite_dsr/scenario-v0")
    with pytest.raises(RuntimeError, match="episode is over"):
        env.unwrapped.step([1, 1, 1])


@pytest.mark.parametrize("name", ["lbf-8x8-2p-2f-coop", "rware-tiny-2ag"])
def test_gymnasium_checker_passes(name):
    check_env(gymnasium.make(f"smaclite_dsr/{name}-v0").unwrapped, skip_render_check=True)


@pytest.mark.parametrize("name", ["5m_vs_6m", "dt-sz"])
def test_gymnasium_checker_on_combat_maps(name):
    # the whole checker, step determinism after a second reset(seed) of one instance included (a seeded
    # reset starts from fresh pymunk spaces); then two fresh envs with one seed play the same episode
    check_env(gymnasium.make(f"smaclite_dsr/{name}-v0").unwrapped, skip_render_check=True)
    runs = []
    for _ in range(2):
        fresh = gymnasium.make(f"smaclite_dsr/{name}-v0").unwrapped
        fresh.action_space.seed(7)
        obs, _ = fresh.reset(seed=7)
        trajectory = [np.stack(obs)]
        for _ in range(20):
            obs, reward, terminated, truncated, _ = fresh.step(fresh.action_space.sample())
            trajectory.append(np.stack(obs))
            if terminated or truncated:
                break
        runs.append(np.stack(trajectory))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_unavailable_actions_become_the_lowest_available_one():
    # At the start of 5m_vs_6m every enemy is beyond attack range: an attack order is unavailable and
    # becomes stop (action 1). A dead agent's order becomes the no-op (action 0).
    gym_env = gymnasium.make("smaclite_dsr/5m_vs_6m-v0", seed=3).unwrapped
    ref = smaclite_dsr.make_env("5m_vs_6m", seed=3)
    gym_env.reset()
    ref.reset()
    assert not gym_env.get_avail_actions()[:, 6:].any()
    for _ in range(3):
        obs, *_ = gym_env.step([6, 7, 8, 9, 10])
        ref.step([1, 1, 1, 1, 1])
        np.testing.assert_array_equal(np.stack(obs), ref.get_obs())
    gym_env.env.vec.world.alive[0, 0] = False  # agent 0 dies
    ref.vec.world.alive[0, 0] = False
    gym_env.env.vec._invalidate()
    ref.vec._invalidate()
    assert gym_env.get_avail_actions()[0].tolist() == [1] + [0] * 11
    obs, *_ = gym_env.step([4, 4, 4, 4, 4])
    ref.step([0, 4, 4, 4, 4])
    np.testing.assert_array_equal(np.stack(obs), ref.get_obs())
    with pytest.raises(ValueError, match="agent 2: action 12 is out of range 0..11"):
        gym_env.step([1, 1, 12, 1, 1])
    with pytest.raises(ValueError, match="expected 5 integer actions .one per agent., got 3"):
        gym_env.step(3)
    with pytest.raises(ValueError, match="expected 5 actions .one per agent., got 2"):
        gym_env.step([1, 1])


class Gymma:
    """The calls EPyMARL's GymmaWrapper makes, in its order, on the env (not a copy of its code)."""

    def __init__(self, key, time_limit, seed, **kwargs):
        env = gymnasium.make(key, **kwargs)
        env = TimeLimit(env, max_episode_steps=time_limit)
        self.inner = env
        self.n_agents = env.unwrapped.n_agents
        self.longest_action_space = max(env.action_space, key=lambda x: x.n)
        self.longest_observation_space = max(env.observation_space, key=lambda x: x.shape)
        try:
            env.unwrapped.seed(seed)
        except Exception:
            env.reset(seed=seed)

    def _flatten(self, obs):  # EPyMARL's FlattenObservation: each agent through spaces.flatten
        flat = tuple(flatten(s, o) for s, o in zip(self.inner.observation_space, obs))
        width = self.longest_observation_space.shape[0]
        return [np.pad(o, (0, width - len(o)), "constant", constant_values=0) for o in flat]

    def reset(self, seed=None, options=None):
        obs, info = self.inner.reset(seed=seed, options=options)
        self.obs = self._flatten(obs)
        return self.obs, info

    def step(self, actions):
        obs, reward, done, truncated, info = self.inner.step([int(a) for a in actions])
        self.obs = self._flatten(obs)
        return self.obs, reward, done, truncated, info

    def get_state(self):
        return np.concatenate(self.obs, axis=0).astype(np.float32)

    def get_state_size(self):
        if hasattr(self.inner.unwrapped, "state_size"):
            return self.inner.unwrapped.state_size
        return self.n_agents * flatdim(self.longest_observation_space)

    def get_avail_actions(self):
        n = flatdim(self.longest_action_space)
        return [flatdim(self.inner.action_space[a]) * [1] + [0] * (n - flatdim(self.inner.action_space[a]))
                for a in range(self.n_agents)]


def test_a_shorter_time_limit_cuts_episodes():
    # gymma's TimeLimit below the scenario's limit: the wrapper truncates; this env does not know it,
    # so that last info still holds the next step's mask (the README says to match the two limits)
    env = Gymma("smaclite_dsr/rware-tiny-2ag-v0", 30, seed=0)
    env.reset()
    for t in range(30):
        _, _, terminated, truncated, info = env.step([0, 0])
    assert (terminated, truncated, env.inner.unwrapped.episode_limit) == (False, True, 500)
    assert "action_mask" in info and "episode_limit" not in info


def _run_gymma(key, time_limit, episodes, seed, **kwargs):
    env = Gymma(key, time_limit, seed, **kwargs)
    rng = np.random.default_rng(seed)
    stats, returns, lengths = {}, [], []
    for _ in range(episodes):
        env.reset()
        assert len(env.get_state()) == env.get_state_size()
        ret, t, done = 0.0, 0, False
        while not done:
            avail = np.array(env.get_avail_actions())
            assert avail.all()  # gymma: every action available
            actions = [int(rng.integers(len(a))) for a in avail]
            _, reward, terminated, truncated, info = env.step(actions)
            assert isinstance(reward, float) and isinstance(terminated, bool) and isinstance(truncated, bool)
            ret += reward
            t += 1
            done = terminated or truncated
        # EPyMARL's runner adds up the last info of each episode and logs each entry's mean as a float
        stats = {k: stats.get(k, 0) + info.get(k, 0) for k in set(stats) | set(info)}
        returns.append(ret)
        lengths.append(t)
    assert all(isinstance(float(v / episodes), float) for v in stats.values())
    return returns, lengths, stats


@pytest.mark.parametrize("name, time_limit, kwargs", [
    ("5m_vs_6m", 70, {"sight_range": 6}),
    ("dt-sz", 150, {}),
    ("lbf-8x8-2p-2f-coop", 25, {"sight_range": 2, "episode_limit": 25}),
    ("rware-tiny-2ag", 40, {"episode_limit": 40}),
])
def test_driven_as_epymarl_gymma_drives_it(name, time_limit, kwargs):
    key = f"smaclite_dsr:smaclite_dsr/{name}-v0"
    returns, lengths, stats = _run_gymma(key, time_limit, 3, seed=5, **kwargs)
    assert max(lengths) <= time_limit and len(lengths) == 3
    assert returns == _run_gymma(key, time_limit, 3, seed=5, **kwargs)[0]  # seeded through unwrapped.seed
    if name in ("5m_vs_6m", "dt-sz"):
        assert {"battle_won", "dead_allies", "dead_enemies", "episode_limit"} <= set(stats)


def test_rgb_array_render_mode_draws_the_replay_frame():
    env = gymnasium.make("smaclite_dsr/3m-v0", render_mode="rgb_array", sight_range=4)
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape[2] == 3
    np.testing.assert_array_equal(frame, env.unwrapped.env.vec.render(0))
    plain = gymnasium.make("smaclite_dsr/3m-v0")
    plain.reset(seed=0)
    assert plain.render() is None
    with pytest.raises(ValueError, match="render_mode must be None or 'rgb_array', got 'ansi'"):
        GymnasiumEnv("3m", render_mode="ansi")
