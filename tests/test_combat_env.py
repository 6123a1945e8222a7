"""The SMAC-style environment: observation function Z(s, n, d), actions, reward, ends, VecEnv, PettingZoo."""
import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

import smaclite_dsr
from smaclite_dsr.envs.policies import FocusFire, RandomPolicy, StopPolicy, play_episodes


def placed(scenario="5m_vs_6m", d=9.0, **kw):
    """A reset env whose units we then move by hand (observations read the unit arrays)."""
    env = smaclite_dsr.make_env(scenario, sight_range=d, seed=0, spawn_jitter=0.0, **kw)
    env.reset()
    return env


def move(env, unit, xy):
    env.vec.world.pos[0, unit] = xy
    env.vec._invalidate()


def test_sight_boundary_and_scale():
    env = placed()
    lay = env.vec.layout
    names = lay.obs_names()
    move(env, 0, (10, 16))
    move(env, 5, (18.9, 16))  # enemy 0 at distance 8.9
    obs = env.get_obs()[0]
    assert obs[names.index("enemy_0_distance")] == pytest.approx(8.9 / 9)
    assert obs[names.index("enemy_0_rel_x")] == pytest.approx(8.9 / 9)
    assert obs[names.index("enemy_0_health")] == 1.0
    env.set_sight_range(6)
    obs6 = env.get_obs()[0]
    start = names.index("enemy_0_attackable")
    assert not obs6[start:start + len(lay.enemy)].any()  # hidden: the whole row is zero
    env.set_sight_range(12)
    assert env.get_obs()[0][names.index("enemy_0_distance")] == pytest.approx(8.9 / 9)  # always / 9
    move(env, 5, (19.0, 16))  # exactly 9 away: not visible (distance < d)
    env.set_sight_range(9)
    assert env.get_obs()[0][start:start + len(lay.enemy)].sum() == 0


def test_attack_available_within_six_even_unseen():
    env = placed(d=3)
    move(env, 0, (10, 16))
    move(env, 5, (15.5, 16))
    assert env.get_avail_actions()[0, 6] == 1  # SMAC: shoot range 6 regardless of sight
    strict = placed(d=3, attack_requires_sight=True)
    move(strict, 0, (10, 16))
    move(strict, 5, (15.5, 16))
    assert strict.get_avail_actions()[0, 6] == 0


def test_dead_agent_only_noop_and_zero_obs():
    env = placed()
    env.vec.world.alive[0, 2] = False
    env.vec._invalidate()
    assert env.get_avail_actions()[2].tolist() == [1] + [0] * 11
    assert not env.get_obs()[2].any()


def test_bad_actions_named():
    env = placed()
    acts = [1] * 5
    acts[3] = 0
    with pytest.raises(ValueError, match=r"agent 3: action 0 \(no-op\) is not available"):
        env.step(acts)
    acts[3] = 11
    with pytest.raises(ValueError, match=r"agent 3: action 11 \(target 5\) is not available"):
        env.step(acts)
    with pytest.raises(ValueError, match="out of range"):
        env.step([1, 1, 1, 1, 40])
    with pytest.raises(ValueError, match="expected 5 actions"):
        env.step([1, 1, 1])
    with pytest.raises(ValueError, match="integers"):
        env.step([1.0] * 5)
    env.step(np.array([1] * 5, dtype=np.int32))  # numpy ints are fine
    env.step((np.int64(1),) * 5)


def test_episode_limit_is_a_truncated_loss():
    env = smaclite_dsr.make_env("5m_vs_6m", seed=0, episode_limit=4)
    env.reset()
    for t in range(4):
        reward, terminated, info = env.step([1] * 5)
    assert terminated and info["episode_limit"] and not info["battle_won"]
    assert info["episode"]["length"] == 4
    with pytest.raises(RuntimeError, match="episode is over"):
        env.step([1] * 5)


def run_episodes(scenario, policy, n, seed=0):
    return play_episodes(smaclite_dsr.make_vec_env(scenario, 10, seed=seed), policy, n)


def test_focus_fire_beats_stop_on_3s5z():
    ff = run_episodes("3s5z", FocusFire(), 50)
    stop = run_episodes("3s5z", StopPolicy(), 50)
    ff_wins = sum(e["battle_won"] for e in ff)
    assert sum(e["battle_won"] for e in stop) == 0
    assert ff_wins >= 8
    assert np.mean([e["return"] for e in ff]) > 10 * max(np.mean([e["return"] for e in stop]), 0.1)


