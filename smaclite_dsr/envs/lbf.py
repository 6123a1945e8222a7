"""Level-Based Foraging: N `lbforaging` (2.0) envs behind the package's `VecEnv` interface.

Spec sheet (the package's vector observation, unchanged):

- Agents: `players`; actions 6 (NONE, NORTH, SOUTH, WEST, EAST, LOAD); the avail mask is the
  package's own `_valid_actions` (a move into a wall, food or the border, or a LOAD with no adjacent
  food, is unavailable), or, with the scenario's `avail_actions: all`, every action, as EPyMARL's
  gym wrapper reports them; the package then turns an invalid action into NONE.
- Observation (length `3 * max_num_food + 3 * players`, never dependent on d): for each food slot
  (row, col, level), then for each player slot (row, col, level), self first, then the other *visible*
  players in index order. Out-of-sight objects take the package's default (-1, -1, 0).
- Sight range d is lbforaging's `sight`, a plain attribute read whenever the package builds an
  observation, so d changes between (or within) episodes without rebuilding anything; with d equal
  to the package's `sight` the observation is exactly the package's. With one range per agent
  (`set_agent_sight_ranges`) each agent's observation is the package's at its own range. Quirks of the package, kept
  because the published numbers come from it:
  * coordinates are relative to the agent's view window clipped at the border
    (`pos - centre + min(d, centre)` per axis), so d changes their meaning, not only their masking;
    with d >= side - 1 they are absolute;
  * players are tested as "window coordinates in [0, 2d]", so near a border an agent sees other
    players up to 2d cells away along the clipped axis (food uses the clipped window and is exact);
  * `reset()` does not clear the previous episode's player positions before placing the new ones,
    so an episode's start depends on the one before. A reseed (`reset(seed=k)` or the constructor's
    `seed`) clears them, so that `reset(seed=k)` always gives the episode of a fresh env reset with
    the same seed; automatic resets keep the package's behaviour.
- State: the concatenation of all agents' observations. Reward: the sum of the players' normalised
  rewards (an episode's return lies in [0, 1]). An episode ends when all food is eaten (terminal)
  or at `episode_limit` steps (the package's `max_episode_steps`), reported as `episode_limit=True`.
"""
from __future__ import annotations

from typing import Any

import numpy as np
from lbforaging.foraging.environment import Action, ForagingEnv

from smaclite_dsr.envs.base import check_sight_range
from smaclite_dsr.envs.gridworld import GridVecEnv
from smaclite_dsr.scenario.grid import LBFScenario

_ACTION_BIT = {a: 1 << a.value for a in Action}
_AVAIL_OF_BITS = ((np.arange(1 << len(Action))[:, None] >> np.arange(len(Action))) & 1).astype(np.int8)
"""Row b: the avail mask of the set of actions whose bits make b."""


class LBFVecEnv(GridVecEnv):
    OPTIONS: tuple[str, ...] = ()
    ACTION_NAMES = tuple(a.name for a in Action)

    def __init__(self, scenario: LBFScenario, n_envs: int = 1, sight_range: Any = None, seed: int | None = None,
                 autoreset: bool = True):
        self.scenario = scenario
        self.name = scenario.name
        self.n_agents = scenario.players
        self.n_actions = len(Action)
        self.obs_dim = 3 * scenario.max_num_food + 3 * scenario.players
        self.state_dim = self.n_agents * self.obs_dim
        self.episode_limit = scenario.episode_limit
        # With d >= the largest side every cell is seen and the observation no longer changes.
        self.max_sight_range = float(max(scenario.field_size))
        self.return_scale = scenario.return_scale
        d = scenario.sight_range if sight_range is None else sight_range
        kwargs = scenario.package_kwargs(sight=int(np.max(check_sight_range(d, self.max_sight_range))))
        self.envs = [ForagingEnv(**kwargs) for _ in range(n_envs)]
        self._init_grid(n_envs, d, seed, autoreset)
        self._raw = np.zeros((self.n_envs, self.n_agents, self.obs_dim), dtype=np.float32)
        self._raw_sight = np.full((self.n_envs, self.n_agents), -1, dtype=np.int64)
        """The sight each agent's `_raw` observation was built at; -1: build it again."""
        self._stale = True
        """Whether some `_raw_sight` may differ from the env's current sight range."""

    def _seed(self, seed: int | None) -> None:
        super()._seed(seed)
        for env in self.envs:  # a fresh env's players have no position (see the module docstring)
            for player in env.players:
                player.position = None

    def _reset_envs(self, env_ids: np.ndarray) -> None:
        sight = self._sight.astype(np.int64)
        for i in env_ids.tolist():
            env = self.envs[i]
            env.sight = int(sight[i, 0])
            nobs, _ = env.reset()
            self._raw[i] = nobs
            self._raw_sight[i] = sight[i, 0]
        self._build_mixed(sight, env_ids)

    def _step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[dict]]:
        acts = actions.tolist()
        sight = self._sight.astype(np.int64)
        first = sight[:, 0].tolist()
        rewards, terminated, infos = [], [], []
        raw = self._raw
        for i, env in enumerate(self.envs):
            env.sight = first[i]
            nobs, rew, done, _, _ = env.step(acts[i])
            raw[i] = nobs
            rewards.append(sum(rew))
            terminated.append(done)
            # Food left at the end means the step limit ended it: a truncation (SMAC's episode_limit).
            infos.append({"episode_limit": bool(env.field.any())} if done else {})
        if self._stale:  # otherwise every env was already at its sight ranges
            self._raw_sight[:] = sight[:, :1]
        self._build_mixed(sight)
        return np.array(rewards, dtype=np.float64), np.array(terminated, dtype=bool), infos

    def _build_mixed(self, sight: np.ndarray, env_ids: np.ndarray | None = None) -> None:
        """The package observes at one sight per env (that of agent 0 after a step or reset): in envs
        whose agents have other ranges, build those agents' observations at their own."""
        mixed = (sight != sight[:, :1]).any(axis=1)
        ids = np.flatnonzero(mixed) if env_ids is None else env_ids[mixed[env_ids]]
        for i in ids.tolist():
            self._build(i, sight[i])

    def _build(self, i: int, row: np.ndarray) -> None:
        """Env i's observations, each agent's at its own range (one package call per distinct range)."""
        env = self.envs[i]
        for d in np.unique(row).tolist():
            env.sight = int(d)
            obs = np.asarray(env._make_gym_obs())
            self._raw[i][row == d] = obs[row == d]
        self._raw_sight[i] = row

    def _compute_obs(self) -> np.ndarray:
        if self._stale:  # d changed since the package built some observations: build them at the new d
            sight = self._sight.astype(np.int64)
            for i in np.flatnonzero((self._raw_sight != sight).any(axis=1)).tolist():
                self._build(i, sight[i])
            self._stale = False
        return self._raw.copy()

    def _compute_avail(self) -> np.ndarray:
        if self.scenario.avail_actions == "all":
            return np.ones((self.n_envs, self.n_agents, self.n_actions), dtype=np.int8)
        bit = _ACTION_BIT
        codes = [[sum([bit[a] for a in valid[p]]) for p in env.players]
                 for env in self.envs for valid in (env._valid_actions,)]
        return _AVAIL_OF_BITS.take(codes, axis=0)

    def _sight_changed(self) -> None:
        self._stale = True

    def _sync_env(self, i: int) -> None:
        self.envs[i]._gen_valid_moves()
        self._raw_sight[i] = -1
        self._stale = True

    def extra_env_info(self) -> dict:
        return {**super().extra_env_info(), "field_size": self.scenario.field_size,
                "max_num_food": self.scenario.max_num_food}
