"""A GRU over sequences of different lengths that computes their real steps only, with a
hand-written backward.

Why not the library's ways: `torch.nn.GRU` on a `PackedSequence` skips the padded steps, but on CPU
its backward writes a full-size zero gradient of the packed input at every step (measured on 160
sequences of up to 150 steps: 4x slower than the padded GRU); autograd over a per-step loop pays for
a dozen recorded operations per step and a weight-gradient product per step. Here the steps are
packed time-major (the rows sorted by length, step t holding the first `sizes[t]` of them, as in a
`PackedSequence`), the input projection runs as one matrix product over every real step, the
recurrence runs as one small product per step, and the backward, written out, runs one product per
step for the hidden state's gradient and a single product over all steps for the recurrent weights'.
It computes `torch.nn.GRU`'s equations (`tests/test_packed_gru.py` checks values against `nn.GRU`
and gradients with `gradcheck`):

    r = sigmoid(W_ir x + b_ir + W_hr h + b_hr)      z = sigmoid(W_iz x + b_iz + W_hz h + b_hz)
    n = tanh(W_in x + b_in + r * (W_hn h + b_hn))   h' = (1 - z) * n + z * h
"""
from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F


class Packing:
    """Where the real steps of a batch of sequences [N, T] are, packed time-major.

    `index` [P]: each packed step's position in the flattened [N * T] batch; `sizes[t]`: how many
    sequences are longer than t (non-increasing: step t's rows are the first sizes[t] of step t-1's);
    `offsets`: where each step starts in the packed order."""

    def __init__(self, lengths: torch.Tensor, steps: int, device: torch.device | str):
        lengths = lengths.to(torch.long).cpu()
        order = torch.argsort(lengths, descending=True, stable=True)
        sorted_lengths = lengths[order]
        longest = int(sorted_lengths[0]) if len(lengths) else 0
        if longest > steps:
            raise ValueError(f"a sequence length ({longest}) exceeds the batch's {steps} steps")
        t = torch.arange(longest).unsqueeze(1)
        real = t < sorted_lengths.unsqueeze(0)  # [longest, N]
        self.sizes: list[int] = real.sum(dim=1).tolist()
        self.offsets: list[int] = [0, *torch.tensor(self.sizes, dtype=torch.long).cumsum(0).tolist()]
        self.index = (order.unsqueeze(0) * steps + t)[real].to(device)
        self.n, self.steps = len(lengths), steps

    def pack(self, x: torch.Tensor) -> torch.Tensor:
        """[N, T, ...] -> [P, ...]."""
        return x.reshape(self.n * self.steps, *x.shape[2:]).index_select(0, self.index)

    def unpack(self, packed: torch.Tensor) -> torch.Tensor:
        """[P, ...] -> [N, T, ...], 0 past each sequence's length."""
        out = packed.new_zeros(self.n * self.steps, *packed.shape[1:])
        return out.index_copy(0, self.index, packed).view(self.n, self.steps, *packed.shape[1:])


class _Recurrence(torch.autograd.Function):
    """gi [P, 3H] (the input projection W_i x + b_i of every packed step), W_hh [3H, H], b_hh [3H]
    -> h [P, H], from zero initial states."""

    @staticmethod
    def forward(ctx, gi, w_hh, b_hh, offsets):
        hidden = w_hh.shape[1]
        h_all = gi.new_empty(gi.shape[0], hidden)
        gh_all = gi.new_empty(gi.shape[0], 3 * hidden)
        gates = gi.new_empty(gi.shape[0], 3 * hidden)  # r, z, n of every step
        h = None
        for s, e in zip(offsets[:-1], offsets[1:]):
            gh = gh_all[s:e]
            if h is None:  # step 0: h = 0, so W_h h + b_h = b_h
                gh.copy_(b_hh.expand_as(gh))
            else:
                torch.addmm(b_hh, h[:e - s], w_hh.t(), out=gh)
            g = gi[s:e]
            rz = torch.sigmoid(g[:, :2 * hidden] + gh[:, :2 * hidden], out=gates[s:e, :2 * hidden])
            r, z = rz[:, :hidden], rz[:, hidden:]
            n = torch.tanh(torch.addcmul(g[:, 2 * hidden:], r, gh[:, 2 * hidden:]), out=gates[s:e, 2 * hidden:])
            prev = n.new_zeros(()) if h is None else h[:e - s]
            h = torch.addcmul(n, z, prev - n, out=h_all[s:e])
        ctx.offsets = offsets
        ctx.save_for_backward(w_hh, gh_all, gates, h_all)
        return h_all

    @staticmethod
    @torch.autograd.function.once_differentiable
    def backward(ctx, grad_h):
        w_hh, gh_all, gates, h_all = ctx.saved_tensors
        offsets, hidden = ctx.offsets, w_hh.shape[1]
        d_gi = torch.empty_like(gates)
        d_gh = torch.empty_like(gates)
        carry = None  # dL/dh of the previous step, from the step after it
        steps = list(zip(offsets[:-1], offsets[1:]))
        for k in range(len(steps) - 1, -1, -1):
            s, e = steps[k]
            dh = grad_h[s:e]
            if carry is not None:
                dh = dh.clone()
                dh[:carry.shape[0]] += carry
            rz, n = gates[s:e, :2 * hidden], gates[s:e, 2 * hidden:]
            r, z = rz[:, :hidden], rz[:, hidden:]
            prev = h_all[offsets[k - 1]:offsets[k - 1] + e - s] if k else None
            d_pre_n = torch.mul(dh * (1 - z), 1 - n * n, out=d_gi[s:e, 2 * hidden:])
            torch.mul(d_pre_n, r, out=d_gh[s:e, 2 * hidden:])
            torch.mul(d_pre_n, gh_all[s:e, 2 * hidden:], out=d_gi[s:e, :hidden])
            if prev is None:
                torch.mul(dh, -n, out=d_gi[s:e, hidden:2 * hidden])
            else:
                torch.mul(dh, prev - n, out=d_gi[s:e, hidden:2 * hidden])
            d_rz = d_gi[s:e, :2 * hidden]
            d_rz.mul_(rz * (1 - rz))
            d_gh[s:e, :2 * hidden] = d_rz
            if k:
                carry = torch.addmm(dh * z, d_gh[s:e], w_hh)
        first = offsets[1] if len(offsets) > 1 else 0  # no step at all: every sequence is empty
        d_w = None
        if ctx.needs_input_grad[1]:
            d_w = torch.zeros_like(w_hh)
            if first < d_gh.shape[0]:  # h before step t >= 1 is step t-1's output, in the same rows
                prev_index = torch.cat([torch.arange(a, a + e - s, device=h_all.device)
                                        for a, (s, e) in zip(offsets[:-2], steps[1:])])
                d_w = d_gh[first:].t() @ h_all.index_select(0, prev_index)
        d_b = d_gh.sum(0) if ctx.needs_input_grad[2] else None
        return d_gi, d_w, d_b, None


def packed_gru(rnn: nn.GRU, x: torch.Tensor, packing: Packing) -> torch.Tensor:
    """One-layer `rnn` over packed inputs x [P, input] (`packing.pack`) from zero states -> [P, H]."""
    if rnn.num_layers != 1 or rnn.bidirectional or not rnn.bias:
        raise ValueError("packed_gru runs a one-layer, one-way GRU with biases")
    gi = F.linear(x, rnn.weight_ih_l0, rnn.bias_ih_l0)
    return _Recurrence.apply(gi, rnn.weight_hh_l0, rnn.bias_hh_l0, packing.offsets)
