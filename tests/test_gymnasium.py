"""The gymnasium adapter: registration (the ids that name a setting included), gymnasium's checker, the
unavailable-action rule, the env that chooses its own sight range, and the env driven as EPyMARL drives
it: its gymma wrapper (src/envs/gymma.py, src/envs/wrappers.py) under its episode runner
(src/runners/episode_runner.py)."""
from __future__ import annotations

import shutil

import gymnasium
import numpy as np
import pytest
from gymnasium.spaces import flatdim, flatten
from gymnasium.utils.env_checker import check_env
from gymnasium.wrappers import TimeLimit

import smaclite_dsr
from smaclite_dsr.adapters.sight_choosing_env import SightChoosingEnv
from smaclite_dsr.envs import GymnasiumEnv
from smaclite_dsr.gymnasium_ids import shipped_scenarios
from smaclite_dsr.scenario import known_scenarios, load_scenario, scenario_path
from smaclite_dsr.sight import SlidingWindowUCB

# gymnasium's checker warns that `seed()` exists; it does because gymma calls env.unwrapped.seed(seed)
pytestmark = pytest.mark.filterwarnings("ignore:.*Official support for the `seed` function is dropped")


def test_every_shipped_scenario_is_registered_with_its_episode_limit():
    for name in known_scenarios():
        spec = gymnasium.spec(f"smaclite_dsr/{name}-v0")
        scen = load_scenario(name)
        assert spec.kwargs == {"scenario": name, "registered_limit": scen.episode_limit}
        assert spec.max_episode_steps == scen.episode_limit
        assert shipped_scenarios()[name].kind == scen.kind
    assert gymnasium.spec("smaclite_dsr/scenario-v0").max_episode_steps is None


GRIDS = {"8m_vs_9m": [3, 6, 9, 12, 15, 18, 21], "dt-sz": [3, 6, 9, 12, 15, 18, 21],
         "lbf-10x10-4p-4f-coop": [2, 4, 6, 8, 10], "lbf-8x8-2p-2f-coop": [2, 4, 6, 8],
         "rware-tiny-2ag": [1, 2, 3, 4, 5]}


@pytest.mark.parametrize("name", sorted(GRIDS))
def test_ids_name_the_papers_sight_ranges_and_dsr_sets(name):
    # the paper's rows: 8m_vs_9m-21s, 10x10-4p-4f-coop-10s; DSR over {3, ..., d} etc.; no range the env
    # cannot serve (LBF's 8x8 field: at most 8)
    grid = GRIDS[name]
    ids = {k for k in gymnasium.registry if k.startswith(f"smaclite_dsr/{name}-")}
    assert ids == {f"smaclite_dsr/{name}-v0"} | {f"smaclite_dsr/{name}-{d}s-v0" for d in grid} | {
        f"smaclite_dsr/{name}-dsr{d}-v0" for d in grid[1:]}
    limit = load_scenario(name).episode_limit
    for d in grid:
        spec = gymnasium.spec(f"smaclite_dsr/{name}-{d}s-v0")
        assert spec.kwargs == {"scenario": name, "sight_range": d, "registered_limit": limit}
        assert spec.max_episode_steps == limit
    spec = gymnasium.spec(f"smaclite_dsr/{name}-dsr{grid[-1]}-v0")
    assert spec.kwargs == {"scenario": name, "ranges": grid, "registered_limit": limit}
    assert spec.max_episode_steps == limit
    fixed = gymnasium.make(f"smaclite_dsr/{name}-{grid[-1]}s-v0").unwrapped
    plain = gymnasium.make(f"smaclite_dsr/{name}-v0").unwrapped
    assert fixed.sight_range == grid[-1] and fixed.observation_space == plain.observation_space


def test_make_by_module_prefixed_id_with_kwargs():
    env = gymnasium.make("smaclite_dsr:smaclite_dsr/3s5z-v0", sight_range=6, state="global", action_mask_in_info=True)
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
    plain = gymnasium.make("smaclite_dsr/3s5z-v0")
    assert plain.reset(seed=0)[1] == {} and "action_mask" not in plain.step(plain.action_space.sample())[4]
    with pytest.raises(ValueError, match="action_mask_in_info must be True or False, got 'yes'"):
        gymnasium.make("smaclite_dsr/3s5z-v0", action_mask_in_info="yes")


