"""The env behind the `<scenario>-dsr<d>-v0` gymnasium ids: it chooses each episode's sight range itself,
with DSR's sliding-window UCB, so that a framework that knows nothing of sight ranges (EPyMARL's gymma)
runs DSR unchanged. It sits above `envs` and `sight` (it imports both, nothing above them).
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from smaclite_dsr.envs.gymnasium_env import GymnasiumEnv
from smaclite_dsr.sight import SlidingWindowUCB
from smaclite_dsr.sight.base import check_ranges
from smaclite_dsr.sight.registry import DEFAULT_UCB_C, DEFAULT_UCB_WINDOW


def dsr_controller(ranges: Sequence[float], return_scale: float, ucb_c: float = DEFAULT_UCB_C,
                   ucb_window: int = DEFAULT_UCB_WINDOW) -> SlidingWindowUCB:
    """The controller of an env that runs DSR itself (this env, and the TorchRL env of the BenchMARL
    tasks in `smaclite_dsr.adapters.benchmarl_task`): SW-UCB over `ranges` on returns divided by the scenario's
    `return_scale`, with the package's DSR constants."""
    return SlidingWindowUCB(check_ranges(ranges), c=ucb_c, window=ucb_window, return_scale=return_scale)


class SightChoosingEnv(GymnasiumEnv):
    """A `GymnasiumEnv` that chooses its own sight range at every reset: DSR's sliding-window UCB
    (equation (3) of the paper) over `ranges`, told the return of each of this env's finished episodes
    (divided by the scenario's `return_scale`, as in the package's DSR).

    An episode is finished when the env ends it or, when a wrapper cut it (a time limit), at the next
    reset, with the return it had. `reset(options={"sight_range": d})` plays one episode at d outside
    the controller (an evaluation episode; `controller.best()` is DSR's evaluation range). Every info
    holds `sight_range`, the episode's d, so EPyMARL logs `sight_range_mean` (and `test_sight_range_mean`).
    The observation size does not depend on d: the env is built at the largest range of the set.
    """

    def __init__(self, scenario: str | Path | None = None, ranges: Sequence[float] = (),
                 ucb_c: float = DEFAULT_UCB_C, ucb_window: int = DEFAULT_UCB_WINDOW, **kwargs: Any):
        if "sight_range" in kwargs:
            raise TypeError("the env chooses its sight range itself: give `ranges` (the set DSR chooses from), "
                            "not `sight_range`")
        ranges = check_ranges(ranges)
        super().__init__(scenario, sight_range=max(ranges), **kwargs)
        self.controller = dsr_controller(ranges, self.env.vec.return_scale, ucb_c, ucb_window)
        self._d = float(max(ranges))
        self._return = 0.0
        self._steps = 0
        self._told = True
        """Whether the current episode goes to the controller (not one played at a given d)."""
        self._t_env = 0

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self._report()
        options = dict(options or {})
        self._told = "sight_range" not in options
        if self._told:
            options["sight_range"] = self.controller.select(self._t_env)
        obs, info = super().reset(seed=seed, options=options)
        self._d = self.sight_range
        info["sight_range"] = self._d
        return obs, info

    def step(self, actions):
        obs, reward, terminated, truncated, info = super().step(actions)
        self._return += reward
        self._steps += 1
        self._t_env += 1
        info["sight_range"] = self._d
        if terminated or truncated:
            self._report()
        return obs, reward, terminated, truncated, info

    def _report(self) -> None:
        """Tell the controller the return of the episode just played (once; none for an episode of no step)."""
        if self._steps and self._told:
            self.controller.update(self._d, self._return)
        self._return, self._steps = 0.0, 0
