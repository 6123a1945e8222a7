"""Row counts rounded up to a few sizes, for bfloat16 products on the CPU.

oneDNN, which runs torch's bfloat16 matrix products on the CPU, builds a kernel for each new shape and
caches it: a product of a shape it has not seen costs about 3 ms more than the same product again
([5000, 128] x [128, 384]: 5.5 ms the first time, 2.2 ms after). The real rows of a training batch
(its packed steps, its real transitions) number differently in every batch, so each update would pay
that for every product over them, more than bfloat16 saves. Rounded up to a multiple of
2^(bit length - 4), a count takes one of 8 to 16 sizes an octave, at the cost of at most 1/8 more rows;
the extra rows are zeros, computed and sliced off, and never reach a loss. float32's kernels are built
once for every shape, so float32 runs on the exact counts.
"""
from __future__ import annotations

import torch


def bucket(n: int) -> int:
    """n rounded up to a multiple of 2^(bit_length(n) - 4) (n itself up to 16)."""
    if n <= 16:
        return n
    q = 1 << (n.bit_length() - 4)
    return -(-n // q) * q


def pad_rows(x: torch.Tensor, rows: int) -> torch.Tensor:
    """x [n, ...] with zero rows appended up to `rows` (x itself when it has as many)."""
    n = x.shape[0]
    return x if rows == n else torch.cat((x, x.new_zeros(rows - n, *x.shape[1:])))
