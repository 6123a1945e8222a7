"""A GRU over sequences of different lengths that computes their real steps only, with a
hand-written backward.

Why not the library's ways: `torch.nn.GRU` on a `PackedSequence` skips the padded steps, but on CPU
its backward writes a full-size zero gradient of the packed input at every step (measured on 160
sequences of up to 150 steps: 4x slower than the padded GRU); autograd over a per-step loop pays for
a dozen recorded operations per step and a weight-gradient product per step. Here the steps are
packed time-major (the rows sorted by length, step t holding the first `sizes[t]` of them, as in a
`PackedSequence`), the input projection runs as one matrix product over every real step, the
recurrence runs as one small product per step, and the backward, written out, computes the factors
that do not depend on the incoming gradient once for all steps, then runs one product per step for
the hidden state's gradient and a single product over all steps for the recurrent weights'.
It computes `torch.nn.GRU`'s equations (`tests/test_packed_gru.py` checks values against `nn.GRU`
and gradients with `gradcheck`):

    r = sigmoid(W_ir x + b_ir + W_hr h + b_hr)      z = sigmoid(W_iz x + b_iz + W_hz h + b_hz)
    n = tanh(W_in x + b_in + r * (W_hn h + b_hn))   h' = (1 - z) * n + z * h

Under `torch.autocast` (a learner's `precision: bfloat16`) it follows `nn.GRU`'s policy there: every
product takes bfloat16 operands (the input projection and its backward, each step's W_hh h + b_hh and
dL/d(gh) W_hh, the recurrent weights' gradient), while the gates, the hidden states and every gradient
it returns stay float32; each step casts its new state once for the next step's product.
"""
from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

from smaclite_dsr.nets.row_buckets import bucket, pad_rows


class Packing:
    """Where the real steps of a batch of sequences [N, T] are, packed time-major.

    `index` [P]: each packed step's position in the flattened [N * T] batch; `sizes[t]`: how many
    sequences are longer than t (non-increasing: step t's rows are the first sizes[t] of step t-1's);
    `offsets`: where each step starts in the packed order. With `bucketed` (bfloat16 products) the
    packed form has `rows` >= P rows, zeros after the real ones (`nets.row_buckets`)."""

    def __init__(self, lengths: torch.Tensor, steps: int, device: torch.device | str, bucketed: bool = False):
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
        self.real = self.offsets[-1]
        self.rows = bucket(self.real) if bucketed else self.real

    def pack(self, x: torch.Tensor) -> torch.Tensor:
        """[N, T, ...] -> [rows, ...]."""
        return pad_rows(x.reshape(self.n * self.steps, *x.shape[2:]).index_select(0, self.index), self.rows)

    def unpack(self, packed: torch.Tensor) -> torch.Tensor:
        """[rows or P, ...] -> [N, T, ...], 0 past each sequence's length."""
        packed = packed[:self.real]
        out = packed.new_zeros(self.n * self.steps, *packed.shape[1:])
        return out.index_copy(0, self.index, packed).view(self.n, self.steps, *packed.shape[1:])