def test_make_from_a_yaml_path_and_scenario_overrides(tmp_path):
    path = tmp_path / "mine.yaml"
    shutil.copy(scenario_path("3m"), path)
    env = gymnasium.make("smaclite_dsr/scenario-v0", scenario=str(path), episode_limit=4, spawn_jitter=0,
                         action_mask_in_info=True)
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


def test_an_episode_limit_above_the_ids_is_refused_and_scenario_v0_honours_it():
    # LBF's registered limit is 50; players who never move eat nothing, so only a limit ends the episode
    def length(env):
        env.reset(seed=0)
        for t in range(1, 300):
            _, _, terminated, truncated, info = env.step([0, 0])
            if terminated or truncated:
                return t, truncated, info.get("episode_limit", False)

    with pytest.raises(ValueError, match=r"episode_limit=200 is above this id's time limit of 50 steps .*"
                                         r"'smaclite_dsr/scenario-v0' with scenario='lbf-8x8-2p-2f-coop', "
                                         r"episode_limit=200"):
        gymnasium.make("smaclite_dsr/lbf-8x8-2p-2f-coop-v0", episode_limit=200)
    assert length(gymnasium.make("smaclite_dsr/lbf-8x8-2p-2f-coop-v0", episode_limit=30)) == (30, True, True)
    assert length(gymnasium.make("smaclite_dsr/scenario-v0", scenario="lbf-8x8-2p-2f-coop",
                                 episode_limit=200)) == (200, True, True)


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
    """What EPyMARL's GymmaWrapper does with an id (written from its src/envs/gymma.py and wrappers.py, not
    copied): gymnasium.make(key, **env_args), gymnasium's TimeLimit at `time_limit` (gymma's default 100),
    each agent's observation through spaces.flatten and zero-padded to the longest, every action of an
    agent's Discrete space available, the state the observations concatenated, `episode_limit` the
    time limit, seeding through env.unwrapped.seed."""

    def __init__(self, key, time_limit=100, seed=0, **env_args):
        self.env = TimeLimit(gymnasium.make(key, **env_args), max_episode_steps=time_limit)
        self.spaces = self.env.observation_space
        self.n_agents = self.env.unwrapped.n_agents
        self.episode_limit = time_limit
        self.width = max(flatdim(s) for s in self.spaces)
        self.n_actions = max(s.n for s in self.env.action_space)
        try:
            self.env.unwrapped.seed(seed)
        except Exception:
            self.env.reset(seed=seed)

    def _keep(self, obs):
        flat = [flatten(space, o) for space, o in zip(self.spaces, obs)]
        self.obs = [np.pad(o, (0, self.width - len(o))) for o in flat]

    def reset(self):
        obs, info = self.env.reset(seed=None, options=None)
        self._keep(obs)
        return self.obs, info

    def step(self, actions):
        obs, reward, terminated, truncated, info = self.env.step([int(a) for a in actions])
        self._keep(obs)
        return self.obs, reward, terminated, truncated, info

    def get_obs(self):
        return self.obs

    def get_state(self):
        return np.concatenate(self.obs).astype(np.float32)

    def get_state_size(self):
        return getattr(self.env.unwrapped, "state_size", self.n_agents * self.width)

    def get_avail_actions(self):
        return [[1] * s.n + [0] * (self.n_actions - s.n) for s in self.env.action_space]


