"""`AgentInputs`: what a shared (parameter-sharing) agent network sees, as EPyMARL's BasicMAC builds it:
the agent's observation, then optionally its previous action (one-hot, zeros at an episode start) and
its one-hot id; and `Acting`, what it carries from one step to the next while acting.

One object serves acting (one step for all agents of all envs) and training (whole episodes, with the
previous actions taken from the batch).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch.nn import functional as F

from smaclite_dsr.learners.batch import EpisodeBatch
from smaclite_dsr.learners.padding import sequence_lengths


@dataclass
class Acting:
    """Per-env acting state: the agents' hidden states and previous actions."""

    hidden: torch.Tensor
    """[n_envs * n_agents, hidden]."""
    last_actions: np.ndarray
    """[n_envs, n_agents] int, -1 at an episode start."""

    @classmethod
    def start(cls, hidden: torch.Tensor, n_envs: int, n_agents: int) -> "Acting":
        return cls(hidden, np.full((n_envs, n_agents), -1, dtype=np.int64))

    def reset(self, env_ids: np.ndarray | list[int], n_agents: int) -> None:
        """New episodes start in these envs: zero their hidden states and previous actions."""
        ids = np.asarray(env_ids, dtype=np.int64)
        if ids.size == 0:
            return
        rows = (ids[:, None] * n_agents + np.arange(n_agents)).reshape(-1)
        self.hidden[torch.as_tensor(rows, device=self.hidden.device)] = 0.0
        self.last_actions[ids] = -1


class AgentInputs:
    def __init__(self, n_agents: int, obs_dim: int, n_actions: int, agent_id: bool, last_action: bool,
                 device: torch.device | str = "cpu"):
        self.n_agents, self.n_actions = n_agents, n_actions
        self.agent_id, self.last_action = agent_id, last_action
        self.dim = obs_dim + (n_agents if agent_id else 0) + (n_actions if last_action else 0)
        self._ids = torch.eye(n_agents, device=device)

    def __call__(self, obs: torch.Tensor, last_actions: torch.Tensor | None = None) -> torch.Tensor:
        """obs [..., n_agents, obs_dim] (+ previous actions [..., n_agents], long, -1 for none)
        -> [..., n_agents, dim]."""
        parts = [obs]
        if self.last_action:
            if last_actions is None:
                raise ValueError("these agent inputs include the previous action: pass last_actions")
            parts.append(F.one_hot(last_actions.clamp_min(0), self.n_actions).to(obs.dtype)
                         * (last_actions >= 0).unsqueeze(-1).to(obs.dtype))
        if self.agent_id:
            parts.append(self._ids.to(obs.dtype).expand(*obs.shape[:-1], self.n_agents))
        return torch.cat(parts, dim=-1) if len(parts) > 1 else obs

    def episodes(self, batch: EpisodeBatch) -> torch.Tensor:
        """The inputs of every step of every episode, as sequences: [B * n_agents, T+1, dim]."""
        b, t1 = batch.obs.shape[:2]
        last = None
        if self.last_action:
            last = torch.full((b, t1, self.n_agents), -1, dtype=torch.long, device=batch.obs.device)
            last[:, 1:] = batch.actions
        inputs = self(batch.obs, last)  # [B, T+1, n, dim]
        return inputs.permute(0, 2, 1, 3).reshape(b * self.n_agents, t1, self.dim)

    def episode_lengths(self, batch: EpisodeBatch) -> torch.Tensor:
        """The steps of each row of `episodes(batch)`: [B * n_agents], each episode's length + 1."""
        return sequence_lengths(batch.filled).repeat_interleave(self.n_agents)
