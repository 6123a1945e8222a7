"""Mixers over entities for dynamic teams.

`AttentionQMixer` is REFIL's and CAMA's "QMIX (Attention)" (`FlexQMixer`): four hypernetworks, each
Linear(entity -> hypernet_embed) + ReLU, entity attention with queries from the agent slots over all
present entities (no sight mask: the mixer is centralised), then Linear(-> mixing_embed_dim):
    W1 = per-agent rows [n_agents, embed]; b1, W_final = masked means over agents; V = mean of all.
With softmax mixing weights (CAMA's setting) W1 rows and W_final are softmaxed over the embedding, so
they are positive and Q_tot = ELU(sum_i Q_i W1_i + b1) . W_final + V is monotonic in every Q_i.

`QattenMixer` is Yang et al.'s Qatten (2020) on the entity scheme, our own adaptation (the reference
code has none): Q_tot = c(s) + sum_h w_h sum_i lambda_{i,h} Q_i with lambda_{.,h} = softmax over present
agents of (W_q^h e_s) . (W_k^h u_i) / sqrt(d), e_s the flattened padded entity tensor, u_i agent i's
entity row, w_h = |MLP(s)| (weighted heads), c(s) an MLP. lambda, w >= 0: monotonic.
"""
from __future__ import annotations

import math

import torch
from torch import nn
from torch.nn import functional as F

from smaclite_dsr.nets.entity_attention import EntityAttention


class _AttentionHypernet(nn.Module):
    def __init__(self, entity_dim: int, hypernet_embed: int, out_dim: int, n_heads: int):
        super().__init__()
        self.fc_in = nn.Linear(entity_dim, hypernet_embed)
        self.attention = EntityAttention(hypernet_embed, hypernet_embed, n_heads)
        self.fc_out = nn.Linear(hypernet_embed, out_dim)

    def forward(self, entities, entity_mask, n_agents, pool=None):
        """-> one output row per agent slot [B, n_agents, out] (0 for absent agents); with `pool`
        [B, n_agents] (the present agents' weights of a mean) that mean [B, out], computed by pooling
        before the output layers, which are linear (the same result, with n_agents times fewer
        products there)."""
        absent = entity_mask.bool()
        mask = absent.unsqueeze(1).expand(-1, n_agents, -1)
        x = self.fc_out(self.attention(F.relu(self.fc_in(entities)), mask, n_agents, pool=pool))
        if pool is not None:
            return x
        return x.masked_fill(absent[:, :n_agents].unsqueeze(-1), 0.0)


class AttentionQMixer(nn.Module):
    def __init__(self, n_agents: int, entity_dim: int, mixing_embed_dim: int = 32, hypernet_embed: int = 128,
                 n_heads: int = 4, softmax_mixing_weights: bool = True):
        super().__init__()
        self.n_agents, self.embed_dim = n_agents, mixing_embed_dim
        self.softmax_weights = softmax_mixing_weights
        self.hyper_w1 = _AttentionHypernet(entity_dim, hypernet_embed, mixing_embed_dim, n_heads)
        self.hyper_b1 = _AttentionHypernet(entity_dim, hypernet_embed, mixing_embed_dim, n_heads)
        self.hyper_w_final = _AttentionHypernet(entity_dim, hypernet_embed, mixing_embed_dim, n_heads)
        self.hyper_v = _AttentionHypernet(entity_dim, hypernet_embed, 1, n_heads)

    def _positive(self, w: torch.Tensor) -> torch.Tensor:
        return torch.softmax(w, dim=-1) if self.softmax_weights else torch.abs(w)

    def forward(self, agent_qs: torch.Tensor, entities: torch.Tensor, entity_mask: torch.Tensor) -> torch.Tensor:
        """agent_qs [B, n_agents], entities [B, n_ent, d], entity_mask [B, n_ent] (1 = absent) -> Q_tot [B].
        The agents are the first agent_qs.shape[1] entities (a batch may carry fewer slots than the
        mixer was built for: any number works, the weights are per entity)."""
        n = agent_qs.shape[1]
        agent_present = (entity_mask[:, :n] < 0.5).float()
        count = agent_present.sum(dim=1, keepdim=True)
        mean = agent_present / count.clamp(min=1.0)  # weights of the mean over present agents
        anyone = (count > 0).float()  # a step with no agent present (padding) mixes to 0

        def mean_over_agents(hypernet):
            return hypernet(entities, entity_mask, n, pool=mean) * anyone

        w1 = self._positive(self.hyper_w1(entities, entity_mask, n)) * agent_present.unsqueeze(-1)
        b1 = mean_over_agents(self.hyper_b1)
        w_final = self._positive(mean_over_agents(self.hyper_w_final))
        v = mean_over_agents(self.hyper_v).squeeze(-1)
        hidden = F.elu(torch.einsum("ba,bae->be", agent_qs, w1) + b1)
        return (hidden * w_final).sum(dim=-1) + v


class QattenMixer(nn.Module):
    def __init__(self, n_agents: int, n_entities: int, entity_dim: int, mixing_embed_dim: int = 32,
                 n_heads: int = 4, hypernet_embed: int = 64):
        super().__init__()
        self.n_agents, self.n_heads, self.embed_dim = n_agents, n_heads, mixing_embed_dim
        state_dim = n_entities * entity_dim
        self.query = nn.Sequential(nn.Linear(state_dim, hypernet_embed), nn.ReLU(),
                                   nn.Linear(hypernet_embed, n_heads * mixing_embed_dim))
        self.key = nn.Linear(entity_dim, n_heads * mixing_embed_dim, bias=False)
        self.head_weights = nn.Sequential(nn.Linear(state_dim, hypernet_embed), nn.ReLU(),
                                          nn.Linear(hypernet_embed, n_heads))
        self.constant = nn.Sequential(nn.Linear(state_dim, mixing_embed_dim), nn.ReLU(),
                                      nn.Linear(mixing_embed_dim, 1))

    def forward(self, agent_qs: torch.Tensor, entities: torch.Tensor, entity_mask: torch.Tensor) -> torch.Tensor:
        b, n = agent_qs.shape[0], self.n_agents
        absent = entity_mask.bool()
        state = entities.masked_fill(absent.unsqueeze(-1), 0.0).reshape(b, -1)
        q = self.query(state).view(b, self.n_heads, 1, self.embed_dim)
        k = self.key(entities[:, :n]).view(b, n, self.n_heads, self.embed_dim).transpose(1, 2)
        logits = (q * k).sum(-1) / math.sqrt(self.embed_dim)  # [B, heads, n_agents]
        lam = torch.softmax(logits.masked_fill(absent[:, :n].unsqueeze(1), float("-inf")), dim=-1).nan_to_num(0.0)
        per_head = (lam * agent_qs.unsqueeze(1)).sum(-1)  # [B, heads]
        w = torch.abs(self.head_weights(state))
        return (w * per_head).sum(-1) + self.constant(state).squeeze(-1)
