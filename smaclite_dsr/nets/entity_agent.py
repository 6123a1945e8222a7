"""The entity-attention agent of IM-Qatten (CAMA's `EntityAttentionRNNICMAgent`, coach branch off),
and its inverse model.

Per agent i (parameters shared by all agents; agents are the first entities, as many as rows of
`last_actions`: a batch may carry fewer slots than the network was built for, see `padding`):
    e_j  = ReLU(W1 x_j) for every entity j          x_j: entity features (+ previous action for agents)
    f_i  = EntityAttention(e, observability mask)   f_i in R^attn_embed_dim: what agent i attends to
    h_i  = GRU(ReLU(W2 f_i), h_i)                   Q_i = W3 h_i
The inverse model predicts agent i's own action a_t from [f_i(t); f_i(t+1)] (CAMA's AEM), an
auxiliary loss that shapes the shared encoder and attention.
"""
from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

from smaclite_dsr.nets.entity_attention import EntityAttention
from smaclite_dsr.nets.packed_gru import Packing, packed_gru
from smaclite_dsr.nets.row_buckets import bucket, pad_rows


class EntityAttentionAgent(nn.Module):
    recurrent = True

    def __init__(self, entity_dim: int, n_agents: int, n_actions: int, attn_embed_dim: int = 128,
                 attn_n_heads: int = 4, hidden_dim: int = 64):
        super().__init__()
        self.n_agents, self.n_actions, self.hidden_dim = n_agents, n_actions, hidden_dim
        self.fc1 = nn.Linear(entity_dim + n_actions, attn_embed_dim)
        self.attention = EntityAttention(attn_embed_dim, attn_embed_dim, attn_n_heads)
        self.fc2 = nn.Linear(attn_embed_dim, hidden_dim)
        self.rnn = nn.GRU(hidden_dim, hidden_dim, batch_first=True)
        self.fc3 = nn.Linear(hidden_dim, n_actions)

    def initial_hidden(self, batch: int, device: torch.device | str = "cpu") -> torch.Tensor:
        return torch.zeros(batch, self.n_agents, self.hidden_dim, device=device)

    def features(self, entities: torch.Tensor, last_actions: torch.Tensor, obs_mask: torch.Tensor,
                 top_k: torch.Tensor | None = None) -> torch.Tensor:
        """entities [N, n_ent, d], last_actions [N, n_agents, n_actions] one-hot, obs_mask [N, n_agents,
        n_ent], top_k [N] or None -> attention features f [N, n_agents, attn_embed_dim]."""
        n_agents = last_actions.shape[1]
        pad = entities.new_zeros(entities.shape[0], entities.shape[1] - n_agents, self.n_actions)
        x = torch.cat([entities, torch.cat([last_actions, pad], dim=1)], dim=-1)
        return self.attention(F.relu(self.fc1(x)), obs_mask, n_agents, top_k)

    def step(self, entities, last_actions, obs_mask, hidden, agent_mask, top_k=None):
        """One timestep for a batch (acting): -> (Q [B, n_agents, n_actions], new hidden, features f).
        `agent_mask` [B, n_agents] (1 = absent) zeroes the Q-values of padded agent slots."""
        f = self.features(entities, last_actions, obs_mask, top_k)
        b, n = f.shape[:2]
        rnn = self.rnn
        h = torch.gru_cell(F.relu(self.fc2(f)).reshape(b * n, -1), hidden.reshape(b * n, -1),
                           rnn.weight_ih_l0, rnn.weight_hh_l0, rnn.bias_ih_l0, rnn.bias_hh_l0)
        h = h.view(b, n, -1)
        q = self.fc3(h).masked_fill(agent_mask.bool().unsqueeze(-1), 0.0)
        return q, h, f

    def forward(self, entities, last_actions, obs_mask, agent_mask, valid, top_k=None, packed=True):
        """Whole episodes (training): entities [B, T, n_ent, d], last_actions [B, T, n_agents, n_actions],
        obs_mask [B, T, n_agents, n_ent], agent_mask [B, n_agents], valid [B, T] (the steps inside each
        episode, a prefix: features of the others are not computed), top_k [B] -> (Q [B, T, n_agents,
        n_actions], f [B, T, n_agents, embed]). The attention runs on all valid steps at once; only the
        GRU is sequential, and with `packed` it runs on the valid steps only (`packed_gru`); Q past an
        episode's end is padding either way (0 when packed)."""
        b, t, n = *entities.shape[:2], last_actions.shape[2]
        rows = valid.reshape(-1).bool()
        k = None if top_k is None else top_k.unsqueeze(1).expand(b, t).reshape(-1)[rows]
        real = int(rows.sum())
        # under autocast, zero rows up to a bucketed count (`row_buckets`): the attention of a zero row
        # is finite (every entity visible, k of the first row) and sliced off
        padded = bucket(real) if torch.is_autocast_enabled(entities.device.type) else real
        f_rows = self.features(pad_rows(entities.reshape(b * t, *entities.shape[2:])[rows], padded),
                               pad_rows(last_actions.reshape(b * t, *last_actions.shape[2:])[rows], padded),
                               pad_rows(obs_mask.reshape(b * t, *obs_mask.shape[2:])[rows], padded),
                               None if k is None else torch.cat((k, k[:1].expand(padded - real))))[:real]
        f = f_rows.new_zeros(b * t, n, f_rows.shape[-1])
        f[rows] = f_rows
        f = f.view(b, t, n, -1)
        per_agent = f.permute(0, 2, 1, 3).reshape(b * n, t, -1)  # one sequence per agent of each episode
        lengths = valid.sum(dim=1)
        if packed and bool((lengths < t).any()):  # with no padding at all nn.GRU is faster
            packing = Packing(lengths.repeat_interleave(n), t, f.device,
                              bucketed=torch.is_autocast_enabled(f.device.type))
            h = packed_gru(self.rnn, F.relu(self.fc2(packing.pack(per_agent))), packing)
            q = packing.unpack(self.fc3(h))
        else:
            q = self.fc3(self.rnn(F.relu(self.fc2(per_agent)))[0])
        q = q.view(b, n, t, self.n_actions).permute(0, 2, 1, 3)
        return q.masked_fill(agent_mask.bool()[:, None, :, None], 0.0), f


class InverseModel(nn.Module):
    """g([f_t; f_t+1]) -> logits of the action taken between the two steps."""

    def __init__(self, feature_dim: int, n_actions: int, hidden_dim: int = 64):
        super().__init__()
        self.net = nn.Sequential(nn.Linear(2 * feature_dim, hidden_dim), nn.ReLU(), nn.Linear(hidden_dim, n_actions))

    def forward(self, f_now: torch.Tensor, f_next: torch.Tensor) -> torch.Tensor:
        return self.net(torch.cat([f_now, f_next], dim=-1))
