"""Seeded combat trajectories are frozen: a refactor of the simulator or the env kernels must reproduce
them bit for bit. The digests were computed on the code before the kernels took structs (issue 22);
a change that alters them alters the game, and has to say so and update them (last: the scripted side's
scan range, weapon range + 0.5 as StarCraft II's)."""
import hashlib

import numpy as np
import pytest

import smaclite_dsr

CASES = {
    # name: (scenario, env options, per-agent ranges, digest); together they play every rule: shields and
    # double attacks (3s5z), heals and armour bonus (MMM2), beams and dynamic teams (dt-csz), SMAC's
    # global state, per-agent sight ranges and sight-gated attacks (5m_vs_6m)
    "3s5z": ("3s5z", {}, None, "b74730eee68877bdede68db7bdc2d57558dcbc0d669bdc7eb5b0189102794958"),
    "MMM2-global": ("MMM2", {"state": "global"}, None,
                    "02e1647d18d59bf15d9f4048938f8491cc5ee49adc51f56f7e07e2e16c50e9dd"),
    "dt-csz": ("dt-csz", {}, None, "792c164bc86085764219c8fac5a97d9b675446b10983d56fe352feb17d633d09"),
    "5m_vs_6m-per-agent": ("5m_vs_6m", {"attack_requires_sight": True}, [[3, 6, 9, 12, 15], [15, 12, 9, 6, 3]],
                           "83f3f17349d587f8e6002c40ec5ceb84fdd4b1dd756b7a74223bc988e7e871e4"),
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
