"""A PettingZoo `ParallelEnv` over any `SingleEnv` of the package.

Observations are dicts `{"observation": float32 vector, "action_mask": int8 vector}` (PettingZoo's
convention for masked actions); every agent gets the team reward; agents stay in `agents` until the
episode ends (dead combat units can only take the no-op), then all leave together, with a timeout
reported as truncation. `state()` is the env's state; `reset(options={"sight_range": d})` sets d.
"""
from __future__ import annotations

import functools

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from smaclite_dsr.envs.base import reset_options
from smaclite_dsr.envs.single_env import SingleEnv


class PettingZooEnv(ParallelEnv):
    metadata = {"render_modes": ["rgb_array"], "name": "smaclite_dsr", "is_parallelizable": True}

    def __init__(self, env: SingleEnv, render_mode: str | None = None):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.env = env
        self.render_mode = render_mode
        self.possible_agents = [f"agent_{i}" for i in range(env.n_agents)]
        self.agents: list[str] = []
        vec = env.vec
        bound = np.float32(1e6)
        self._obs_space = spaces.Dict({
            "observation": spaces.Box(-bound, bound, (vec.obs_dim,), np.float32),
            "action_mask": spaces.Box(0, 1, (vec.n_actions,), np.int8),
        })
        self.state_space = spaces.Box(-bound, bound, (vec.state_dim,), np.float32)
        self._act_space = spaces.Discrete(vec.n_actions)
        self.metadata = {**self.metadata, "name": vec.name}

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent: str) -> spaces.Space:
        return self._obs_space

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent: str) -> spaces.Space:
        return self._act_space

    def _observations(self) -> dict:
        obs, avail = self.env.get_obs(), self.env.get_avail_actions()
        return {a: {"observation": obs[i], "action_mask": avail[i].astype(np.int8)}
                for i, a in enumerate(self.possible_agents)}

    def reset(self, seed: int | None = None, options: dict | None = None):
        self.env.reset(seed=seed, sight_range=reset_options(options, strict=False))
        self.agents = list(self.possible_agents)
        return self._observations(), {a: {} for a in self.agents}

    def step(self, actions: dict):
        reward, terminated, info = self.env.step(self._check_actions(actions))
        obs = self._observations()
        timeout = bool(info.get("episode_limit", False))
        agents = self.agents
        rewards = {a: reward for a in agents}
        terms = {a: terminated and not timeout for a in agents}
        truncs = {a: terminated and timeout for a in agents}
        infos = {a: {k: v for k, v in info.items() if not k.startswith("final_")} for a in agents}
        if terminated:
            self.agents = []
        return obs, rewards, terms, truncs, infos

    def _check_actions(self, actions: dict) -> np.ndarray:
        """One integer action per live agent, keyed by agent name; nothing else is accepted (a float or
        a string is refused, not cut or parsed; availability is checked by the env)."""
        if not self.agents:
            raise RuntimeError("no agent is live: call reset() (the episode is over or has not started)")
        if not isinstance(actions, dict):
            raise ValueError(f"actions must be a dict of agent name -> action, got {type(actions).__name__}")
        extra = [a for a in actions if a not in self.agents]
        if extra:
            raise ValueError(f"actions for unknown or inactive agents {extra}; agents: {self.agents}")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"missing actions for {missing}")
        acts = np.zeros(len(self.possible_agents), dtype=np.int64)
        for i, agent in enumerate(self.possible_agents):
            a = actions[agent]
            if isinstance(a, np.ndarray) and a.shape == ():
                a = a[()]
            if (isinstance(a, (bool, np.bool_)) or not isinstance(a, (int, np.integer))
                    or not 0 <= a < self._act_space.n):
                raise ValueError(f"{agent}: an action is an integer in 0..{self._act_space.n - 1}, got {a!r}")
            acts[i] = a
        return acts

    def state(self) -> np.ndarray:
        return self.env.get_state()

    def render(self):
        self.env.vec._check_open()  # a closed env says so, whatever the render mode
        if self.render_mode is None:
            return None
        return self.env.render()

    def close(self):
        self.env.close()
