"""The bootstrap value of the Q-learning family's TD target: max over available actions of the
target network's Q at the next step, with the action picked by the live network under double
Q-learning (van Hasselt et al.; EPyMARL's `double_q`)."""
from __future__ import annotations

import torch

UNAVAILABLE = -9999999.0
"""Q-value given to unavailable actions before an argmax (EPyMARL's constant)."""


def bootstrap_values(live_next: torch.Tensor, target_next: torch.Tensor, avail_next: torch.Tensor,
                     double_q: bool) -> torch.Tensor:
    """[..., n_actions] Q-values of the live and target networks at t+1, and the available actions
    there -> [...] the target network's value of the chosen action."""
    if double_q:
        best = live_next.detach().masked_fill(~avail_next, UNAVAILABLE).argmax(-1, keepdim=True)
        return target_next.gather(-1, best).squeeze(-1)
    return target_next.masked_fill(~avail_next, UNAVAILABLE).max(-1).values
