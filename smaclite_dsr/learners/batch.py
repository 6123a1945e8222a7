"""`EpisodeBatch`: what value-based learners train on, a batch of whole episodes as tensors.

T is the longest episode of the batch; shorter ones are zero-padded and `filled` marks their real
transitions. Step t holds obs/state/avail seen before action t; index T holds the final ones.
`terminated` is 1 only for a true terminal transition: a timeout (truncation) stays 0, so targets
bootstrap through it.
"""
from __future__ import annotations

from dataclasses import dataclass

import torch


@dataclass
class EpisodeBatch:
    obs: torch.Tensor
    """[B, T+1, n_agents, obs_dim] float."""
    state: torch.Tensor
    """[B, T+1, state_dim] float."""
    avail: torch.Tensor
    """[B, T+1, n_agents, n_actions] bool: available actions."""
    actions: torch.Tensor
    """[B, T, n_agents] long."""
    reward: torch.Tensor
    """[B, T] float: the team reward of each transition."""
    terminated: torch.Tensor
    """[B, T] float: 1 where the transition ends the episode in a true terminal state."""
    filled: torch.Tensor
    """[B, T] float: 1 for real transitions, 0 for padding."""

    @property
    def batch_size(self) -> int:
        return self.actions.shape[0]

    @property
    def max_t(self) -> int:
        return self.actions.shape[1]
