"""Agent networks shared by all agents (parameter sharing): per-agent input -> Q-values (or logits).

`GRUAgent` is EPyMARL's `RNNAgent` with `use_rnn: True` (fc1 -> ReLU -> GRU -> fc2). Training runs
the GRU over whole episodes in one call (`forward`, [N, T, input]); acting runs one step for all
agents of all envs (`step`, [N, input]) with the same weights, via `torch.gru_cell`. Given the
episodes' lengths, `forward` runs on their real steps only (`packed_gru`): the outputs past an
episode's end are then 0.
`MLPAgent` is EPyMARL's `use_rnn: False` network (appendix "not using GRU"), under its own name.
"""
from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

from smaclite_dsr.nets import catalogue
from smaclite_dsr.nets.packed_gru import Packing, packed_gru


class GRUAgent(nn.Module):
    recurrent = True

    def __init__(self, input_dim: int, hidden_dim: int, n_actions: int):
        super().__init__()
        self.hidden_dim = hidden_dim
        self.fc1 = nn.Linear(input_dim, hidden_dim)
        self.rnn = nn.GRU(hidden_dim, hidden_dim, batch_first=True)
        self.fc2 = nn.Linear(hidden_dim, n_actions)

    def initial_hidden(self, n: int, device: torch.device | str = "cpu") -> torch.Tensor:
        return torch.zeros(n, self.hidden_dim, device=device)

    def forward(self, inputs: torch.Tensor, hidden: torch.Tensor | None = None,
                lengths: torch.Tensor | None = None) -> torch.Tensor:
        """inputs [N, T, input_dim] -> Q [N, T, n_actions], from `hidden` [N, hidden] (zeros if None);
        `lengths` [N] (with zero hidden states only): only the steps before them are computed (the
        others are 0); without padding (every length T) nn.GRU runs, faster then than `packed_gru`."""
        if lengths is not None and hidden is not None:
            raise ValueError("lengths are for sequences from zero hidden states")
        if lengths is not None and bool((lengths < inputs.shape[1]).any()):
            packing = Packing(lengths, inputs.shape[1], inputs.device,
                              bucketed=torch.is_autocast_enabled(inputs.device.type))
            h = packed_gru(self.rnn, F.relu(self.fc1(packing.pack(inputs))), packing)
            return packing.unpack(self.fc2(h))
        x = F.relu(self.fc1(inputs))
        h0 = None if hidden is None else hidden.unsqueeze(0)
        out, _ = self.rnn(x, h0)
        return self.fc2(out)

    def step(self, inputs: torch.Tensor, hidden: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """One step: inputs [N, input_dim], hidden [N, hidden] -> (Q [N, n_actions], new hidden)."""
        x = F.relu(self.fc1(inputs))
        rnn = self.rnn
        h = torch.gru_cell(x, hidden, rnn.weight_ih_l0, rnn.weight_hh_l0, rnn.bias_ih_l0, rnn.bias_hh_l0)
        return self.fc2(h), h


class MLPAgent(nn.Module):
    recurrent = False

    def __init__(self, input_dim: int, hidden_dim: int, n_actions: int):
        super().__init__()
        self.hidden_dim = hidden_dim
        self.fc1 = nn.Linear(input_dim, hidden_dim)
        self.fc_mid = nn.Linear(hidden_dim, hidden_dim)
        self.fc2 = nn.Linear(hidden_dim, n_actions)

    def initial_hidden(self, n: int, device: torch.device | str = "cpu") -> torch.Tensor:
        return torch.zeros(n, 0, device=device)

    def forward(self, inputs: torch.Tensor, hidden: torch.Tensor | None = None,
                lengths: torch.Tensor | None = None) -> torch.Tensor:
        """inputs [N, T, input_dim] -> Q [N, T, n_actions]; with `lengths` [N] only the steps before
        them are computed (the others are 0)."""
        if lengths is not None:
            real = torch.arange(inputs.shape[1], device=inputs.device) < lengths.to(inputs.device).unsqueeze(1)
            out = inputs.new_zeros(*inputs.shape[:2], self.fc2.out_features)
            out[real] = self.forward(inputs[real])
            return out
        return self.fc2(F.relu(self.fc_mid(F.relu(self.fc1(inputs)))))

    def step(self, inputs: torch.Tensor, hidden: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return self.forward(inputs), hidden


AGENTS = {"gru": GRUAgent, "mlp": MLPAgent}
catalogue.same_names("agent", AGENTS, catalogue.AGENTS)
