"""Seeded combat trajectories are frozen: a refactor of the simulator or the env kernels must reproduce
them bit for bit. The digests were computed on the code before the kernels took structs (issue 22);
a change that alters them alters the game, and has to say so and update them."""
import hashlib

import numpy as np
import pytest

import smaclite_dsr

CASES = {
    # name: (scenario, env options, per-agent ranges, digest); together they play every rule: shields and
    # double attacks (3s5z), heals and armour bonus (MMM2), beams and dynamic teams (dt-csz), SMAC's
    # global state, per-agent sight ranges and sight-gated attacks (5m_vs_6m)
    "3s5z": ("3s5z", {}, None, "c8a1d52133d42491aea82cd86761103453cf4b41c4df0443aae2e9ba1fdfd4b4"),
    "MMM2-global": ("MMM2", {"state": "global"}, None,
                    "c1ac26e5ccc7dccb6781dd700392d31378d4e9cbe1fb82b95ce5d6f08d42ab18"),
    "dt-csz": ("dt-csz", {}, None, "d16acc462e5c683dd9a168590928352f798062fbab3fc9dd1819f7503ec4b0cb"),
    "5m_vs_6m-per-agent": ("5m_vs_6m", {"attack_requires_sight": True}, [[3, 6, 9, 12, 15], [15, 12, 9, 6, 3]],
                           "7469ab3602c3c41bae902c13f768d4ab95238db0d340978488404f9bff681530"),
}


def trajectory_digest(scenario, options, agent_ranges, n_envs=2, steps=60, seed=3):
    """sha256 of every value a trainer reads over `steps` random-policy steps of `n_envs` autoreset envs."""
    env = smaclite_dsr.make_vec_env(scenario, n_envs, seed=seed, episode_limit=25, **options)
    rng = np.random.default_rng(seed)
    h = hashlib.sha256()
    if agent_ranges is not None:
        env.set_agent_sight_ranges(agent_ranges)
    env.reset()
    for _ in range(steps):
        avail = env.get_avail_actions()
        for value in (env.get_obs(), env.get_state(), avail, env.get_entities(), env.get_obs_mask()):
            h.update(np.ascontiguousarray(value).tobytes())
        reward, terminated, infos = env.step((rng.random(avail.shape) * avail).argmax(-1))
        h.update(reward.tobytes())
        h.update(terminated.tobytes())
        for info in infos:
            h.update(repr([info[k] for k in ("battle_won", "dead_allies", "dead_enemies", "episode_limit")]).encode())
            for k in ("final_obs", "final_state", "final_entities", "final_obs_mask"):
                if k in info:
                    h.update(info[k].tobytes())
    w = env.world
    for value in (w.pos, w.hp, w.shield, w.energy, w.cooldown, w.order, w.target):
        h.update(np.ascontiguousarray(value).tobytes())
    env.close()
    return h.hexdigest()


@pytest.mark.parametrize("case", sorted(CASES))
def test_seeded_trajectory_is_frozen(case):
    *args, digest = CASES[case]
    assert trajectory_digest(*args) == digest