class _Recurrence(torch.autograd.Function):
    """gi [P, 3H] (the input projection W_i x + b_i of every packed step), W_hh [3H, H], b_hh [3H]
    -> h [P, H], from zero initial states. Every per-step result is written to rows of a [P, ...]
    tensor, so that each step's slice is contiguous."""

    @staticmethod
    def forward(ctx, gi, w_hh, b_hh, offsets, low, rows):
        """`low`: the products' dtype (bfloat16), None for gi's dtype throughout; `rows` >= P: the row
        count of the weight gradient's product (`nets.row_buckets`)."""
        hidden = w_hh.shape[1]
        p = gi.shape[0]
        h_all, gh_all = gi.new_empty(p, hidden), gi.new_empty(p, 3 * hidden)
        rz_all, n_all = gi.new_empty(p, 2 * hidden), gi.new_empty(p, hidden)
        if low is not None:
            w_low_t, b_low = w_hh.to(low).t(), b_hh.to(low)
        h = h_low = None
        for s, e in zip(offsets[:-1], offsets[1:]):
            gh, g = gh_all[s:e], gi[s:e]  # gh = W_h h + b_h
            if h is None:  # step 0: h = 0
                gh.copy_(b_hh.expand_as(gh))
            elif low is None:
                torch.addmm(b_hh, h[:e - s], w_hh.t(), out=gh)
            else:  # the product in `low`, its result kept in float32 for the gates
                gh.copy_(torch.addmm(b_low, h_low[:e - s], w_low_t))
            rz = torch.sigmoid(torch.add(g[:, :2 * hidden], gh[:, :2 * hidden]), out=rz_all[s:e])
            n = torch.tanh(torch.addcmul(g[:, 2 * hidden:], rz[:, :hidden], gh[:, 2 * hidden:]), out=n_all[s:e])
            z = rz[:, hidden:]
            h = torch.addcmul(n, z, -n if h is None else h[:e - s] - n, out=h_all[s:e])
            if low is not None:
                h_low = h.to(low)
        ctx.offsets, ctx.low, ctx.rows = offsets, low, rows
        ctx.save_for_backward(w_hh, gh_all, rz_all, n_all, h_all)
        return h_all

    @staticmethod
    @torch.autograd.function.once_differentiable
    def backward(ctx, grad_h):
        w_hh, gh_all, rz_all, n_all, h_all = ctx.saved_tensors
        offsets, low, hidden = ctx.offsets, ctx.low, w_hh.shape[1]
        w_low = None if low is None else w_hh.to(low)
        steps = list(zip(offsets[:-1], offsets[1:]))
        first = offsets[1] if len(offsets) > 1 else 0  # no step at all: every sequence is empty
        # h before step t >= 1 is step t-1's output, in the same rows (the first sizes[t] of them): the
        # packed position sizes[t-1] earlier
        sizes = torch.tensor([e - s for s, e in steps], dtype=torch.long, device=h_all.device)
        prev_index = (torch.arange(first, h_all.shape[0], device=h_all.device)
                      - sizes[:-1].repeat_interleave(sizes[1:]))
        h_prev = torch.cat((h_all.new_zeros(first, hidden), h_all.index_select(0, prev_index)))
        # every factor that does not depend on dL/dh, for all steps at once:
        #   dL/d(pre-n) = dh (1 - z)(1 - n^2); dL/d(pre-r) = that * (W_hn h + b_hn) r (1 - r);
        #   dL/d(pre-z) = dh (h_prev - n) z (1 - z); dL/dh_prev = dh z + dL/d(gh) W_hh
        r, z, n = rz_all[:, :hidden], rz_all[:, hidden:], n_all
        to_pre_n = (1 - z) * (1 - n * n)
        to_pre_r = gh_all[:, 2 * hidden:] * r * (1 - r)
        to_pre_z = (h_prev - n) * z * (1 - z)
        d_gh_all = torch.empty_like(gh_all)  # dL/d(W_hh h + b_hh); its r, z parts are gi's too
        d_n_all = torch.empty_like(n_all)  # dL/d(pre-activation of n), gi's part
        d_h = grad_h.clone()  # dL/dh of every step, completed step by step from the one after it
        for k in range(len(steps) - 1, -1, -1):
            s, e = steps[k]
            dh = d_h[s:e]
            d_n = torch.mul(dh, to_pre_n[s:e], out=d_n_all[s:e])
            d_gh = d_gh_all[s:e]
            torch.mul(d_n, to_pre_r[s:e], out=d_gh[:, :hidden])
            torch.mul(dh, to_pre_z[s:e], out=d_gh[:, hidden:2 * hidden])
            torch.mul(d_n, r[s:e], out=d_gh[:, 2 * hidden:])
            if k:
                below = steps[k - 1][0]
                if low is None:
                    d_h[below:below + e - s].add_(torch.addmm(dh * z[s:e], d_gh, w_hh))
                else:
                    d_h[below:below + e - s].addcmul_(dh, z[s:e]).add_(torch.mm(d_gh.to(low), w_low))
        d_w = None
        if ctx.needs_input_grad[1]:  # one product over every step
            if low is None:
                d_w = d_gh_all.t() @ h_prev
            else:
                d_w = (pad_rows(d_gh_all.to(low), ctx.rows).t() @ pad_rows(h_prev.to(low), ctx.rows)).to(w_hh.dtype)
        d_b = d_gh_all.sum(0) if ctx.needs_input_grad[2] else None
        return torch.cat((d_gh_all[:, :2 * hidden], d_n_all), 1), d_w, d_b, None, None, None


def packed_gru(rnn: nn.GRU, x: torch.Tensor, packing: Packing) -> torch.Tensor:
    """One-layer `rnn` over packed inputs x [rows, input] (`packing.pack`) from zero states -> [rows, H]
    (0 on the rows after the real ones)."""
    if rnn.num_layers != 1 or rnn.bidirectional or not rnn.bias:
        raise ValueError("packed_gru runs a one-layer, one-way GRU with biases")
    gi = F.linear(x, rnn.weight_ih_l0, rnn.bias_ih_l0)  # under autocast, a product in its dtype
    device = gi.device.type
    low = torch.get_autocast_dtype(device) if torch.is_autocast_enabled(device) else None
    with torch.autocast(device, enabled=False):  # the recurrence casts its own operands
        h = _Recurrence.apply(gi[:packing.real].to(rnn.weight_hh_l0.dtype), rnn.weight_hh_l0, rnn.bias_hh_l0,
                              packing.offsets, low, packing.rows)
    return pad_rows(h, packing.rows)
