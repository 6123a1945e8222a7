"""Gymnasium ids that carry the setting in their name, as the paper names its rows, so that gymma's
`env_args.key` is all an EPyMARL user sets (sacred rejects other env_args without `--force`):

    smaclite_dsr/8m_vs_9m-21s-v0                 8m_vs_9m at the fixed sight range d = 21
    smaclite_dsr/lbf-10x10-4p-4f-coop-10s-v0     LBF at d = 10
    smaclite_dsr/8m_vs_9m-dsr21-v0               8m_vs_9m whose env chooses each episode's d itself:
                                                 DSR's SW-UCB over the paper's set {3, 6, ..., 21}

Which d get ids: the paper's set for the scenario's kind (section 4.1), up to what the env can serve:
combat and dynamic-team maps 3, 6, ..., 21; LBF 2, 4, ..., 10 (up to the field's side: 8 on an 8x8
field); RWARE 1, ..., 5. A `-dsr<d>` id exists for every such d but the smallest, over the paper's
set ending at d. Every id registers its scenario's episode limit as `max_episode_steps`.

This module sits above `envs` and `sight` (it imports both, nothing above them): DSR here lives in the
environment, where a framework that knows nothing of sight ranges can use it.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from smaclite_dsr.envs.gymnasium_env import ID_PREFIX, GymnasiumEnv, register_id, shipped_scenarios
from smaclite_dsr.sight import SlidingWindowUCB
from smaclite_dsr.sight.base import check_ranges
from smaclite_dsr.sight.registry import DEFAULT_UCB_C, DEFAULT_UCB_WINDOW
from smaclite_dsr.sight.spec import PAPER_LARGEST, paper_set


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
        self.controller = SlidingWindowUCB(ranges, c=ucb_c, window=ucb_window, return_scale=self.env.vec.return_scale)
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


def register_ids() -> None:
    """Register `<scenario>-<d>s-v0` and `<scenario>-dsr<d>-v0` for every shipped scenario."""
    fixed, choosing = f"{GymnasiumEnv.__module__}:GymnasiumEnv", f"{__name__}:SightChoosingEnv"
    for name, facts in shipped_scenarios().items():
        largest = PAPER_LARGEST[facts.kind] if facts.field_side is None else min(PAPER_LARGEST[facts.kind],
                                                                                 facts.field_side)
        grid = paper_set(facts.kind, largest)
        for d in grid:
            register_id(f"{ID_PREFIX}{name}-{d:g}s-v0", fixed, {"scenario": name, "sight_range": d},
                        facts.episode_limit)
        for d in grid[1:]:
            register_id(f"{ID_PREFIX}{name}-dsr{d:g}-v0", choosing,
                     {"scenario": name, "ranges": list(paper_set(facts.kind, d))}, facts.episode_limit)
