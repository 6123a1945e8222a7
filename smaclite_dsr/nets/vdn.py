"""VDN (Sunehag et al. 2018): Q_tot is the sum of the agents' chosen Q-values."""
from __future__ import annotations

import torch
from torch import nn


class VDNMixer(nn.Module):
    def forward(self, agent_qs: torch.Tensor, states: torch.Tensor) -> torch.Tensor:
        """agent_qs [B, T, n_agents], states (unused) -> Q_tot [B, T, 1]."""
        return agent_qs.sum(dim=-1, keepdim=True)
