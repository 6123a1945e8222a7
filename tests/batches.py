"""Real training batches for tests: random-policy episodes collected on a VecEnv and sampled from a
replay buffer exactly as the training loop does."""
import functools

import numpy as np

import smaclite_dsr
from smaclite_dsr.train.buffer import EpisodeRecorder, ReplayBuffer, fields_of
from smaclite_dsr.train.rollout import step_values


@functools.lru_cache(maxsize=None)
def real_batch(scenario, learner_cls, n_episodes=8, episode_limit=80, seed=0, **env_args):
    """A batch of random-policy episodes of different lengths, as the replay buffer samples them (made
    once per argument set: the learners do not modify it)."""
    env_args = {k: list(v) if isinstance(v, tuple) else v for k, v in env_args.items()}
    env = smaclite_dsr.make_vec_env(scenario, 4, seed=seed, episode_limit=episode_limit, **env_args)
    env.reset(seed=seed)
    names = learner_cls.STEP_FIELDS
    spec = fields_of(step_values(env, names))
    info = env.get_env_info()
    rec = EpisodeRecorder(4, episode_limit, spec, info["n_agents"], info["n_actions"])
    buf = ReplayBuffer(n_episodes, episode_limit, spec, info["n_agents"], info["n_actions"])
    rng = np.random.default_rng(seed)
    while buf.size < n_episodes:
        rec.observe(step_values(env, names), env.get_avail_actions())
        av = env.get_avail_actions()
        acts = (rng.random(av.shape) * av).argmax(-1)
        rewards, term, infos = env.step(acts)
        rec.act(acts, rewards, term & ~np.array([i.get("episode_limit", False) for i in infos]))
        for i in np.flatnonzero(term):
            if buf.size < n_episodes:
                buf.add(rec.finish(i, {n: infos[i][f"final_{n}"] for n in names}, infos[i]["final_avail_actions"]))
            rec.restart([i])
    env.close()
    return buf.sample(n_episodes, rng), info
