"""Mixed precision for the learners: with `precision: bfloat16` every network's matrix products run in
bfloat16, everything else in float32.

Why only the products: an update is bound by them (`docs/speed.md`), and bfloat16's 8-bit mantissa
(a relative rounding of 2^-9, about 0.2%) is harmless inside a product that accumulates in float32 (as
oneDNN's and cuBLAS's bfloat16 kernels do) but not in a sum of many squared TD errors, a running
reward variance or an Adam moment. So the networks run under `torch.autocast` (products in bfloat16;
`nets.packed_gru` follows the same policy by hand), and every tensor a network returns is cast back to
float32 at once (`Precision.run`): Q-values, mixed Q_tot, policy logits and values, TD targets, losses,
gradients (autocast's backward returns them in each weight's float32), their clipping norm, the
optimiser's state and the reward statistics never leave float32. Weights are float32 too, so a
checkpoint is the same file in either precision.
"""
from __future__ import annotations

from typing import Any, Callable

import torch

from smaclite_dsr.learners.configs import PRECISIONS
from smaclite_dsr.learners.padding import on_rows


def _to_float32(x: Any) -> Any:
    if isinstance(x, torch.Tensor):
        return x.float() if x.is_floating_point() and x.dtype != torch.float32 else x
    if isinstance(x, tuple):
        return tuple(_to_float32(v) for v in x)
    return x


class Precision:
    """The precision policy of one learner on one device (`float32`: everything as before)."""

    def __init__(self, name: str = "float32", device: torch.device | str = "cpu"):
        if name not in PRECISIONS:
            raise ValueError(f"precision must be one of {', '.join(PRECISIONS)}, got {name!r}")
        self.name, self.device = name, torch.device(device)
        self.enabled = name == "bfloat16"

    def products(self) -> torch.autocast:
        """The context in which a network's products run in this precision."""
        return torch.autocast(self.device.type, dtype=torch.bfloat16, enabled=self.enabled)

    def run(self, fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
        """fn(*args, **kwargs) with its products in this precision; every floating tensor it returns
        (alone or in a tuple) in float32."""
        if not self.enabled:
            return fn(*args, **kwargs)
        with self.products():
            out = fn(*args, **kwargs)
        return _to_float32(out)

    def on_rows(self, fn: Callable[..., torch.Tensor], rows: torch.Tensor, *tensors: torch.Tensor) -> torch.Tensor:
        """fn run in this precision on the rows of `tensors` (each [B, T, ...]) where `rows` [B, T] is
        true, zeros elsewhere (`padding.on_rows`); in bfloat16 the row count is bucketed, so that oneDNN
        meets a few shapes only (`nets.row_buckets`)."""
        return on_rows(lambda *r: self.run(fn, *r), rows, *tensors, bucketed=self.enabled)
