"""State-value critics of the PPO family, as EPyMARL's `ac_critic` (IPPO) and `cv_critic` (MAPPO).

Both are the same three-layer MLP (Linear -> ReLU -> Linear -> ReLU -> Linear(1)) shared by all
agents, with a one-hot agent id appended to the input; they differ only in what they look at:

    ObservationCritic   V_i(o_i(t))   each agent's own observation (IPPO: independent learners)
    StateCritic         V_i(s(t))     the centralised state (MAPPO), the same for every agent

Under the paper's default state (the concatenation of all agents' observations) the state is itself
sight-limited: a smaller d also narrows what MAPPO's critic sees.

Inputs are whole episode batches, obs [B, T+1, n_agents, obs_dim] and state [B, T+1, state_dim];
values come out as [B, T+1, n_agents].
"""
from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

from smaclite_dsr.nets import catalogue


class _ValueMLP(nn.Module):
    def __init__(self, input_dim: int, hidden_dim: int):
        super().__init__()
        self.fc1 = nn.Linear(input_dim, hidden_dim)
        self.fc2 = nn.Linear(hidden_dim, hidden_dim)
        self.fc3 = nn.Linear(hidden_dim, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(self.fc1(x))

    def head(self, h1: torch.Tensor) -> torch.Tensor:
        """The layers after fc1, from fc1's pre-activation."""
        return self.fc3(F.relu(self.fc2(F.relu(h1)))).squeeze(-1)


class ObservationCritic(nn.Module):
    """IPPO's critic: V_i from agent i's observation and its id."""

    def __init__(self, n_agents: int, obs_dim: int, hidden_dim: int):
        super().__init__()
        self.n_agents = n_agents
        self.input_dim = obs_dim + n_agents
        self.net = _ValueMLP(self.input_dim, hidden_dim)

    def inputs(self, obs: torch.Tensor, state: torch.Tensor) -> torch.Tensor:
        """[B, T+1, n_agents, obs_dim + n_agents]: each agent's observation, then its one-hot id."""
        ids = torch.eye(self.n_agents, device=obs.device, dtype=obs.dtype).expand(*obs.shape[:-1], self.n_agents)
        return torch.cat([obs, ids], dim=-1)

    def forward(self, obs: torch.Tensor, state: torch.Tensor) -> torch.Tensor:
        return self.net(self.inputs(obs, state))


class StateCritic(nn.Module):
    """MAPPO's critic: V_i from the centralised state and agent i's id."""

    def __init__(self, n_agents: int, state_dim: int, hidden_dim: int):
        super().__init__()
        self.n_agents = n_agents
        self.input_dim = state_dim + n_agents
        self.net = _ValueMLP(self.input_dim, hidden_dim)

    def inputs(self, obs: torch.Tensor, state: torch.Tensor) -> torch.Tensor:
        """[B, T+1, n_agents, state_dim + n_agents]: the state (the same for every agent), then the agent's id."""
        lead = state.shape[:-1]
        per_agent = state.unsqueeze(-2).expand(*lead, self.n_agents, state.shape[-1])
        ids = torch.eye(self.n_agents, device=state.device, dtype=state.dtype).expand(*lead, self.n_agents,
                                                                                      self.n_agents)
        return torch.cat([per_agent, ids], dim=-1)

    def forward(self, obs: torch.Tensor, state: torch.Tensor) -> torch.Tensor:
        # fc1 of [s; one_hot(i)] is W_s s + W_id[:, i] + b: the state part once for all agents (n times
        # fewer multiply-adds than on `inputs`, the same values)
        fc1 = self.net.fc1
        state_dim = self.input_dim - self.n_agents
        h1 = F.linear(state, fc1.weight[:, :state_dim], fc1.bias).unsqueeze(-2) + fc1.weight[:, state_dim:].T
        return self.net.head(h1)


CRITICS = {"ac_critic": ObservationCritic, "cv_critic": StateCritic}
"""EPyMARL's `critic_type` names -> critic classes."""
catalogue.same_names("critic", CRITICS, catalogue.CRITICS)
