"""The Q-learning family, as EPyMARL's `q_learner`: IQL (no mixer), VDN (sum) and QMIX (hypernetwork mixer).

Read top to bottom (the hyperparameters are `configs.QLearningConfig`): how agent inputs are built,
acting (epsilon-greedy, one network call for all agents of all envs), then one training step on a batch
of whole episodes:

    Q_i(t)      shared agent network over each agent's episode (obs + one-hot agent id [+ last action])
    chosen      Q_i(t, a_i(t)) for t = 0..T-1, mixed into Q_tot(t) with the state s(t)
    target      double Q: a* = argmax over available actions of the live Q_i(t+1),
                Q'_tot(t+1) = target mixer of target-network Q'_i(t+1, a*) with s(t+1)
    y(t)        r(t) + gamma * (1 - terminated(t)) * Q'_tot(t+1)        (r standardised if asked)
    loss        sum over real transitions of (Q_tot(t) - y(t))^2 / their number

`terminated` is 1 only at true terminals, so a timeout bootstraps. With `skip_padding` (the default)
the agent network runs on real steps only (`nets.packed_gru`) and the mixers only on real
transitions (`padding`): the same loss and gradients, less work on the zero-padded ends of short
episodes. Target networks are hard copies, refreshed every `target_update_interval` episodes. The
learner knows nothing of environments or of sight ranges: a batch is just observations, states,
masks, actions and rewards.
"""
from __future__ import annotations

import copy
from typing import Any

import numpy as np
import torch
from torch import nn

from smaclite_dsr.learners.action_selection import LinearSchedule, epsilon_greedy
from smaclite_dsr.learners.agent_inputs import Acting, AgentInputs
from smaclite_dsr.learners.batch import EpisodeBatch
from smaclite_dsr.learners.configs import QLearningConfig
from smaclite_dsr.learners.double_q import bootstrap_values
from smaclite_dsr.learners.optim import gradient_step, make_optimiser
from smaclite_dsr.learners.precision import Precision
from smaclite_dsr.learners.running_stats import RunningMeanStd
from smaclite_dsr.nets import mixers
from smaclite_dsr.nets.agents import AGENTS
from smaclite_dsr.nets.mixers import MixerDims


