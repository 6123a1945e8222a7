"""Multi-Robot Warehouse: N `rware` (2.0) envs behind the package's `VecEnv` interface.

Spec sheet:

- Agents: `n_agents` robots; actions 5 (NOOP, FORWARD, LEFT, RIGHT, TOGGLE_LOAD), all always
  available (the package exposes no validity; an impossible move leaves the robot where it is).
- Observation: rware's flattened vector at sensor range R = `max_sight_range` (an env option,
  default the scenario's d, or the requested d where that is larger), length `8 + 7 (2R+1)^2`:
  self (x, y, carrying, direction one-hot (4), on_highway), then for each cell of the (2R+1)^2 window,
  row-major over (dy, dx): has_agent, agent direction one-hot (4), has_shelf, shelf_requested.
- Sight range d <= R: rware's `sensor_range` cannot change on a built env (its vector length is fixed
  at construction), so the env is built at R and every cell with Chebyshev distance > d is masked to
  0, all seven values (the paper's appendix A.2); the length never depends on d. With d = R the
  observation is exactly the package's; for d < R the centre (2d+1)^2 cells are exactly what an env
  built with `sensor_range=d` observes (the dynamics do not depend on the sensor range). Each agent
  is masked at its own range (`set_agent_sight_ranges`). A masked cell
  differs from an empty seen one, and from one off the map, whose direction slot is UP (1, 0, 0, 0)
  in rware's encoding.
- State: the concatenation of all agents' (masked) observations. Reward: the sum of the robots'
  rewards (+1 per delivery with `reward_type: individual`). rware has no terminal state: an episode
  always ends at `episode_limit` steps (rware's `max_steps`), or after `max_inactivity_steps` without
  a delivery if set, and both are reported as `episode_limit=True` (truncations).
"""
from __future__ import annotations

from typing import Any

import numpy as np
from rware.warehouse import Action, Warehouse

from smaclite_dsr.envs.base import check_sight_range
from smaclite_dsr.envs.gridworld import GridVecEnv
from smaclite_dsr.scenario.grid import RWAREScenario, check_rware_cells

SELF_FEATURES = 8
"""x, y, carrying_shelf, direction one-hot (4), on_highway."""
CELL_FEATURES = 7
"""has_agent, direction one-hot (4), has_shelf, shelf_requested (no message bits)."""


def obs_length(sensor_range: int) -> int:
    return SELF_FEATURES + CELL_FEATURES * (2 * sensor_range + 1) ** 2


def sight_masks(sensor_range: int) -> np.ndarray:
    """(R + 1, obs_length(R)) float32: row d keeps the self features and the cells within Chebyshev
    distance d of the agent, and zeroes the rest (row 0 is unused)."""
    r = sensor_range
    offsets = np.arange(-r, r + 1)
    cheb = np.maximum(np.abs(offsets)[:, None], np.abs(offsets)[None, :]).reshape(-1)  # row-major (dy, dx)
    d = np.arange(r + 1)[:, None]
    cells = np.repeat(cheb[None, :] <= d, CELL_FEATURES, axis=1)
    return np.concatenate([np.ones((r + 1, SELF_FEATURES), dtype=bool), cells], axis=1).astype(np.float32)


class RWAREVecEnv(GridVecEnv):
    OPTIONS: tuple[str, ...] = ("max_sight_range",)
    ACTION_NAMES = tuple(a.name for a in Action)

    def __init__(self, scenario: RWAREScenario, n_envs: int = 1, sight_range: Any = None, seed: int | None = None,
                 autoreset: bool = True, max_sight_range: int | None = None):
        self.scenario = scenario
        self.name = scenario.name
        d = scenario.sight_range if sight_range is None else sight_range
        largest = max(scenario.grid_size)  # from any cell, this range sees the whole warehouse
        if max_sight_range is None:
            max_sight_range = max(scenario.sight_range, float(np.max(check_sight_range(d, largest))))
        if (isinstance(max_sight_range, bool) or not isinstance(max_sight_range, (int, float, np.number))
                or not 1 <= max_sight_range <= largest or max_sight_range != int(max_sight_range)):
            raise ValueError(f"{self.name}: max_sight_range must be a whole number of grid cells in 1..{largest} "
                             f"(the largest side of the {'x'.join(map(str, scenario.grid_size))} warehouse sees "
                             f"all of it), got {max_sight_range!r}")
        self.sensor_range = int(max_sight_range)
        too_many = check_rware_cells(scenario.n_agents, self.sensor_range)
        if too_many is not None:
            raise ValueError(f"{self.name}: max_sight_range (the sensor range the env is built at: the larger of "
                             f"the scenario's and the sight range asked for) {self.sensor_range}: {too_many}")
        self.n_agents = scenario.n_agents
        self.n_actions = len(Action)
        self.obs_dim = obs_length(self.sensor_range)
        self.state_dim = self.n_agents * self.obs_dim
        self.episode_limit = scenario.episode_limit
        self.max_sight_range = float(self.sensor_range)
        self.return_scale = scenario.return_scale
        kwargs = scenario.package_kwargs(sensor_range=self.sensor_range)
        self.envs = [Warehouse(**kwargs) for _ in range(n_envs)]
        self._init_grid(n_envs, d, seed, autoreset)
        if self.envs[0].observation_space[0].shape != (self.obs_dim,):  # the layout this module assumes
            raise RuntimeError(f"rware's observation length {self.envs[0].observation_space[0].shape} is not "
                               f"8 + 7(2R+1)^2 = {self.obs_dim}: unsupported rware version")
        self._masks = sight_masks(self.sensor_range)
        self._raw = np.zeros((self.n_envs, self.n_agents, self.obs_dim), dtype=np.float32)

    def _reset_envs(self, env_ids: np.ndarray) -> None:
        for i in env_ids.tolist():
            nobs, _ = self.envs[i].reset()
            self._raw[i] = nobs

    def _step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[dict]]:
        acts = actions.tolist()
        rewards = np.zeros(self.n_envs)
        terminated = np.zeros(self.n_envs, dtype=bool)
        infos: list[dict] = [{} for _ in range(self.n_envs)]
        for i, env in enumerate(self.envs):
            nobs, rew, done, _, _ = env.step(acts[i])
            self._raw[i] = nobs
            rewards[i] = sum(rew)
            if done:
                terminated[i] = True
                infos[i]["episode_limit"] = True  # rware has no terminal state: every end is a time limit
        return rewards, terminated, infos

    def _compute_obs(self) -> np.ndarray:
        sight = self._sight.astype(np.int64)
        if np.all(sight == self.sensor_range):
            return self._raw.copy()
        return self._raw * self._masks[sight]  # (E, A) ranges pick (E, A, obs_dim) masks: each agent its own

    def _compute_avail(self) -> np.ndarray:
        return np.ones((self.n_envs, self.n_agents, self.n_actions), dtype=np.int8)

    def _sync_env(self, i: int) -> None:
        env = self.envs[i]
        env._recalc_grid()
        self._raw[i] = [env._make_obs(agent) for agent in env.agents]

    def extra_env_info(self) -> dict:
        return {**super().extra_env_info(), "grid_size": self.scenario.grid_size, "sensor_range": self.sensor_range}
