"""IM-Qatten: entity-attention agents, an attention mixer and an inverse-model auxiliary loss (the
learner of CAMA's `cama_qmix_atten` config, as the DSR paper ran it on SMAC-DT; section 4.6, table C.2).

Read top to bottom (the hyperparameters are `configs.ImQattenConfig`): acting, then one training step
on a batch of whole episodes:

    Q_i(t), f_i(t)  the entity-attention GRU agent over the episode (entities, observability mask,
                    previous action); with `cama_ranking`, each head of each agent keeps only its top
                    k = ceil(rank_alpha x entities present) entities at every step (CAMA's ranking)
    Q_tot(t)        mixer(Q_i(t, a_i(t)), entities(t)): attention QMIX (default) or Qatten
    y(t)            r(t) + gamma (1 - terminated(t)) Q'_tot(t+1), double Q as in the Q-learning family
    L_TD            masked mean of (Q_tot - y)^2
    L_IM            cross-entropy of the inverse model g([f_i(t); f_i(t+1)]) against a_i(t), over real
                    transitions of present agents
    loss            L_TD + inverse_model_weight x L_IM

With `skip_padding` (the default) an update drops the entity slots no episode of the batch fills
and runs the GRU on real steps only (`padding`, `nets.packed_gru`): the same loss and gradients, less work.
The learner knows nothing of sight ranges: the observability mask in the batch already encodes the
range each episode ran under.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from smaclite_dsr.learners.action_selection import LinearSchedule, epsilon_greedy
from smaclite_dsr.learners.batch import EpisodeBatch
from smaclite_dsr.learners.configs import ImQattenConfig
from smaclite_dsr.learners.double_q import bootstrap_values
from smaclite_dsr.learners.optim import gradient_step, make_optimiser
from smaclite_dsr.learners.padding import drop_absent_slots, episode_steps
from smaclite_dsr.learners.precision import Precision
from smaclite_dsr.learners.running_stats import RunningMeanStd
from smaclite_dsr.nets import mixers
from smaclite_dsr.nets.entity_agent import EntityAttentionAgent, InverseModel
from smaclite_dsr.nets.entity_attention import cama_top_k
from smaclite_dsr.nets.mixers import MixerDims


@dataclass
class EntityActing:
    hidden: torch.Tensor
    """[n_envs, n_agents, hidden]."""
    last_actions: np.ndarray
    """[n_envs, n_agents] int, -1 at an episode start."""


class ImQattenLearner:
    STEP_FIELDS = ("entities", "obs_mask", "entity_mask")
    """What the loop records at every step (besides available actions) and passes to `act`."""

    @property
    def training_iters(self) -> int:
        return self.cfg.training_iters

    @classmethod
    def from_env_info(cls, cfg: ImQattenConfig, info: dict, device: str | torch.device = "cpu",
                      precision: str = "float32") -> "ImQattenLearner":
        if "entity_shape" not in info:
            raise ValueError("IM-Qatten needs the entity view of a combat map (combat or dynamic-team scenarios)")
        return cls(cfg, info["n_agents"], info["n_entities"], info["entity_shape"], info["n_actions"], device,
                   precision)

    def __init__(self, cfg: ImQattenConfig, n_agents: int, n_entities: int, entity_dim: int, n_actions: int,
                 device: str | torch.device = "cpu", precision: str = "float32"):
        self.cfg = cfg
        self.n_agents, self.n_entities, self.entity_dim, self.n_actions = n_agents, n_entities, entity_dim, n_actions
        self.device = torch.device(device)
        self.precision = Precision(precision, self.device)
        self.agent = EntityAttentionAgent(entity_dim, n_agents, n_actions, cfg.attn_embed_dim, cfg.attn_n_heads,
                                          cfg.hidden_dim).to(self.device)
        self.mixer: nn.Module = mixers.build(cfg.mixer, MixerDims(n_agents, n_entities=n_entities,
                                                                  entity_dim=entity_dim), cfg).to(self.device)
        self.inverse_model = InverseModel(cfg.attn_embed_dim, n_actions, cfg.inverse_model_hidden).to(self.device)
        self.target_agent = copy.deepcopy(self.agent)
        self.target_mixer = copy.deepcopy(self.mixer)
        self.params = (list(self.agent.parameters()) + list(self.mixer.parameters())
                       + list(self.inverse_model.parameters()))
        self.optimiser = make_optimiser(self.params, cfg.optimizer, cfg.lr, cfg.optim_alpha, cfg.optim_eps)
        self.epsilon = LinearSchedule(cfg.epsilon_start, cfg.epsilon_finish, cfg.epsilon_anneal_time)
        self.reward_stats = RunningMeanStd(device=self.device)
        self.last_target_update_episode = 0

    def _top_k(self, entity_mask: torch.Tensor) -> torch.Tensor | None:
        return cama_top_k(entity_mask, self.cfg.rank_alpha) if self.cfg.cama_ranking else None

    def _one_hot_last(self, last: torch.Tensor) -> torch.Tensor:
        return F.one_hot(last.clamp_min(0), self.n_actions).float() * (last >= 0).unsqueeze(-1).float()

    # ----- acting ----------------------------------------------------------------------------------
    def start_acting(self, n_envs: int) -> EntityActing:
        return EntityActing(self.agent.initial_hidden(n_envs, self.device),
                            np.full((n_envs, self.n_agents), -1, dtype=np.int64))

    def reset_acting(self, acting: EntityActing, env_ids) -> None:
        ids = np.asarray(env_ids, dtype=np.int64)
        if ids.size:
            acting.hidden[torch.as_tensor(ids, device=self.device)] = 0.0
            acting.last_actions[ids] = -1

    @torch.no_grad()
    def act(self, acting: EntityActing, inputs: dict[str, np.ndarray], avail: np.ndarray, t_env: int,
            test_mode: bool, rng: np.random.Generator) -> np.ndarray:
        """inputs: entities [E, n_ent, d], obs_mask [E, A, n_ent], entity_mask [E, n_ent] -> actions [E, A]."""
        ent = torch.as_tensor(inputs["entities"], device=self.device)
        obs_mask = torch.as_tensor(inputs["obs_mask"], device=self.device)
        emask = torch.as_tensor(inputs["entity_mask"], device=self.device)
        last = self._one_hot_last(torch.as_tensor(acting.last_actions, device=self.device))
        q, acting.hidden, _ = self.precision.run(self.agent.step, ent, last, obs_mask, acting.hidden,
                                                 emask[:, :self.n_agents], self._top_k(emask))
        epsilon = self.cfg.evaluation_epsilon if test_mode else self.epsilon(t_env)
        actions = epsilon_greedy(q.cpu().numpy(), avail, epsilon, rng)
        acting.last_actions = actions
        return actions

    # ----- training --------------------------------------------------------------------------------
    def _unroll(self, agent: EntityAttentionAgent, batch: EpisodeBatch) -> tuple[torch.Tensor, torch.Tensor]:
        """Q [B, T+1, A, n_actions] and attention features f [B, T+1, A, embed] over whole episodes
        (A: the batch's agent slots)."""
        b, t1 = batch.entities.shape[:2]
        n = batch.actions.shape[2]
        last = torch.full((b, t1, n), -1, dtype=torch.long, device=self.device)
        last[:, 1:] = batch.actions
        valid = episode_steps(batch.filled)
        return self.precision.run(agent, batch.entities, self._one_hot_last(last), batch.obs_mask,
                                  batch.entity_mask[:, :n], valid, self._top_k(batch.entity_mask),
                                  packed=self.cfg.skip_padding)

    def _mix(self, mixer: nn.Module, qs: torch.Tensor, entities: torch.Tensor, emask: torch.Tensor,
             filled: torch.Tensor) -> torch.Tensor:
        """qs [B, T, A], entities [B, T, n_ent, d], emask [B, n_ent] -> Q_tot [B, T], on real transitions only."""
        per_step = emask.unsqueeze(1).expand(-1, qs.shape[1], -1)
        return self.precision.on_rows(mixer, filled, qs, entities, per_step)

    def td_targets(self, batch: EpisodeBatch, q: torch.Tensor, rewards: torch.Tensor) -> torch.Tensor:
        """y(t) [B, T] from the live Q-values [B, T+1, A, n_actions] (double Q) and the target networks."""
        with torch.no_grad():
            target_q, _ = self._unroll(self.target_agent, batch)
            target_max = bootstrap_values(q[:, 1:], target_q[:, 1:], batch.avail[:, 1:], self.cfg.double_q)
            target_tot = self._mix(self.target_mixer, target_max, batch.entities[:, 1:], batch.entity_mask,
                                   batch.filled)
            return rewards + self.cfg.gamma * (1.0 - batch.terminated) * target_tot

    def train(self, batch: EpisodeBatch, episode: int) -> dict[str, float]:
        n = self.n_agents
        if self.cfg.skip_padding and self.cfg.mixer == "attention_qmix":
            batch, n = drop_absent_slots(batch, self.n_agents)
        rewards = batch.reward
        if self.cfg.standardise_rewards:
            self.reward_stats.update(rewards)
            rewards = self.reward_stats.normalise(rewards)
        q, f = self._unroll(self.agent, batch)
        chosen = q[:, :-1].gather(-1, batch.actions.unsqueeze(-1)).squeeze(-1)  # [B, T, A]
        q_tot = self._mix(self.mixer, chosen, batch.entities[:, :-1], batch.entity_mask, batch.filled)
        targets = self.td_targets(batch, q, rewards)
        mask = batch.filled
        td_error = (q_tot - targets) * mask
        td_loss = td_error.square().sum() / mask.sum()

        if self.precision.enabled:  # on real transitions, their count bucketed (`nets.row_buckets`)
            logits = self.precision.on_rows(self.inverse_model, mask, f[:, :-1], f[:, 1:])
        else:
            logits = self.inverse_model(f[:, :-1], f[:, 1:])  # [B, T, A, n_actions]
        present = (batch.entity_mask[:, :n] < 0.5).float()
        im_mask = mask.unsqueeze(-1) * present.unsqueeze(1)
        ce = F.cross_entropy(logits.reshape(-1, self.n_actions), batch.actions.reshape(-1), reduction="none")
        im_loss = (ce * im_mask.reshape(-1)).sum() / im_mask.sum().clamp_min(1.0)
        loss = td_loss + self.cfg.inverse_model_weight * im_loss

        grad_norm = gradient_step(self.optimiser, loss, self.params, self.cfg.grad_norm_clip)
        if episode - self.last_target_update_episode >= self.cfg.target_update_interval:
            self.update_targets()
            self.last_target_update_episode = episode
        n = mask.sum()
        return {"loss": loss.item(), "td_loss": td_loss.item(), "im_loss": im_loss.item(),
                "td_error_abs": (td_error.abs().sum() / n).item(), "grad_norm": float(grad_norm),
                "q_taken_mean": ((q_tot * mask).sum() / n).item()}

    def update_targets(self) -> None:
        self.target_agent.load_state_dict(self.agent.state_dict())
        self.target_mixer.load_state_dict(self.mixer.state_dict())

    # ----- checkpoints -----------------------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        return {"agent": self.agent.state_dict(), "mixer": self.mixer.state_dict(),
                "inverse_model": self.inverse_model.state_dict(), "target_agent": self.target_agent.state_dict(),
                "target_mixer": self.target_mixer.state_dict(), "optimiser": self.optimiser.state_dict(),
                "reward_stats": self.reward_stats.state_dict(),
                "last_target_update_episode": self.last_target_update_episode}

    def load_state_dict(self, state: dict[str, Any], agent_only: bool = False) -> None:
        self.agent.load_state_dict(state["agent"])
        if agent_only:
            return
        self.mixer.load_state_dict(state["mixer"])
        self.inverse_model.load_state_dict(state["inverse_model"])
        self.target_agent.load_state_dict(state["target_agent"])
        self.target_mixer.load_state_dict(state["target_mixer"])
        self.optimiser.load_state_dict(state["optimiser"])
        self.reward_stats.load_state_dict(state["reward_stats"])
        self.last_target_update_episode = int(state["last_target_update_episode"])