def run_episodes(env, episodes, rng, policy=None, stats=None):
    """EPyMARL's episode runner (src/runners/episode_runner.py): per step it reads state, avail actions and
    observations, acts, steps, and stores `terminated or truncated` != info["episode_limit"] as the
    transition's terminal flag (what targets do not bootstrap through); at an episode's end it adds every
    value of the last info into its statistics, which it logs as value / episodes."""
    stats, episodes_played = {} if stats is None else stats, []
    for _ in range(episodes):
        env.reset()
        t, ret, terminated, flags = 0, 0.0, False, []
        while not terminated:
            state, avail, obs = env.get_state(), np.array(env.get_avail_actions()), env.get_obs()
            assert len(state) == env.get_state_size() and len(obs) == env.n_agents
            actions = policy(t) if policy else [int(rng.choice(np.flatnonzero(a))) for a in avail]
            _, reward, terminated, truncated, info = env.step(actions)
            terminated = terminated or truncated
            flags.append(terminated != info.get("episode_limit", False))
            ret += reward
            t += 1
        stats.update({k: stats.get(k, 0) + info.get(k, 0) for k in set(stats) | set(info)})
        stats["n_episodes"] = 1 + stats.get("n_episodes", 0)
        stats["ep_length"] = t + stats.get("ep_length", 0)
        episodes_played.append({"return": ret, "length": t, "stored_terminal": flags[-1], "info": info})
    return episodes_played, stats


def logged(stats):
    """The runner's log of its statistics: each value over the number of episodes, as EPyMARL's logger
    takes it (a number)."""
    return {k + "_mean": float(v / stats["n_episodes"]) for k, v in stats.items() if k != "n_episodes"}


COMBAT = [n for n in known_scenarios() if load_scenario(n).kind in ("combat", "dynamic_team")]


@pytest.mark.parametrize("name", COMBAT)
def test_gymma_default_time_limit_leaves_only_scalars_in_the_statistics(name):
    # gymma's default time_limit (100) on every combat map: an episode of random actions ends in a battle,
    # one where everyone walks north is cut by gymma's TimeLimit on the maps whose limit is above 100
    # (3s_vs_5z: 250; with seed 0 the walk outruns the enemy on every map); whatever step ends an
    # episode, the statistics are numbers
    env = Gymma(f"smaclite_dsr:smaclite_dsr/{name}-v0", seed=0)
    played, stats = run_episodes(env, 1, np.random.default_rng(1))
    north, stats = run_episodes(env, 1, None, policy=lambda t: [2] * env.n_agents, stats=stats)
    assert all(isinstance(v, (bool, int, float, np.number, np.bool_)) for v in stats.values()), stats
    log = logged(stats)
    assert {"battle_won_mean", "dead_allies_mean", "dead_enemies_mean", "episode_limit_mean"} <= set(log)
    assert log["ep_length_mean"] == (played[0]["length"] + north[0]["length"]) / 2
    limit = load_scenario(name).episode_limit
    assert north[0]["length"] == min(limit, 100) and north[0]["stored_terminal"] == (limit > 100)


def test_a_gymma_cut_is_stored_as_terminal_and_the_maps_own_limit_bootstraps():
    # gymma's TimeLimit below the map's limit: this env cannot know of the cut, so EPyMARL stores it as a
    # terminal state (hence docs/environments.md, "EPyMARL": time_limit = the map's episode limit); the
    # map's own limit is a truncation EPyMARL bootstraps through. Everyone stops, so nothing ends the episode sooner.
    stop = lambda t: [1, 1]  # noqa: E731
    cut = Gymma("smaclite_dsr/rware-tiny-2ag-v0", time_limit=30)
    (episode,), _ = run_episodes(cut, 1, None, policy=stop)
    assert (episode["length"], episode["stored_terminal"]) == (30, True)
    assert set(episode["info"]) <= {"episode_limit"} and "action_mask" not in episode["info"]
    own = Gymma("smaclite_dsr/rware-tiny-2ag-v0", time_limit=30, episode_limit=30)
    (episode,), _ = run_episodes(own, 1, None, policy=stop)
    assert (episode["length"], episode["stored_terminal"], episode["info"]["episode_limit"]) == (30, False, True)
    limits = {n: load_scenario(n).episode_limit for n in COMBAT}
    assert limits["3s_vs_5z"] == 250 and limits["MMM2"] == 180  # what gymma's 100 would cut short


