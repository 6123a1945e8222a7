"""What the LBF and RWARE envs share: a `VecEnv` over N envs of a gymnasium grid-world package.

- Seeding: env i of the batch is seeded as the package's own `reset(seed=s_i)` would seed it, with
  `s_i = env_seeds(seed, n)[i]` (numpy `SeedSequence(seed)` spawned once per env), so a raw package env
  reset with `s_i` and given the same actions follows exactly the same trajectory.
- Sight ranges are whole numbers of grid cells (a cell is seen when its Chebyshev distance is <= d).
- `sync()` re-reads the package envs after a test (or a curious user) edited their state directly.
"""
from __future__ import annotations

from typing import Any, Sequence

import gymnasium as gym
import numpy as np

from smaclite_dsr.envs.base import VecEnv, check_sight_range


def env_seeds(seed: int | None, n_envs: int) -> list[int]:
    """The package seed of each env of a batch seeded with `seed` (fresh OS entropy when None)."""
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0):
        raise ValueError(f"seed must be a non-negative integer or None, got {seed!r}")
    root = np.random.SeedSequence(None if seed is None else int(seed))
    return [int(child.generate_state(1, np.uint64)[0]) for child in root.spawn(n_envs)]


class GridVecEnv(VecEnv):
    """N package envs in one process; subclasses build `self.envs` and call `_init_grid` last."""

    ACTION_NAMES: tuple[str, ...] = ()
    envs: list[gym.Env]

    def _init_grid(self, n_envs: int, sight_range: Any, seed: int | None, autoreset: bool) -> None:
        self._check_whole(sight_range)
        super().__init__(n_envs, sight_range, autoreset)
        self._seed(seed)

    def _check_whole(self, d: Any) -> None:
        arr = check_sight_range(d, self.max_sight_range, max_ndim=2)  # (envs, agents) for per-agent ranges
        if np.any(arr != np.round(arr)):
            raise ValueError(f"{self.name}: a sight range is a whole number of grid cells, got {d!r}")

    def _seed(self, seed: int | None) -> None:
        for env, s in zip(self.envs, env_seeds(seed, self.n_envs)):
            gym.Env.reset(env, seed=s)  # exactly the seeding step of the package's reset(seed=s)

    def reset(self, seed: int | None = None, sight_range: Any = None) -> tuple[np.ndarray, np.ndarray]:
        if sight_range is not None:
            self._check_whole(sight_range)
        return super().reset(seed=seed, sight_range=sight_range)

    def _set_sight(self, d: Any, env_ids: Sequence[int] | np.ndarray | None, per_agent: bool) -> None:
        self._check_whole(d)
        super()._set_sight(d, env_ids, per_agent)
        self._sight_changed()

    def _sight_changed(self) -> None:
        """Called after a sight range was set: the current observations may need building again."""

    def sync(self, env_ids: Sequence[int] | np.ndarray | None = None) -> None:
        """Recompute observations and action masks from the package envs' current state (after
        editing `self.envs[i]` directly, e.g. to build a test position)."""
        ids = range(self.n_envs) if env_ids is None else [int(i) for i in np.asarray(env_ids).reshape(-1)]
        for i in ids:
            self._sync_env(i)
        self._invalidate()

    def _sync_env(self, i: int) -> None:
        raise NotImplementedError

    def _compute_state(self) -> np.ndarray:
        # These envs have no full state: the state is the concatenation of all agents' observations.
        return self.get_obs().reshape(self.n_envs, self.state_dim).copy()

    def action_name(self, action: int) -> str:
        return self.ACTION_NAMES[action] if 0 <= action < len(self.ACTION_NAMES) else str(action)

    def render(self, env_id: int = 0) -> np.ndarray:
        """An RGB frame from the package's own renderer (needs pyglet and a display)."""
        try:
            return self.envs[env_id].render(mode="rgb_array")
        except ImportError as exc:
            raise NotImplementedError(f"{self.name}: rendering uses the package's pyglet renderer, which is "
                                      f"not available here ({exc})") from None

    def close(self) -> None:
        for env in self.envs:
            env.close()
        super().close()

    def extra_env_info(self) -> dict:
        return {"kind": self.scenario.kind}
