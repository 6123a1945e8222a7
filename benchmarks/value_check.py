"""Does a Q-learning run's value track what its policy earns? For each saved model of a QMIX, VDN or IQL
run: play test episodes (the evaluation epsilon, as a test point does), then put the mixer's Q_tot of
the actions taken (IQL: the agents' mean Q) beside the discounted return the episodes actually earned,
in the learner's own units (rewards standardised with the model's running statistics where the run
standardises them; a timeout ends the return where the run stored it as a terminal, and is
bootstrapped from the value of its last state where the run bootstraps).

    python benchmarks/value_check.py runs/3m/qmix/sight9/seed0                       # every model of the run
    python benchmarks/value_check.py RUN --model model_200015.pt --model model_300015.pt --episodes 200

A learner whose Q_tot at the first step stays far above the return it earns, while its policy changes
under it, is overestimating: its greedy policy then follows the errors rather than the returns.
Prints one line a model: win rate (combat), episode length, share of timeouts, raw return, the reward
statistics, and predicted against earned at the first step and over all steps, split by whether
the episode timed out. Not a test; numbers depend on the episodes' seed (`--seed`).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from smaclite_dsr.train import checkpoint  # noqa: E402
from smaclite_dsr.train.buffer import EpisodeRecorder, ReplayBuffer, fields_of  # noqa: E402
from smaclite_dsr.train.policy import Policy, load_policy  # noqa: E402
from smaclite_dsr.train.rollout import finished_episode, make_envs, step_values  # noqa: E402


def discounted_returns(rewards: torch.Tensor, ends: torch.Tensor, filled: torch.Tensor, gamma: float,
                       tail: torch.Tensor | None = None) -> torch.Tensor:
    """G_t = r_t + gamma * G_{t+1} within each episode [B, T], 0 past its end; `ends` [B, T] marks the steps
    after which nothing more is earned (terminals); `tail` [B] the value credited after an episode's
    last step when that step is no terminal (a bootstrapped timeout), 0 by default."""
    b, t = rewards.shape
    g = torch.zeros_like(rewards)
    lengths = filled.sum(1).long()
    running = torch.zeros(b, dtype=rewards.dtype)
    for i in range(t - 1, -1, -1):
        last = lengths == i + 1
        after = torch.where(last, tail if tail is not None else torch.zeros(b, dtype=rewards.dtype), running)
        running = (rewards[:, i] + gamma * after * (1 - ends[:, i])) * filled[:, i]
        g[:, i] = running
    return g


def play(policy: Policy, episodes: int, seed: int):
    """`episodes` test-mode episodes of the policy on 10 envs, as one batch (and each one's battle_won)."""
    cfg, learner = policy.cfg, policy.learner
    env = make_envs(cfg, 10, seed=seed)
    env.reset(seed=seed, sight_range=policy.eval_sight())
    info = env.get_env_info()
    fields = tuple(learner.STEP_FIELDS)
    dims = (info["episode_limit"], fields_of(step_values(env, fields)), info["n_agents"], info["n_actions"])
    recorder, buffer = EpisodeRecorder(env.n_envs, *dims), ReplayBuffer(episodes, *dims)
    acting, rng, won, timed_out = learner.start_acting(env.n_envs), np.random.default_rng(seed), [], []
    while len(buffer) < episodes:
        values, avail = step_values(env, fields), env.get_avail_actions()
        recorder.observe(values, avail)
        actions = learner.act(acting, values, avail, 0, True, rng)
        rewards, terminated, infos = env.step(actions)
        timeout = np.array([bool(terminated[i] and infos[i].get("episode_limit", False)) for i in range(env.n_envs)])
        recorder.act(actions, rewards, terminated & (~timeout | cfg.timeout_as_terminal))  # as the run stored it
        done = np.flatnonzero(terminated)
        for i in done:
            if len(buffer) < episodes:
                episode = finished_episode(recorder, fields, int(i), infos[i])
                buffer.add({k: np.copy(v) if isinstance(v, np.ndarray) else v for k, v in episode.items()})
                won.append(infos[i]["episode"].get("battle_won"))
                timed_out.append(bool(timeout[i]))
        recorder.restart(done)
        learner.reset_acting(acting, done)
    env.close()
    batch = buffer.sample(episodes, np.random.default_rng(0))  # all of them, in the order played (sorted)
    return batch, won, np.array(timed_out)


def check(run_dir: Path, model: Path, episodes: int, seed: int) -> str:
    policy = load_policy(run_dir, model, "cpu", agent_only=False)
    cfg, learner = policy.cfg, policy.learner
    if not hasattr(learner, "_episode_qs"):
        raise SystemExit(f"value_check: {run_dir} trains {cfg.learner}; this check reads Q-learning runs (QMIX, VDN, "
                         "IQL)")
    batch, won, timed_out = play(policy, episodes, seed)
    with torch.no_grad():
        q, _ = learner._episode_qs(batch)
        chosen = q[:, :-1].gather(-1, batch.actions.unsqueeze(-1)).squeeze(-1)
        if learner.mixer is not None:
            predicted = learner._mix(learner.mixer, chosen, batch.state[:, :-1], batch.filled)[..., 0]
            every = torch.ones(q.shape[:2])  # every state, the final one included
            last_values = learner._mix(learner.mixer, q.max(-1).values, batch.state, every)[..., 0]
        else:
            predicted, last_values = chosen.mean(-1), q.max(-1).values.mean(-1)
        stats = learner.reward_stats
        rewards = stats.normalise(batch.reward) if cfg.algo.standardise_rewards else batch.reward
    lengths = batch.filled.sum(1).long()
    tail = last_values[torch.arange(len(lengths)), lengths]  # the value of each episode's final state
    earned = discounted_returns(rewards, batch.terminated, batch.filled, cfg.algo.gamma, tail)
    real, timeouts = batch.filled.bool(), torch.as_tensor(timed_out)

    def pair(rows: torch.Tensor) -> str:
        if not rows.any():
            return "-"
        return f"{predicted[rows, 0].mean():.2f} vs {earned[rows, 0].mean():.2f}"

    win = f"win {np.mean([bool(w) for w in won]):.2f}, " if None not in won else ""
    scale = (f"rewards standardised (mean {float(stats.mean):.4f}, std {float(stats.var) ** 0.5:.4f})"
             if cfg.algo.standardise_rewards else "rewards not standardised")
    return (f"{model.name} (step {policy.t_env:,}): {win}length {lengths.float().mean():.1f}, timeouts "
            f"{timeouts.float().mean():.2f}, raw return {batch.reward.sum(1).mean():.2f}; {scale}; Q_tot at the "
            f"first step against earned "
            f"{pair(torch.ones_like(timeouts))} (timeouts {pair(timeouts)}, others {pair(~timeouts)}); over all "
            f"steps {predicted[real].mean():.2f} vs {earned[real].mean():.2f}")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run_dir", type=Path)
    p.add_argument("--model", action="append", default=[], help="a model file of the run (default: every one)")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--seed", type=int, default=4321, help="the test episodes' seed")
    a = p.parse_args()
    folder = checkpoint.checkpoint_dir(a.run_dir)
    try:
        saved = checkpoint.models(a.run_dir)
    except FileNotFoundError as exc:
        raise SystemExit(f"value_check: {exc}") from None
    for model in [folder / m for m in a.model] or saved:
        try:
            print(check(a.run_dir, model, a.episodes, a.seed), flush=True)
        except (checkpoint.CheckpointError, FileNotFoundError) as exc:
            known = ", ".join(f.name for f in saved)
            raise SystemExit(f"value_check: {exc} (the run's models: {known})") from None
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
