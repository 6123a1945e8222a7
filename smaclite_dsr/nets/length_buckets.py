"""Running a sequence network over episodes of different lengths on little more than their real steps.

`torch.nn.GRU` on a `PackedSequence` skips the padded steps exactly, but on CPU its backward pays for
a full-size zero gradient of the whole packed input at every step (one slice per step): measured on
160 sequences of up to 150 steps it is 4x slower than the padded GRU. A hand-written loop over the
running rows does no padded work but pays Python's per-operation cost at every step, and ends level
with the padded GRU. Bucketing by length wins: the rows are sorted by length and split into
`buckets` groups of equal size, and each group runs the padded network only up to its own longest
sequence. Every step a group computes equals the padded network's on the whole batch (the same
kernels on the same inputs, and a step never depends on later ones); steps past a group's longest
sequence are 0.
"""
from __future__ import annotations

from typing import Callable

import torch

BUCKETS = 8
"""Groups per batch. QMIX's update on 8m_vs_9m (GRU 128, batches of 32 episodes, a third of the
steps real) took 700 ms padded, 464 / 319 / 283-331 / 378 ms with 2 / 4 / 8 / 16 groups."""


def by_length(fn: Callable[[torch.Tensor], torch.Tensor], x: torch.Tensor, lengths: torch.Tensor,
              buckets: int = BUCKETS) -> torch.Tensor:
    """fn maps sequences [n, steps, ...] (batch first, from zero hidden state) to [n, steps, out];
    x [N, T, ...], lengths [N] -> fn's outputs [N, T, out], where a row's outputs past its length are
    padding (0, or what the padded network gives there)."""
    n, t = x.shape[:2]
    lengths = lengths.to(torch.long).cpu()
    if bool((lengths >= t).all()):
        return fn(x)
    order = torch.argsort(lengths, descending=True, stable=True)
    outputs = []
    for rows in order.tensor_split(min(buckets, n)):
        steps = max(int(lengths[rows[0]]), 1)
        out = fn(x[rows.to(x.device), :steps])
        outputs.append(out if steps == t else torch.cat([out, out.new_zeros(out.shape[0], t - steps, *out.shape[2:])], 1))
    return torch.cat(outputs).index_select(0, torch.argsort(order).to(x.device))