class QLearner:
    STEP_FIELDS = ("obs", "state")
    """What the loop records at every step (besides available actions); `act` gets these by name."""
    training_iters = 1
    """Gradient steps per collection of `parallel_envs` episodes (EPyMARL: one per episode, 1 env)."""

    @classmethod
    def from_env_info(cls, cfg: QLearningConfig, info: dict, device: str | torch.device = "cpu",
                      precision: str = "float32") -> "QLearner":
        return cls(cfg, info["n_agents"], info["obs_shape"], info["state_shape"], info["n_actions"], device, precision)

    def __init__(self, cfg: QLearningConfig, n_agents: int, obs_dim: int, state_dim: int, n_actions: int,
                 device: str | torch.device = "cpu", precision: str = "float32"):
        self.cfg = cfg
        self.n_agents, self.obs_dim, self.state_dim, self.n_actions = n_agents, obs_dim, state_dim, n_actions
        self.device = torch.device(device)
        self.precision = Precision(precision, self.device)
        self.inputs = AgentInputs(n_agents, obs_dim, n_actions, cfg.obs_agent_id, cfg.obs_last_action, self.device)
        self.agent = AGENTS[cfg.agent](self.inputs.dim, cfg.hidden_dim, n_actions).to(self.device)
        self.mixer: nn.Module | None = (None if cfg.mixer is None else
                                        mixers.build(cfg.mixer, MixerDims(n_agents, state_dim), cfg).to(self.device))
        self.target_agent = copy.deepcopy(self.agent)
        self.target_mixer = copy.deepcopy(self.mixer)
        self.params = list(self.agent.parameters()) + (list(self.mixer.parameters()) if self.mixer else [])
        self.optimiser = make_optimiser(self.params, cfg.optimizer, cfg.lr, cfg.optim_alpha, cfg.optim_eps)
        self.epsilon = LinearSchedule(cfg.epsilon_start, cfg.epsilon_finish, cfg.epsilon_anneal_time)
        self.reward_stats = RunningMeanStd(device=self.device)
        self.last_target_update_episode = 0

    # ----- acting ----------------------------------------------------------------------------------
    def start_acting(self, n_envs: int) -> Acting:
        return Acting.start(self.agent.initial_hidden(n_envs * self.n_agents, self.device), n_envs, self.n_agents)

    def reset_acting(self, acting: Acting, env_ids: np.ndarray | list[int]) -> None:
        acting.reset(env_ids, self.n_agents)

    @torch.no_grad()
    def act(self, acting: Acting, inputs: dict[str, np.ndarray], avail: np.ndarray, t_env: int, test_mode: bool,
            rng: np.random.Generator) -> np.ndarray:
        """inputs["obs"] [n_envs, n_agents, obs_dim], avail [n_envs, n_agents, n_actions]
        -> actions [n_envs, n_agents]."""
        obs = inputs["obs"]
        n_envs = obs.shape[0]
        obs_t = torch.as_tensor(obs, device=self.device)
        last = torch.as_tensor(acting.last_actions, device=self.device) if self.cfg.obs_last_action else None
        inputs = self.inputs(obs_t, last).reshape(n_envs * self.n_agents, self.inputs.dim)
        q, acting.hidden = self.precision.run(self.agent.step, inputs, acting.hidden)
        q = q.reshape(n_envs, self.n_agents, self.n_actions).cpu().numpy()
        epsilon = self.cfg.evaluation_epsilon if test_mode else self.epsilon(t_env)
        actions = epsilon_greedy(q, avail, epsilon, rng)
        acting.last_actions = actions
        return actions

    # ----- training --------------------------------------------------------------------------------
    def _episode_qs(self, batch: EpisodeBatch) -> tuple[torch.Tensor, torch.Tensor]:
        """Q-values [B, T+1, n_agents, n_actions] of every step of every episode, of the live network
        and of the target network (no gradient), each in one call on inputs built once."""
        b, t1 = batch.obs.shape[:2]
        inputs = self.inputs.episodes(batch)
        lengths = self.inputs.episode_lengths(batch) if self.cfg.skip_padding else None
        q = self.precision.run(self.agent, inputs, lengths=lengths)
        with torch.no_grad():
            target_q = self.precision.run(self.target_agent, inputs, lengths=lengths)
        return tuple(x.view(b, self.n_agents, t1, self.n_actions).permute(0, 2, 1, 3) for x in (q, target_q))

    def _mix(self, mixer: nn.Module, qs: torch.Tensor, states: torch.Tensor, filled: torch.Tensor) -> torch.Tensor:
        """Q_tot [B, T, 1] of qs [B, T, n] and states [B, T, s]; with `skip_padding`, on real
        transitions only (0 elsewhere)."""
        if not self.cfg.skip_padding:
            return self.precision.run(mixer, qs, states)
        return self.precision.on_rows(lambda q, s: mixer(q.unsqueeze(0), s.unsqueeze(0)).squeeze(0), filled, qs, states)

    def td_targets(self, batch: EpisodeBatch, q: torch.Tensor, target_q: torch.Tensor,
                   rewards: torch.Tensor) -> torch.Tensor:
        """y(t) for t = 0..T-1: [B, T, 1] with a mixer, [B, T, n_agents] for IQL, from the live
        and target networks' Q-values [B, T+1, n, A]."""
        with torch.no_grad():
            target_q = target_q[:, 1:]
            target_max = bootstrap_values(q[:, 1:], target_q, batch.avail[:, 1:], self.cfg.double_q)
            if self.target_mixer is not None:
                target_max = self._mix(self.target_mixer, target_max, batch.state[:, 1:], batch.filled)  # [B, T, 1]
            # [B, T, 1] rewards and terminals; for IQL they broadcast over the agents
            r, term = rewards.unsqueeze(-1), batch.terminated.unsqueeze(-1)
            return r + self.cfg.gamma * (1.0 - term) * target_max

    def train(self, batch: EpisodeBatch, episode: int) -> dict[str, float]:
        """One gradient step on a batch of episodes; `episode` counts the episodes collected so far
        (for the target update). Returns the step's statistics."""
        rewards = batch.reward
        if self.cfg.standardise_rewards:
            # EPyMARL standardises the whole [B, T] reward tensor, padding included
            self.reward_stats.update(rewards)
            rewards = self.reward_stats.normalise(rewards)

        q, target_q = self._episode_qs(batch)  # [B, T+1, n, A]
        chosen = q[:, :-1].gather(-1, batch.actions.unsqueeze(-1)).squeeze(-1)  # [B, T, n]
        if self.mixer is not None:
            chosen = self._mix(self.mixer, chosen, batch.state[:, :-1], batch.filled)  # [B, T, 1]
        targets = self.td_targets(batch, q, target_q, rewards)

        mask = batch.filled.unsqueeze(-1).expand_as(chosen)
        td_error = (chosen - targets) * mask
        loss = td_error.square().sum() / mask.sum()

        grad_norm = gradient_step(self.optimiser, loss, self.params, self.cfg.grad_norm_clip)

        if episode - self.last_target_update_episode >= self.cfg.target_update_interval:
            self.update_targets()
            self.last_target_update_episode = episode

        n = mask.sum()
        return {
            "loss": loss.item(),
            "td_error_abs": (td_error.abs().sum() / n).item(),
            "grad_norm": float(grad_norm),
            "q_taken_mean": ((chosen * mask).sum() / n).item(),
            "target_mean": ((targets * mask).sum() / n).item(),
        }

    def update_targets(self) -> None:
        self.target_agent.load_state_dict(self.agent.state_dict())
        if self.mixer is not None:
            self.target_mixer.load_state_dict(self.mixer.state_dict())

    # ----- checkpoints -----------------------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        return {
            "agent": self.agent.state_dict(),
            "mixer": self.mixer.state_dict() if self.mixer is not None else None,
            "target_agent": self.target_agent.state_dict(),
            "target_mixer": self.target_mixer.state_dict() if self.mixer is not None else None,
            "optimiser": self.optimiser.state_dict(),
            "reward_stats": self.reward_stats.state_dict(),
            "last_target_update_episode": self.last_target_update_episode,
        }

    def load_state_dict(self, state: dict[str, Any], agent_only: bool = False) -> None:
        """Restore everything, or with `agent_only` just the acting network (evaluation)."""
        self.agent.load_state_dict(state["agent"])
        if agent_only:
            return
        if self.mixer is not None:
            self.mixer.load_state_dict(state["mixer"])
            self.target_mixer.load_state_dict(state["target_mixer"])
        self.target_agent.load_state_dict(state["target_agent"])
        self.optimiser.load_state_dict(state["optimiser"])
        self.reward_stats.load_state_dict(state["reward_stats"])
        self.last_target_update_episode = int(state["last_target_update_episode"])
