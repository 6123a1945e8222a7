"""The PPO family, as EPyMARL's `ppo_learner`: IPPO (a critic on each agent's observation) and MAPPO
(a critic on the centralised state). The only difference is `critic_type`.

Read top to bottom (the hyperparameters are `configs.PPOConfig`): n-step return targets, the clipped
surrogate, acting (sampling from the masked softmax policy, one network call for all agents of all
envs), then one update on a batch of whole episodes:

    old policy  pi_old = the policy before this update (no gradient); EPyMARL's old_mac
    each of `epochs` passes over the full batch (no minibatches):
      critic    y(t) = n-step return with the *target* critic's values (`nstep_returns`);
                one Adam step on sum over real steps of (y(t) - V(t))^2 / their number
      advantage A(t) = y(t) - V(t) (V before that critic step): the n-step TD error, without GAE
                and without normalisation, as EPyMARL
      actor     one Adam step on -(clipped surrogate + entropy_coef * entropy), averaged over real steps
    target      critic copied every `target_update_interval_or_tau` updates (> 1), or moved softly
                towards the critic with tau = that value (<= 1) after each update

Unavailable actions get logits -1e10 before the softmax (EPyMARL's `mask_before_softmax`), so they
have probability 0 both when acting and in the loss. Rewards are the team reward, the same for every
agent; values, targets and advantages are per agent. `terminated` is 1 only at true terminals, so an
episode that ends by timeout bootstraps from the critic's value of its final observation.
With `skip_padding` (the default) the agent network (`nets.packed_gru`) and the critics run on
real steps only (`padding`): the same losses and gradients, less work on padded episode ends.
"""
from __future__ import annotations

import copy
from typing import Any

import numpy as np
import torch
from torch import nn

from smaclite_dsr.learners.agent_inputs import Acting, AgentInputs
from smaclite_dsr.learners.batch import EpisodeBatch
from smaclite_dsr.learners.configs import PPOConfig
from smaclite_dsr.learners.optim import gradient_step
from smaclite_dsr.learners.padding import episode_steps
from smaclite_dsr.learners.precision import Precision
from smaclite_dsr.learners.running_stats import RunningMeanStd
from smaclite_dsr.nets.agents import AGENTS
from smaclite_dsr.nets.critics import ObservationCritic, StateCritic

MASKED_LOGIT = -1e10
"""Logit of an unavailable action (EPyMARL's `mask_before_softmax`)."""
LOG_EPS = 1e-10
"""Added inside log(pi), as EPyMARL."""


# ----- targets and objective: pure functions, tested by hand ----------------------------------------
def nstep_returns(rewards: torch.Tensor, values: torch.Tensor, filled: torch.Tensor, terminated: torch.Tensor,
                  gamma: float, n: int) -> torch.Tensor:
    """n-step return targets y(t) for t = 0..T-1, per agent: [B, T, n_agents].

    rewards [B, T] (team) or [B, T, n_agents]; values [B, T+1, n_agents] at every stored step (index L
    of an episode of length L is its final observation); filled, terminated [B, T].

        y(t) = sum_{k<m} gamma^k r(t+k) + gamma^m V(t+m),   m = min(n, L - t)

    and the bootstrap term is dropped when t+m = L and the episode ended at a true terminal. So an
    episode end inside the window cuts the sum there; a timeout bootstraps from V(L). Padding steps
    (t >= L) get 0. (EPyMARL's `nstep_returns` agrees, except that at the end of a batch it adds the
    value of a padding step for an episode that terminated a few steps before the longest one.)
    """
    b, t_max = filled.shape
    if rewards.dim() == 2:
        rewards = rewards.unsqueeze(-1)
    n_agents = values.shape[-1]
    real = filled.unsqueeze(-1)  # [B, T, 1]
    ret = torch.zeros(b, t_max, n_agents, dtype=values.dtype, device=values.device)
    real_rewards = rewards * real
    for k in range(min(n, t_max)):  # reward k steps ahead, 0 past the episode's end
        r_k = torch.zeros_like(real_rewards)
        r_k[:, : t_max - k] = real_rewards[:, k:]
        ret = ret + (gamma ** k) * r_k
    lengths = filled.sum(1).long()  # [B]
    t = torch.arange(t_max, device=values.device)
    boot = torch.minimum(t.unsqueeze(0) + n, lengths.unsqueeze(1))  # [B, T]: t + m
    m = (boot - t.unsqueeze(0)).clamp_min(0)
    ended = terminated.gather(1, (lengths - 1).clamp_min(0).unsqueeze(1)).squeeze(1) > 0  # [B]
    keep = ~((boot == lengths.unsqueeze(1)) & ended.unsqueeze(1))
    v_boot = values.gather(1, boot.unsqueeze(-1).expand(b, t_max, n_agents))
    ret = ret + (gamma ** m.to(values.dtype)).unsqueeze(-1) * v_boot * keep.unsqueeze(-1).to(values.dtype)
    return ret * real


