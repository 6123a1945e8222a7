"""No work on padding: the parts of a training batch that are zeros by construction, and how the
learners skip them without changing what they compute.

Two kinds of padding make most of a batch on combat maps:
- time: a batch is cut to its longest episode, so shorter ones are zero-padded (`episode_steps` and
  `sequence_lengths`, with which the agent networks run on real steps only, and `on_rows`, to run the
  mixers and critics on real steps only);
- entities: on dynamic-team maps each episode fills only some of the slots, at random positions
  (REFIL's random tags), and the network is sized for the largest team (`drop_absent_slots` gathers
  the present slots of every episode to the front and cuts the slot axes to the batch's largest team).

Both are exact: a padded step or an absent slot only ever meets a mask (-inf attention logits, a zero
mixing weight, a zero loss weight), so removing it changes the result by float reassociation at most.
Tests compare each learner's update with and without (`skip_padding: false` runs the plain one).
"""
from __future__ import annotations

import dataclasses
from typing import Callable

import torch

from smaclite_dsr.learners.batch import EpisodeBatch
from smaclite_dsr.nets.row_buckets import bucket, pad_rows


def episode_steps(filled: torch.Tensor) -> torch.Tensor:
    """[B, T] real-transition mask -> [B, T+1] mask of each episode's steps 0..length (the step axis
    holds one more step than the transitions: the final observation)."""
    return torch.cat([torch.ones_like(filled[:, :1]), filled], dim=1)


def sequence_lengths(filled: torch.Tensor) -> torch.Tensor:
    """[B, T] real-transition mask -> [B] steps of each episode's step axis (T+1 long): length + 1."""
    return filled.sum(dim=1).to(torch.long) + 1


def on_rows(fn: Callable[..., torch.Tensor], rows: torch.Tensor, *tensors: torch.Tensor,
            bucketed: bool = False) -> torch.Tensor:
    """fn applied to the rows of `tensors` (each [B, T, ...]) where `rows` [B, T] is true; zeros elsewhere.
    `fn` maps [N, ...] inputs to an [N, ...] output, row by row. With `bucketed` (bfloat16 products) fn
    runs on zero rows appended up to a bucketed count too (`nets.row_buckets`), their outputs dropped."""
    b, t = rows.shape
    flat = rows.reshape(-1).bool()
    real = int(flat.sum())
    n = bucket(real) if bucketed else real
    out_rows = fn(*(pad_rows(x.reshape(b * t, *x.shape[2:])[flat], n) for x in tensors))[:real]
    out = out_rows.new_zeros(b * t, *out_rows.shape[1:])
    out[flat] = out_rows
    return out.view(b, t, *out_rows.shape[1:])


def present_slot_index(entity_mask: torch.Tensor, n_agents: int) -> tuple[torch.Tensor, int]:
    """entity_mask [B, n_ent] (1 = absent) -> (index [B, A' + E'] of entity slots, A'): each episode's
    present agent slots, then its present enemy slots, each in slot order and padded with its absent
    ones; A' and E' are the largest numbers present in the batch."""
    present = entity_mask < 0.5
    # a stable sort on "absent" moves the present slots to the front, keeping their order
    agent_order = torch.sort((~present[:, :n_agents]).to(torch.int8), dim=1, stable=True).indices
    enemy_order = torch.sort((~present[:, n_agents:]).to(torch.int8), dim=1, stable=True).indices + n_agents
    a = max(int(present[:, :n_agents].sum(dim=1).max()), 1)
    e = int(present[:, n_agents:].sum(dim=1).max())
    return torch.cat([agent_order[:, :a], enemy_order[:, :e]], dim=1), a


def _take(x: torch.Tensor, index: torch.Tensor, dim: int) -> torch.Tensor:
    """x gathered along `dim` with a per-episode index [B, k] (x's axis 0 is the episode)."""
    shape = [index.shape[0]] + [1] * (x.dim() - 1)
    shape[dim] = index.shape[1]
    expand = list(x.shape)
    expand[dim] = index.shape[1]
    return x.gather(dim, index.view(shape).expand(expand))


def drop_absent_slots(batch: EpisodeBatch, n_agents: int) -> tuple[EpisodeBatch, int]:
    """The batch with only the slots some episode of it fills (see `present_slot_index`), and its
    number of agent slots. Actions keep their meaning: an attack names its target by the entity's tag,
    a feature, not by its slot."""
    index, a = present_slot_index(batch.entity_mask, n_agents)
    agents = index[:, :a]
    obs_mask = _take(_take(batch.obs_mask, agents, 2), index, 3)
    return dataclasses.replace(
        batch, entities=_take(batch.entities, index, 2), obs_mask=obs_mask,
        entity_mask=_take(batch.entity_mask, index, 1), avail=_take(batch.avail, agents, 2),
        actions=_take(batch.actions, agents, 2)), a
