"""QMIX's monotonic mixer (Rashid et al. 2018), as EPyMARL's `QMixer`.

Hypernetworks map the state to the weights of a two-layer mixing network; the weights go through
abs(), so dQ_tot/dQ_i >= 0 for every agent i (monotonicity). With `hypernet_layers: 2` each weight
hypernetwork is Linear(state, hypernet_embed) -> ReLU -> Linear(hypernet_embed, ...); with 1 it is a
single Linear. Biases: b1 = Linear(state, embed); the final bias is V(s) = Linear -> ReLU -> Linear(1).
"""
from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F


def _hypernet(state_dim: int, out_dim: int, layers: int, hypernet_embed: int) -> nn.Module:
    if layers == 1:
        return nn.Linear(state_dim, out_dim)
    if layers == 2:
        return nn.Sequential(nn.Linear(state_dim, hypernet_embed), nn.ReLU(), nn.Linear(hypernet_embed, out_dim))
    raise ValueError(f"hypernet_layers must be 1 or 2, got {layers}")


class QMixer(nn.Module):
    def __init__(self, n_agents: int, state_dim: int, mixing_embed_dim: int = 32, hypernet_layers: int = 2,
                 hypernet_embed: int = 64):
        super().__init__()
        self.n_agents = n_agents
        self.embed_dim = mixing_embed_dim
        self.hyper_w_1 = _hypernet(state_dim, mixing_embed_dim * n_agents, hypernet_layers, hypernet_embed)
        self.hyper_w_final = _hypernet(state_dim, mixing_embed_dim, hypernet_layers, hypernet_embed)
        self.hyper_b_1 = nn.Linear(state_dim, mixing_embed_dim)
        self.V = nn.Sequential(nn.Linear(state_dim, mixing_embed_dim), nn.ReLU(), nn.Linear(mixing_embed_dim, 1))

    def forward(self, agent_qs: torch.Tensor, states: torch.Tensor) -> torch.Tensor:
        """agent_qs [B, T, n_agents], states [B, T, state_dim] -> Q_tot [B, T, 1]."""
        b, t, n = agent_qs.shape
        s = states.reshape(b * t, -1)
        qs = agent_qs.reshape(b * t, 1, n)
        w1 = torch.abs(self.hyper_w_1(s)).view(b * t, n, self.embed_dim)
        b1 = self.hyper_b_1(s).view(b * t, 1, self.embed_dim)
        hidden = F.elu(torch.bmm(qs, w1) + b1)
        w_final = torch.abs(self.hyper_w_final(s)).view(b * t, self.embed_dim, 1)
        v = self.V(s).view(b * t, 1, 1)
        return (torch.bmm(hidden, w_final) + v).view(b, t, 1)