def clipped_surrogate(log_pi: torch.Tensor, old_log_pi: torch.Tensor, advantages: torch.Tensor,
                      eps_clip: float) -> torch.Tensor:
    """PPO's objective per step and agent: min(rho A, clip(rho, 1 - eps, 1 + eps) A), rho = pi / pi_old."""
    ratios = torch.exp(log_pi - old_log_pi)
    return torch.minimum(ratios * advantages, torch.clamp(ratios, 1 - eps_clip, 1 + eps_clip) * advantages)


def masked_policy(logits: torch.Tensor, avail: torch.Tensor) -> torch.Tensor:
    """Softmax over available actions: logits of unavailable ones are set to -1e10 first."""
    return torch.softmax(logits.masked_fill(~avail, MASKED_LOGIT), dim=-1)


def sample_actions(probs: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """One action per row of probs [..., n_actions], by inverting the CDF with one uniform draw each
    (actions of probability 0 are never drawn)."""
    cdf = np.cumsum(probs, axis=-1)
    u = rng.random(probs.shape[:-1] + (1,)) * cdf[..., -1:]
    return np.minimum((u >= cdf).sum(-1), probs.shape[-1] - 1)


# ----- the learner ---------------------------------------------------------------------------------
class PPOLearner:
    STEP_FIELDS = ("obs", "state")
    """What the loop records at every step (besides available actions); `act` gets these by name."""
    training_iters = 1
    """Updates per collection of `parallel_envs` episodes (EPyMARL: one per batch of the parallel runner)."""

    @classmethod
    def from_env_info(cls, cfg: PPOConfig, info: dict, device: str | torch.device = "cpu",
                      precision: str = "float32") -> "PPOLearner":
        return cls(cfg, info["n_agents"], info["obs_shape"], info["state_shape"], info["n_actions"], device, precision)

    def __init__(self, cfg: PPOConfig, n_agents: int, obs_dim: int, state_dim: int, n_actions: int,
                 device: str | torch.device = "cpu", precision: str = "float32"):
        self.cfg = cfg
        self.n_agents, self.obs_dim, self.state_dim, self.n_actions = n_agents, obs_dim, state_dim, n_actions
        self.device = torch.device(device)
        self.precision = Precision(precision, self.device)
        self.inputs = AgentInputs(n_agents, obs_dim, n_actions, cfg.obs_agent_id, cfg.obs_last_action, self.device)
        self.agent = AGENTS[cfg.agent](self.inputs.dim, cfg.hidden_dim, n_actions).to(self.device)
        if cfg.critic_type == "ac_critic":
            self.critic: nn.Module = ObservationCritic(n_agents, obs_dim, cfg.hidden_dim)
        else:
            self.critic = StateCritic(n_agents, state_dim, cfg.hidden_dim)
        self.critic.to(self.device)
        self.target_critic = copy.deepcopy(self.critic)
        self.agent_params, self.critic_params = list(self.agent.parameters()), list(self.critic.parameters())
        self.agent_optimiser = torch.optim.Adam(self.agent_params, lr=cfg.lr)
        self.critic_optimiser = torch.optim.Adam(self.critic_params, lr=cfg.lr)
        self.reward_stats = RunningMeanStd(device=self.device)
        self.updates = 0
        self.last_target_update = 0

    def epsilon(self, t_env: int) -> float:
        """No epsilon exploration: the policy samples its own actions."""
        return 0.0

    # ----- acting ----------------------------------------------------------------------------------
    def start_acting(self, n_envs: int) -> Acting:
        return Acting.start(self.agent.initial_hidden(n_envs * self.n_agents, self.device), n_envs, self.n_agents)

    def reset_acting(self, acting: Acting, env_ids: np.ndarray | list[int]) -> None:
        acting.reset(env_ids, self.n_agents)

    @torch.no_grad()
    def act(self, acting: Acting, inputs: dict[str, np.ndarray], avail: np.ndarray, t_env: int, test_mode: bool,
            rng: np.random.Generator) -> np.ndarray:
        """inputs["obs"] [n_envs, n_agents, obs_dim], avail [n_envs, n_agents, n_actions] -> actions
        [n_envs, n_agents], sampled from the policy (in test mode with `test_greedy`: the most probable)."""
        obs = inputs["obs"]
        n_envs = obs.shape[0]
        obs_t = torch.as_tensor(obs, device=self.device)
        last = torch.as_tensor(acting.last_actions, device=self.device) if self.cfg.obs_last_action else None
        x = self.inputs(obs_t, last).reshape(n_envs * self.n_agents, self.inputs.dim)
        logits, acting.hidden = self.precision.run(self.agent.step, x, acting.hidden)
        ok = torch.as_tensor(avail, device=self.device).reshape(n_envs * self.n_agents, self.n_actions) > 0
        probs = masked_policy(logits, ok).reshape(n_envs, self.n_agents, self.n_actions).cpu().numpy()
        if test_mode and self.cfg.test_greedy:
            actions = np.where(avail > 0, probs, -1.0).argmax(-1)
        else:
            actions = sample_actions(probs.astype(np.float64), rng)
        acting.last_actions = actions
        return actions

    # ----- training --------------------------------------------------------------------------------
    def policy(self, batch: EpisodeBatch) -> torch.Tensor:
        """pi(. | history) at every step t = 0..T-1 of every episode: [B, T, n_agents, n_actions]."""
        b, t1 = batch.obs.shape[:2]
        lengths = self.inputs.episode_lengths(batch) if self.cfg.skip_padding else None
        logits = self.precision.run(self.agent, self.inputs.episodes(batch), lengths=lengths)  # [B*n, T+1, A]
        logits = logits.view(b, self.n_agents, t1, self.n_actions).permute(0, 2, 1, 3)[:, :-1]
        return masked_policy(logits, batch.avail[:, :-1])

    def values(self, critic: nn.Module, batch: EpisodeBatch) -> torch.Tensor:
        """V [B, T+1, n_agents] at every step; with `skip_padding`, at the steps of each episode only
        (0 after its final observation)."""
        if not self.cfg.skip_padding:
            return self.precision.run(critic, batch.obs, batch.state)
        return self.precision.on_rows(critic, episode_steps(batch.filled), batch.obs, batch.state)

    def critic_targets(self, batch: EpisodeBatch, rewards: torch.Tensor) -> torch.Tensor:
        """n-step targets [B, T, n_agents] from the target critic (fixed during an update: computed once,
        where EPyMARL recomputes the same values at every epoch)."""
        with torch.no_grad():
            values = self.values(self.target_critic, batch)  # [B, T+1, n]
            return nstep_returns(rewards, values, batch.filled, batch.terminated, self.cfg.gamma, self.cfg.q_nstep)

    def train(self, batch: EpisodeBatch, episode: int) -> dict[str, float]:
        """One PPO update (`epochs` critic and actor steps) on a batch of episodes; returns its statistics.
        `episode` (episodes collected so far) is unused: target updates count updates, as EPyMARL."""
        cfg = self.cfg
        rewards = batch.reward
        if cfg.standardise_rewards:
            self.reward_stats.update(rewards)
            rewards = self.reward_stats.normalise(rewards)
        mask = batch.filled.unsqueeze(-1).expand(-1, -1, self.n_agents)  # [B, T, n]
        real = mask > 0
        n_real = mask.sum()
        actions = batch.actions.unsqueeze(-1)

        with torch.no_grad():
            old_pi = self.policy(batch).masked_fill(~real.unsqueeze(-1), 1.0)
            old_log_pi = torch.log(old_pi.gather(-1, actions).squeeze(-1) + LOG_EPS)

        targets = self.critic_targets(batch, rewards)
        for _ in range(cfg.epochs):
            # critic: one step towards the n-step targets; the TD errors before it are the advantages
            values = self.values(self.critic, batch)[:, :-1]
            td_error = (targets - values) * mask
            critic_loss = td_error.square().sum() / n_real
            critic_grad_norm = gradient_step(self.critic_optimiser, critic_loss, self.critic_params, cfg.grad_norm_clip)
            advantages = td_error.detach()

            # actor: clipped surrogate plus entropy, over the real steps
            pi = self.policy(batch).masked_fill(~real.unsqueeze(-1), 1.0)
            log_pi = torch.log(pi.gather(-1, actions).squeeze(-1) + LOG_EPS)
            surrogate = clipped_surrogate(log_pi, old_log_pi, advantages, cfg.eps_clip)
            entropy = -(pi * torch.log(pi + LOG_EPS)).sum(-1)
            pg_loss = -((surrogate + cfg.entropy_coef * entropy) * mask).sum() / n_real
            agent_grad_norm = gradient_step(self.agent_optimiser, pg_loss, self.agent_params, cfg.grad_norm_clip)

        self.updates += 1
        x = cfg.target_update_interval_or_tau
        if x > 1:
            if self.updates - self.last_target_update >= x:
                self.target_critic.load_state_dict(self.critic.state_dict())
                self.last_target_update = self.updates
        else:
            with torch.no_grad():
                for target, live in zip(self.target_critic.parameters(), self.critic_params):
                    target.mul_(1.0 - x).add_(live, alpha=x)

        with torch.no_grad():
            return {
                "critic_loss": critic_loss.item(),
                "critic_grad_norm": critic_grad_norm,
                "td_error_abs": (td_error.abs().sum() / n_real).item(),
                "value_mean": ((values * mask).sum() / n_real).item(),
                "target_mean": ((targets * mask).sum() / n_real).item(),
                "advantage_mean": (advantages.sum() / n_real).item(),
                "pg_loss": pg_loss.item(),
                "agent_grad_norm": agent_grad_norm,
                "entropy": ((entropy * mask).sum() / n_real).item(),
                "pi_max": ((pi.max(-1).values * mask).sum() / n_real).item(),
            }

    # ----- checkpoints -----------------------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        return {
            "agent": self.agent.state_dict(),
            "critic": self.critic.state_dict(),
            "target_critic": self.target_critic.state_dict(),
            "agent_optimiser": self.agent_optimiser.state_dict(),
            "critic_optimiser": self.critic_optimiser.state_dict(),
            "reward_stats": self.reward_stats.state_dict(),
            "updates": self.updates,
            "last_target_update": self.last_target_update,
        }

    def load_state_dict(self, state: dict[str, Any], agent_only: bool = False) -> None:
        """Restore everything, or with `agent_only` just the acting network (evaluation)."""
        self.agent.load_state_dict(state["agent"])
        if agent_only:
            return
        self.critic.load_state_dict(state["critic"])
        self.target_critic.load_state_dict(state["target_critic"])
        self.agent_optimiser.load_state_dict(state["agent_optimiser"])
        self.critic_optimiser.load_state_dict(state["critic_optimiser"])
        self.reward_stats.load_state_dict(state["reward_stats"])
        self.updates = int(state["updates"])
        self.last_target_update = int(state["last_target_update"])
