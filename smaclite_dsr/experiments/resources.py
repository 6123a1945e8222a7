"""What one task of a sweep is given: CPUs and GPUs (`sweep --cpus-per-run N --gpus-per-run G`).

On Ray they are the task's resource request (`ray_options`), so Ray places it on a node that has them
free; on either backend they decide how the run trains (`apply`): as many torch threads as CPUs given,
and `cuda` where a GPU is given (Ray makes the task's own GPUs the only ones it sees, so `cuda` is
its GPU). A task is one run today; a task that trains several runs in one process asks, as one task,
for the share its runs need, through the same two calls.
"""
from __future__ import annotations

from dataclasses import dataclass

from smaclite_dsr.train.config import replace
from smaclite_dsr.validate import ConfigError

RETRIES = 2
"""Ray's retries of a task whose worker or node died (each retry continues from the run's checkpoint)."""


@dataclass(frozen=True)
class RunResources:
    cpus: int = 1
    """CPUs a task is given: its Ray `num_cpus`, and its torch threads."""
    gpus: float = 0.0
    """GPUs a task is given: its Ray `num_gpus` (a fraction shares one GPU between tasks); above 0 it trains
    on cuda."""

    def __post_init__(self) -> None:
        if isinstance(self.cpus, bool) or not isinstance(self.cpus, int) or self.cpus < 1:
            raise ConfigError(f"--cpus-per-run: expected a positive whole number of CPUs, got {self.cpus!r}")
        if not self.gpus >= 0 or (self.gpus > 1 and self.gpus != int(self.gpus)):
            raise ConfigError(f"--gpus-per-run: expected 0, a fraction of one GPU or a whole number of GPUs, "
                              f"got {self.gpus!r}")

    def ray_options(self) -> dict[str, float]:
        """The task's request, as `ray.remote(...).options(**...)` takes it."""
        return {"num_cpus": self.cpus, "num_gpus": self.gpus}

    def apply(self, cfg):
        """The run's config as it trains with these resources: `torch_threads` = CPUs given, and the device
        `cuda` where a GPU is given (otherwise the config's own device). A resumed run takes the resources
        of the task that resumes it (its continuation is exact where they are the ones it had)."""
        return replace(cfg, torch_threads=self.cpus, device="cuda" if self.gpus > 0 else cfg.device)

    def describe(self) -> str:
        gpus = f", {self.gpus:g} GPU" if self.gpus else ""
        return f"{self.cpus} CPU{'s' if self.cpus != 1 else ''}{gpus} a run"