def test_stop_only_loses_5m_vs_6m():
    eps = run_episodes("5m_vs_6m", StopPolicy(), 20)
    assert not any(e["battle_won"] or e["episode_limit"] for e in eps)  # eliminated, not timed out
    assert all(e["return"] == 0 for e in eps)  # passive allies never deal damage


def test_reward_scale():
    # without shields or heals to regenerate, the return is at most 20 (SMAC's scaling) ...
    for ep in run_episodes("5m_vs_6m", FocusFire(), 20):
        assert 0 < ep["return"] <= 20 + 1e-4
    # ... and a win pays the 200 win bonus, scaled by max_reward / 20 (1510 on 3s5z); SMAC's abs() of
    # the damage delta also pays for enemy shield regeneration, so protoss returns may pass 20
    wins = [ep for ep in run_episodes("3s5z", FocusFire(), 30) if ep["battle_won"]]
    assert wins and all(ep["return"] >= (200 + 8 * 10) / 1510 * 20 for ep in wins)


def trajectory(seed, n_steps=60, n_envs=1):
    env = smaclite_dsr.make_vec_env("3s5z", n_envs, seed=seed)
    env.reset()
    pol = RandomPolicy(seed=123)
    out = []
    for _ in range(n_steps):
        r, d, _ = env.step(pol(env))
        out.append((env.get_obs().copy(), env.get_state().copy(), r.copy(), d.copy()))
    return out


def test_same_seed_same_trajectory():
    a, b = trajectory(7), trajectory(7)
    for x, y in zip(a, b):
        for u, v in zip(x, y):
            np.testing.assert_array_equal(u, v)
    c = trajectory(8)
    assert any(not np.array_equal(x[0], y[0]) for x, y in zip(a, c))  # the seed matters (spawn jitter)


def test_vec_env_autoreset_and_final_obs():
    env = smaclite_dsr.make_vec_env("5m_vs_6m", 3, seed=1, episode_limit=3)
    obs, state = env.reset()
    assert obs.shape == (3, 5, 55) and state.shape == (3, 275)
    for _ in range(2):
        _, d, _ = env.step(np.ones((3, 5), dtype=int))
        assert not d.any()
    env.set_sight_range([3, 6, 9])
    rewards, d, infos = env.step(np.ones((3, 5), dtype=int))
    assert d.all() and rewards.shape == (3,)
    for e in range(3):
        ep = infos[e]["episode"]
        assert ep["length"] == 3 and ep["episode_limit"]
        assert ep["sight_range"] == 9  # the range the episode started with
        assert infos[e]["final_obs"].shape == (5, 55)
    assert (env._ep_length == 0).all()  # reset themselves
    env.set_sight_range(12, env_ids=[1])  # at the boundary: the new episode runs under d = 12
    assert env.sight_range.tolist() == [3, 12, 9]
    for _ in range(3):
        _, d, infos = env.step(np.ones((3, 5), dtype=int))
    assert [infos[e]["episode"]["sight_range"] for e in range(3)] == [3, 12, 9]


def test_vec_env_first_env_matches_single_env():
    vec = smaclite_dsr.make_vec_env("3s5z", 4, seed=3)
    single = smaclite_dsr.make_env("3s5z", seed=3)
    vo, _ = vec.reset()
    so, _ = single.reset()
    np.testing.assert_array_equal(vo[0], so)


def test_bad_sight_range():
    env = placed()
    with pytest.raises(ValueError, match="positive"):
        env.set_sight_range(0)
    with pytest.raises(ValueError, match="positive"):
        smaclite_dsr.make_env("5m_vs_6m", sight_range=-3)


def test_pettingzoo_api():
    env = smaclite_dsr.parallel_env("3s5z", seed=0)
    parallel_api_test(env, num_cycles=200)
    obs, _ = env.reset(seed=1, options={"sight_range": 4})
    assert env.env.sight_range == 4
    assert set(obs["agent_0"]) == {"observation", "action_mask"}
    assert env.state().shape == (8 * 128,)


def test_render_frame():
    env = smaclite_dsr.make_env("MMM2", seed=0)
    env.reset()
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert (frame.reshape(-1, 3) == (52, 120, 246)).all(axis=1).any()  # allies drawn in blue
