"""`EpisodeBatch`: what the learners train on, a batch of whole episodes as tensors.

T is the longest episode of the batch; shorter ones are zero-padded and `filled` marks their real
transitions. Step t holds what was seen before action t; index T holds the final values. A learner
uses the step fields it asked for (its `STEP_FIELDS`): observations and states, or entities and
masks. `terminated` is 1 only for a true terminal transition: a timeout (truncation) stays 0, so
targets bootstrap through it.
"""
from __future__ import annotations

from dataclasses import dataclass

import torch


@dataclass
class EpisodeBatch:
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
    obs: torch.Tensor | None = None
    """[B, T+1, n_agents, obs_dim] float."""
    state: torch.Tensor | None = None
    """[B, T+1, state_dim] float."""
    entities: torch.Tensor | None = None
    """[B, T+1, n_entities, entity_dim] float (entity view of combat maps)."""
    obs_mask: torch.Tensor | None = None
    """[B, T+1, n_agents, n_entities] int8: 1 = hidden from the agent."""
    entity_mask: torch.Tensor | None = None
    """[B, n_entities] int8: 1 = absent slot (constant over an episode)."""

    @property
    def batch_size(self) -> int:
        return self.actions.shape[0]

    @property
    def max_t(self) -> int:
        return self.actions.shape[1]
