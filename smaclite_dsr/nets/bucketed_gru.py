"""A GRU over sequences of different lengths that runs each on little more than its real steps.

`torch.nn.GRU` on a `PackedSequence` skips the padded steps exactly, but on CPU its backward pays for
a full-size zero gradient of the whole packed input at every step (one slice per step): measured on
160 sequences of up to 150 steps it is 4x slower than the padded GRU. A hand-written loop over the
running rows does no padded work but pays Python's per-operation cost at every step, and ends level
with the padded GRU. Bucketing by length wins: the rows are sorted by length and split into
`buckets` groups of equal size, and each group runs the padded GRU only up to its own longest
sequence. Every output step a group computes equals `nn.GRU`'s on the padded batch (the same kernel
on the same inputs); steps past a group's longest sequence are 0.
"""
from __future__ import annotations

import torch
from torch import nn


def bucketed_gru(rnn: nn.GRU, x: torch.Tensor, lengths: torch.Tensor, buckets: int = 2) -> torch.Tensor:
    """x [N, T, in] (batch first), lengths [N] -> outputs [N, T, hidden] from zero hidden states;
    a row's outputs past its length are padding (0, or what the padded GRU gives there)."""
    n, t = x.shape[:2]
    lengths = lengths.to(torch.long).cpu()
    order = torch.argsort(lengths, descending=True, stable=True)
    outputs = []
    for rows in order.tensor_split(min(buckets, n)):
        steps = max(int(lengths[rows[0]]), 1)
        out, _ = rnn(x[rows.to(x.device), :steps])
        outputs.append(out if steps == t else torch.cat([out, out.new_zeros(out.shape[0], t - steps, out.shape[2])], 1))
    return torch.cat(outputs).index_select(0, torch.argsort(order).to(x.device))
