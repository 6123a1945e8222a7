"""Optimisers and the gradient step every learner takes (EPyMARL: Adam or RMSprop, global-norm clip)."""
from __future__ import annotations

from typing import Iterable

import torch


def make_optimiser(params: Iterable[torch.nn.Parameter], name: str, lr: float, alpha: float = 0.99,
                   eps: float = 1e-5) -> torch.optim.Optimizer:
    """`adam`, or `rmsprop` with EPyMARL's smoothing constant and epsilon."""
    if name == "adam":
        return torch.optim.Adam(params, lr=lr)
    if name == "rmsprop":
        return torch.optim.RMSprop(params, lr=lr, alpha=alpha, eps=eps)
    raise ValueError(f"optimizer must be adam or rmsprop, got {name!r}")


def gradient_step(optimiser: torch.optim.Optimizer, loss: torch.Tensor, params: list[torch.nn.Parameter],
                  clip: float) -> float:
    """Backpropagate `loss`, clip the gradients' global norm to `clip`, step; returns the norm before clipping."""
    optimiser.zero_grad(set_to_none=True)
    loss.backward()
    norm = torch.nn.utils.clip_grad_norm_(params, clip)
    optimiser.step()
    return float(norm)
