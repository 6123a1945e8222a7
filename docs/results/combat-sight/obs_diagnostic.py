"""What an agent's observation holds on 8m_vs_9m at each sight range (the issue's three suspects).

    python docs/results/combat-sight/obs_diagnostic.py [RUN_DIR]

Plays 64 episodes per range with SMAC's focus-fire heuristic, or with the trained policy of RUN_DIR
(greedy, its latest model), 16 envs, seed 1, and reports, over live
agents and steps: the units an agent sees (allies, enemies), the largest and the 99th percentile of
|feature| in its observation (distances and offsets are divided by 9 at every range), the observation
and state sizes (MAPPO's critic reads the global state, the same at every range; `state=concat_obs`
would make it the agents' observations side by side).
"""
import sys

import numpy as np

from smaclite_dsr.envs import make_vec_env
from smaclite_dsr.envs.policies import POLICIES
from smaclite_dsr.train.policy import load_policy
from smaclite_dsr.train.rollout import step_values


class Trained:
    """A run's greedy policy as a callable of the env, like the scripted ones."""

    def __init__(self, run_dir: str, n_envs: int):
        self.learner = load_policy(run_dir).learner
        self.acting = self.learner.start_acting(n_envs)
        self.rng = np.random.default_rng(0)

    def __call__(self, env) -> np.ndarray:
        return self.learner.act(self.acting, step_values(env, self.learner.STEP_FIELDS), env.get_avail_actions(),
                                0, True, self.rng)


print("policy:", sys.argv[1] if len(sys.argv) > 1 else "focus_fire")
for d in (3, 9, 15, 21):
    env = make_vec_env("8m_vs_9m", 16, sight_range=d, seed=1)
    policy = Trained(sys.argv[1], 16) if len(sys.argv) > 1 else POLICIES["focus_fire"]()
    A, E = env.n_agents, env.n_enemies
    seen_allies, seen_enemies, feats, episodes = [], [], [], 0
    env.reset()
    while episodes < 64:
        alive = env.world.alive[:, :A]
        hidden = env.get_obs_mask().astype(bool)  # (envs, agents, agents + enemies)
        present = env.world.alive[:, None, :]
        visible = ~hidden & present
        seen_allies.append((visible[:, :, :A].sum(-1) - 1)[alive])  # minus itself
        seen_enemies.append(visible[:, :, A:].sum(-1)[alive])
        feats.append(np.abs(env.get_obs()[alive]).ravel())
        _, terminated, _ = env.step(policy(env))
        episodes += int(terminated.sum())
        if isinstance(policy, Trained):
            policy.learner.reset_acting(policy.acting, np.flatnonzero(terminated))
    f = np.concatenate(feats)
    print(f"d = {d:>2}: sees {np.concatenate(seen_allies).mean():.2f} of {A - 1} allies and "
          f"{np.concatenate(seen_enemies).mean():.2f} of {E} enemies; |feature| max {f.max():.2f}, "
          f"99th percentile {np.percentile(f, 99):.2f}, share > 1 {np.mean(f > 1):.4f}; "
          f"obs {env.obs_dim}, state {env.state_dim}", flush=True)