@pytest.mark.parametrize("name, time_limit, kwargs", [
    ("5m_vs_6m-6s", 70, {}),
    ("dt-sz", 150, {}),
    ("lbf-8x8-2p-2f-coop-2s", 25, {"episode_limit": 25}),
    ("rware-tiny-2ag", 40, {"episode_limit": 40}),
])
def test_driven_as_epymarl_drives_it_reproducibly(name, time_limit, kwargs):
    key = f"smaclite_dsr:smaclite_dsr/{name}-v0"
    played, _ = run_episodes(Gymma(key, time_limit, seed=5, **kwargs), 3, np.random.default_rng(5))
    assert max(p["length"] for p in played) <= time_limit
    again, _ = run_episodes(Gymma(key, time_limit, seed=5, **kwargs), 3, np.random.default_rng(5))
    assert [p["return"] for p in played] == [p["return"] for p in again]  # seeded through unwrapped.seed


def test_the_dsr_env_chooses_by_sw_ucb_from_its_finished_episodes():
    # The env's choices are those of the paper's SW-UCB told the same (range, return) pairs: each range of
    # {2, 4, 6, 8} once in order, then the argmax of equation (3); LBF's return_scale is 1.
    env = gymnasium.make("smaclite_dsr/lbf-8x8-2p-2f-coop-dsr8-v0").unwrapped
    assert isinstance(env, SightChoosingEnv) and env.controller.ranges == (2.0, 4.0, 6.0, 8.0)
    assert env.observation_space == gymnasium.make("smaclite_dsr/lbf-8x8-2p-2f-coop-8s-v0").observation_space
    reference = SlidingWindowUCB((2, 4, 6, 8), c=2.0, window=5000, return_scale=1.0)
    rng = np.random.default_rng(0)
    chosen = []
    for episode in range(12):
        obs, info = env.reset(seed=episode)
        d = reference.select()
        assert info["sight_range"] == d == env.sight_range
        chosen.append(d)
        ret, done = 0.0, False
        while not done:
            _, reward, terminated, truncated, info = env.step(
                [int(rng.choice(np.flatnonzero(a))) for a in env.get_avail_actions()])
            ret += reward
            done = terminated or truncated
            assert info["sight_range"] == d
        reference.update(d, ret)
    assert chosen[:4] == [2.0, 4.0, 6.0, 8.0]
    assert env.controller.stats() == reference.stats() and env.controller.window.total == 12


def test_the_dsr_env_counts_a_cut_episode_at_the_next_reset_and_not_evaluation_episodes():
    env = gymnasium.make("smaclite_dsr/rware-tiny-2ag-dsr3-v0").unwrapped
    env.reset(seed=0)
    for _ in range(5):  # a wrapper's time limit cuts the episode here
        env.step([0, 0])
    assert env.controller.window.total == 0
    env.reset(options={"sight_range": 3})  # the cut episode is told now; this one is played at d = 3 ...
    assert env.controller.stats()[1.0] == (0.0, 1) and env.sight_range == 3
    for _ in range(5):
        env.step([0, 0])
    env.reset()  # ... and is not told
    assert env.controller.window.total == 1 and env.sight_range == 2.0  # the next untried range
    with pytest.raises(TypeError, match="chooses its sight range itself"):
        gymnasium.make("smaclite_dsr/rware-tiny-2ag-dsr3-v0", sight_range=2)
    with pytest.raises(ValueError, match="sight ranges must be distinct"):
        gymnasium.make("smaclite_dsr/rware-tiny-2ag-dsr3-v0", ranges=[1, 1])


def test_the_dsr_env_under_epymarl_logs_the_mean_chosen_range():
    env = Gymma("smaclite_dsr:smaclite_dsr/3m-dsr9-v0", time_limit=60, seed=2)
    played, stats = run_episodes(env, 4, np.random.default_rng(2))
    assert [p["info"]["sight_range"] for p in played] == [3.0, 6.0, 9.0, env.env.unwrapped.sight_range]
    assert logged(stats)["sight_range_mean"] == pytest.approx(sum(p["info"]["sight_range"] for p in played) / 4)
    assert env.env.unwrapped.controller.window.total == 4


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
