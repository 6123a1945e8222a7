"""A gymnasium `Env` over any scenario of the package, registered so that EPyMARL's `gymma` wrapper (and
any framework that takes a gymnasium id) runs it unchanged:

  gymnasium.make("smaclite_dsr:smaclite_dsr/3s5z-v0", sight_range=6)
  python src/main.py --config=qmix --env-config=gymma with env_args.key="smaclite_dsr:smaclite_dsr/3s5z-v0" \
      env_args.time_limit=150

Every shipped scenario is `smaclite_dsr/<name>-v0`, registered with its episode limit as
`max_episode_steps`, as are the ids that name a sight range or DSR (`8m_vs_9m-21s-v0`,
`8m_vs_9m-dsr21-v0`); `smaclite_dsr/scenario-v0` takes the scenario as a make-kwarg
(`scenario="path/to/map.yaml"`). `smaclite_dsr.gymnasium_ids` registers them all without importing
this module. Other make-kwargs go to `make_env`: `sight_range`, `seed`, env options (`state`,
`attack_requires_sight`, `split`, ...) and scenario field overrides (`episode_limit=50`; one above an
id's registered limit is refused, as gymnasium's TimeLimit would cut the episodes there: make
`smaclite_dsr/scenario-v0`, which has none, with `scenario=<name>, episode_limit=N`).

The contract (the one gymma relies on): `action_space` is a `Tuple` of `Discrete`, `observation_space`
a `Tuple` of `Box`, one per agent; `reset(seed=, options=)` returns (tuple of per-agent observations,
info); `step(actions)` takes one int per agent and returns (observations, team reward as a float,
terminated, truncated, info). Reaching the scenario's episode limit is a truncation (`truncated=True`,
`info["episode_limit"] = True`, so EPyMARL bootstraps through it). `env.unwrapped` has `n_agents`,
`seed(seed)` (applied at the next reset), `get_obs()`, `get_state()` and `get_avail_actions()`. It has
no `state_size`: gymma would take that as the size of its own state, which it always builds by
concatenating the observations (this package's default `state: concat_obs`); `state_dim` is the size
of `get_state()`.

The info holds only scalars (`battle_won`, `dead_allies`, `dead_enemies`, `episode_limit`, ...), since
EPyMARL adds up every value of an episode's last info as a statistic, and that last info may come from
a step a wrapper's time limit cut (gymma's default `time_limit` is 100). With the make-kwarg
`action_mask_in_info=True`, the info of `reset` and of every step that does not end the episode also
holds `action_mask` ((n_agents, n_actions) int8, the actions available at the next step).

Unavailable actions. Frameworks that ignore masks (gymma treats every action as available) will pick
impossible orders, so the env does not reject them: an unavailable action is replaced by the agent's
lowest-numbered available action, which is the no-op where the no-op is available (dead or padded
combat agents, LBF's NONE, as lbforaging itself treats an invalid action) and otherwise stop (a live
combat unit: like an SC2 unit given an impossible command, it does not carry the order out).
Frameworks that mask read `info["action_mask"]` (with `action_mask_in_info=True`) or call
`get_avail_actions()`.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from smaclite_dsr.envs.base import check_seed, reset_options
from smaclite_dsr.envs.factory import make_env
from smaclite_dsr.envs.single_env import SingleEnv

OBS_BOUND = np.float32(1e6)
"""Observation boxes are (-1e6, 1e6): features are bounded, but not by one shared constant."""


class GymnasiumEnv(gymnasium.Env):
    """One env of a scenario with gymnasium's API and per-agent Tuple spaces (see the module docstring)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 8}

    def __init__(self, scenario: str | Path | None = None, sight_range: Any = None, seed: int | None = None,
                 render_mode: str | None = None, action_mask_in_info: bool = False,
                 registered_limit: int | None = None, **kwargs: Any):
        if scenario is None:
            raise TypeError("smaclite_dsr/scenario-v0 needs the scenario as a make-kwarg: "
                            "gymnasium.make('smaclite_dsr/scenario-v0', scenario='path/to/map.yaml')")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        if not isinstance(action_mask_in_info, (bool, np.bool_)):
            raise ValueError(f"action_mask_in_info must be True or False, got {action_mask_in_info!r}")
        self.action_mask_in_info = bool(action_mask_in_info)
        self.env: SingleEnv = make_env(scenario, sight_range=sight_range, seed=seed, **kwargs)
        vec = self.env.vec
        self.render_mode = render_mode
        self.n_agents = vec.n_agents
        self.n_actions = vec.n_actions
        self.obs_dim = vec.obs_dim
        self.state_dim = vec.state_dim
        self.episode_limit = vec.episode_limit
        if registered_limit is not None and self.episode_limit > registered_limit:
            self.env.close()
            raise ValueError(f"episode_limit={self.episode_limit} is above this id's time limit of {registered_limit} "
                             "steps (its max_episode_steps), where gymnasium's TimeLimit would cut every episode "
                             "without the episode_limit flag; for longer episodes make 'smaclite_dsr/scenario-v0' "
                             f"with scenario={str(scenario)!r}, episode_limit={self.episode_limit} (no registered "
                             "limit)")
        self.observation_space = spaces.Tuple(
            [spaces.Box(-OBS_BOUND, OBS_BOUND, (vec.obs_dim,), np.float32) for _ in range(vec.n_agents)])
        self.action_space = spaces.Tuple([spaces.Discrete(vec.n_actions) for _ in range(vec.n_agents)])
        self._pending_seed: int | None = None
        self._over = True

    # ----- gymnasium's API -------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode; `options={"sight_range": d}` sets d from this episode on."""
        if seed is None:
            seed = self._pending_seed
        self._pending_seed = None
        super().reset(seed=check_seed(seed))  # the package's ValueError, not gymnasium's own error
        self.env.reset(seed=seed, sight_range=reset_options(options))
        self._over = False
        info = {"action_mask": self.get_avail_actions().copy()} if self.action_mask_in_info else {}
        return self._observations(), info

    def step(self, actions):
        if self._over:
            raise RuntimeError("the episode is over (or has not started): call reset() first")
        reward, done, info = self.env.step(self._playable(actions))
        timeout = bool(info.get("episode_limit", False))
        out = {k: v for k, v in info.items() if isinstance(v, (bool, int, float, np.number, np.bool_))}
        if done:
            self._over = True
        elif self.action_mask_in_info:
            out["action_mask"] = self.get_avail_actions().copy()
        return self._observations(), float(reward), done and not timeout, done and timeout, out

    def render(self):
        self.env.vec._check_open()  # a closed env says so, whatever the render mode
        if self.render_mode is None:
            return None
        return self.env.render()

    def close(self):
        self.env.close()

    # ----- what frameworks read from env.unwrapped --------------------------------------------------
    def seed(self, seed: int | None = None) -> None:
        """Seed the episodes from the next reset on (gymma calls `env.unwrapped.seed(seed)`)."""
        self._pending_seed = check_seed(seed)

    def get_obs(self) -> np.ndarray:
        return self.env.get_obs()

    def get_state(self) -> np.ndarray:
        return self.env.get_state()

    def get_avail_actions(self) -> np.ndarray:
        return self.env.get_avail_actions()

    def get_env_info(self) -> dict:
        return self.env.get_env_info()

    @property
    def sight_range(self) -> float:
        return self.env.sight_range

    def set_sight_range(self, d: float) -> None:
        self.env.set_sight_range(d)

    # ----- helpers ---------------------------------------------------------------------------------
    def _observations(self) -> tuple[np.ndarray, ...]:
        return tuple(self.env.get_obs().copy())

    def _playable(self, actions) -> np.ndarray:
        """The agents' actions with each unavailable one replaced by the agent's lowest available action."""
        try:
            given = list(actions)
        except TypeError:
            raise ValueError(f"expected {self.n_agents} integer actions (one per agent), got {actions!r}") from None
        if len(given) != self.n_agents:
            raise ValueError(f"expected {self.n_agents} actions (one per agent), got {len(given)}")
        for agent, a in enumerate(given):  # as the SMAC-style env: 1.5 is not action 1, nor True action 1
            if isinstance(a, np.ndarray) and a.ndim == 0:
                a = a[()]
            if isinstance(a, (bool, np.bool_)) or not isinstance(a, (int, np.integer)):
                raise ValueError(f"agent {agent}: expected an integer action in 0..{self.n_actions - 1}, got "
                                 f"{a!r} ({type(a).__name__})")
        given = [int(a) for a in given]  # Python ints: a huge action is shown as given, not wrapped
        for agent, a in enumerate(given):
            if not 0 <= a < self.n_actions:
                raise ValueError(f"agent {agent}: action {a} is out of range 0..{self.n_actions - 1}")
        acts = np.asarray(given, dtype=np.int64)
        avail = self.get_avail_actions()
        blocked = avail[np.arange(self.n_agents), acts] == 0
        if blocked.any():
            acts[blocked] = avail[blocked].argmax(axis=1)
        return acts
