"""`RunningMeanStd`: EPyMARL's running mean and variance (parallel Welford update), for reward
standardisation (`standardise_rewards`)."""
from __future__ import annotations

import torch


class RunningMeanStd:
    def __init__(self, epsilon: float = 1e-4, device: torch.device | str = "cpu"):
        self.mean = torch.zeros((), dtype=torch.float64, device=device)
        self.var = torch.ones((), dtype=torch.float64, device=device)
        self.count = float(epsilon)

    def update(self, values: torch.Tensor) -> None:
        x = values.reshape(-1).to(torch.float64)
        batch_mean = x.mean()
        batch_var = x.var() if x.numel() > 1 else torch.zeros_like(batch_mean)
        n = x.numel()
        delta = batch_mean - self.mean
        total = self.count + n
        self.mean = self.mean + delta * n / total
        m2 = self.var * self.count + batch_var * n + delta.square() * self.count * n / total
        self.var = m2 / total
        self.count = total

    def normalise(self, values: torch.Tensor) -> torch.Tensor:
        """(x - mean) / std, as EPyMARL (mean subtracted); std floored at 1e-8."""
        std = self.var.clamp_min(1e-16).sqrt()
        return ((values - self.mean) / std).to(values.dtype)

    def state_dict(self) -> dict:
        return {"mean": float(self.mean), "var": float(self.var), "count": self.count}

    def load_state_dict(self, state: dict) -> None:
        self.mean = torch.tensor(state["mean"], dtype=torch.float64, device=self.mean.device)
        self.var = torch.tensor(state["var"], dtype=torch.float64, device=self.var.device)
        self.count = float(state["count"])
