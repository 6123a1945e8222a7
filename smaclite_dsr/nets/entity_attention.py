"""Multi-head attention over entities (REFIL's and CAMA's `EntityAttentionLayer`), with CAMA's
attention-weight ranking as an option.

Queries come from the first `n_queries` entities (the agents), keys and values from every entity;
logits of masked entities (hidden or absent; mask value 1) are -inf before the softmax, and a query
that sees nothing attends to nothing (its output is zero before the output projection's bias).

CAMA's ranking (`top_k`): per head, per query and per timestep, keep only the k entities with the
highest logits (the same order as the attention weights), k = ceil(alpha x entities present) given
per batch element, and renormalise over them. Masked entities sort last, so an agent that sees no
more than k entities keeps them all. The selection is not differentiated; the kept logits are. Ties
keep the lower entity index (a stable sort).
"""
from __future__ import annotations

import math

import torch
from torch import nn


def rank_keep_mask(logits: torch.Tensor, k: torch.Tensor) -> torch.Tensor:
    """Boolean [..., n_ent] mask of the top-k entries along the last axis; `k` broadcasts against
    `logits.shape[:-1]` (one k per batch element, say). -inf entries rank last."""
    with torch.no_grad():
        order = torch.sort(logits, dim=-1, descending=True, stable=True).indices
        rank = torch.argsort(order, dim=-1)
        return rank < k.unsqueeze(-1)


class EntityAttention(nn.Module):
    def __init__(self, in_dim: int, embed_dim: int = 128, n_heads: int = 4):
        super().__init__()
        if embed_dim % n_heads:
            raise ValueError(f"embed_dim {embed_dim} must be divisible by n_heads {n_heads}")
        self.embed_dim, self.n_heads = embed_dim, n_heads
        self.head_dim = embed_dim // n_heads
        self.query = nn.Linear(in_dim, embed_dim, bias=False)
        self.key_value = nn.Linear(in_dim, 2 * embed_dim, bias=False)
        self.out = nn.Linear(embed_dim, embed_dim)

    def logits(self, x: torch.Tensor, n_queries: int) -> tuple[torch.Tensor, torch.Tensor]:
        """x [B, n_ent, in] -> (logits [B, heads, n_queries, n_ent], values [B, heads, n_ent, head_dim])."""
        b, n, _ = x.shape
        q = self.query(x[:, :n_queries])  # queries only for the agents
        k, v = self.key_value(x).chunk(2, dim=-1)
        q = q.reshape(b, n_queries, self.n_heads, self.head_dim).transpose(1, 2)
        k = k.reshape(b, n, self.n_heads, self.head_dim).transpose(1, 2)
        v = v.reshape(b, n, self.n_heads, self.head_dim).transpose(1, 2)
        return q @ k.transpose(-1, -2) / math.sqrt(self.head_dim), v

    def forward(self, x: torch.Tensor, mask: torch.Tensor, n_queries: int,
                top_k: torch.Tensor | None = None, pool: torch.Tensor | None = None) -> torch.Tensor:
        """x [B, n_ent, in], mask [B, n_queries, n_ent] (1 = cannot attend), optional top_k [B]
        -> [B, n_queries, embed_dim]. With `pool` [B, n_queries] (weights summing to 1): the pooled
        output sum_i pool_i out_i [B, embed_dim], pooled before the output projection, which is
        linear, so one row per batch element is projected instead of n_queries."""
        logits, v = self.logits(x, n_queries)
        hidden = mask.bool().unsqueeze(1)
        logits = logits.masked_fill(hidden, float("-inf"))
        if top_k is not None:
            keep = rank_keep_mask(logits, top_k.view(-1, 1, 1))
            logits = logits.masked_fill(~keep, float("-inf"))
        weights = torch.softmax(logits, dim=-1).nan_to_num(0.0)  # a query seeing nothing attends to nothing
        out = (weights @ v).transpose(1, 2).reshape(x.shape[0], n_queries, self.embed_dim)
        if pool is not None:
            out = torch.einsum("bq,bqe->be", pool, out)
        return self.out(out)


def cama_top_k(entity_mask: torch.Tensor, alpha: float) -> torch.Tensor:
    """k = ceil(alpha x present entities) per batch element; entity_mask [B, n_ent], 1 = absent."""
    present = (entity_mask < 0.5).sum(dim=-1).to(torch.float32)
    return torch.ceil(alpha * present - 1e-6).to(torch.long)
