"""SMAC's single-environment API over a one-env `VecEnv`: what SMAC's and SMAClite's users call
(`reset`, `step`, `get_obs_agent`, `get_avail_agent_actions`, `get_env_info`, ...), and what the
PettingZoo and gymnasium adapters wrap."""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from smaclite_dsr.envs.base import VecEnv


class SingleEnv:
    """SMAC's single-environment API (`reset() -> (obs, state)`, `step(actions) -> (reward, terminated,
    info)`) over a one-env `VecEnv` without automatic reset."""

    def __init__(self, vec: VecEnv):
        if vec.n_envs != 1 or vec.autoreset:
            raise ValueError("SingleEnv wraps a VecEnv with n_envs=1 and autoreset=False")
        self.vec = vec
        self.n_agents = vec.n_agents
        self.n_actions = vec.n_actions
        self.episode_limit = vec.episode_limit
        self.max_sight_range = vec.max_sight_range
        self.name = vec.name

    def reset(self, seed: int | None = None, sight_range: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        obs, state = self.vec.reset(seed=seed, sight_range=sight_range)
        return obs[0], state[0]

    def step(self, actions: Any) -> tuple[float, bool, dict]:
        acts = np.asarray(actions) if not isinstance(actions, np.ndarray) else actions
        if acts.ndim != 1:
            raise ValueError(f"expected {self.n_agents} actions (one per agent), got shape {acts.shape}")
        # anything but plain ints goes on as given, so that an error shows the values as given
        rewards, terminated, infos = self.vec.step(acts[None] if acts.dtype.kind in "iu" else [actions])
        return float(rewards[0]), bool(terminated[0]), infos[0]

    def get_obs(self) -> np.ndarray:
        return self.vec.get_obs()[0]

    def _agent(self, agent_id: Any) -> int:
        """An agent index in 0..n_agents-1 (a negative one would silently address an agent from the end)."""
        if isinstance(agent_id, (bool, np.bool_)) or not isinstance(agent_id, (int, np.integer)) \
                or not 0 <= agent_id < self.n_agents:
            raise ValueError(f"agent_id must be an integer in 0..{self.n_agents - 1}, got {agent_id!r}")
        return int(agent_id)

    def get_obs_agent(self, agent_id: int) -> np.ndarray:
        return self.get_obs()[self._agent(agent_id)]

    def get_state(self) -> np.ndarray:
        return self.vec.get_state()[0]

    def get_avail_actions(self) -> np.ndarray:
        return self.vec.get_avail_actions()[0]

    def get_avail_agent_actions(self, agent_id: int) -> np.ndarray:
        return self.get_avail_actions()[self._agent(agent_id)]

    def get_obs_size(self) -> int:
        return self.vec.obs_dim

    def get_state_size(self) -> int:
        return self.vec.state_dim

    def get_total_actions(self) -> int:
        return self.n_actions

    def get_env_info(self) -> dict:
        return self.vec.get_env_info()

    @property
    def sight_range(self) -> float:
        return float(self.vec.sight_range[0])

    def set_sight_range(self, d: float) -> None:
        self.vec.set_sight_range(d)

    @property
    def sight_ranges(self) -> np.ndarray:
        """Each agent's sight range, shape (n_agents,)."""
        return self.vec.sight_ranges[0]

    def set_agent_sight_ranges(self, d: Sequence[float]) -> None:
        """One sight range per agent."""
        self.vec.set_agent_sight_ranges(d)

    def render(self) -> np.ndarray:
        self.vec._check_open()
        return self.vec.render(0)

    def close(self) -> None:
        self.vec.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
