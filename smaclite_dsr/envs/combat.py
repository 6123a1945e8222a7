"""SMAC-style combat maps as a `VecEnv`: SMAC's actions, observations, state, reward and end rules on
top of the pymunk simulator, for N envs at once with no Python loop over envs or units on the step.

Departures from SMAC, each deliberate:
- the unit-type one-hot uses the same ids for allies and enemies (SMAClite's choice; SMAC swaps
  stalker and zealot ids for enemies on 3s5z);
- with `attack_requires_sight=True`, an enemy beyond the sight range cannot be targeted (SMAC lets
  agents target any enemy within 6, seen or not, which is also our default);
- SC2's randomness is modelled by the scenario's `spawn_jitter`.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from smaclite_dsr.envs.base import VecEnv
from smaclite_dsr.envs.combat_features import (
    N_FIXED_ACTIONS,
    FeatureLayout,
    compute_avail,
    compute_global_state,
    compute_obs,
)
from smaclite_dsr.envs.combat_rules import REWARD_DEATH, REWARD_SCALE_RATE, REWARD_WIN, battle_outcome, issue_orders
from smaclite_dsr.scenario.combat import CombatScenario
from smaclite_dsr.sim import BattleWorld, UnitTable

STATES = ("concat_obs", "global")
ACTION_NAMES = ["no-op", "stop", "move north", "move south", "move east", "move west"]


class CombatVecEnv(VecEnv):
    """N battles of one combat scenario.

    Options: `state` ("concat_obs": all agents' observations concatenated, the paper's default;
    "global": SMAC's global state with last actions) and `attack_requires_sight`.
    """

    OPTIONS = ("state", "attack_requires_sight")

    def __init__(self, scenario: CombatScenario, n_envs: int = 1, sight_range: Any = 9.0, seed: int | None = None,
                 autoreset: bool = True, state: str = "concat_obs", attack_requires_sight: bool = False):
        if state not in STATES:
            raise ValueError(f"state must be one of {STATES}, got {state!r}")
        self.scenario = scenario
        self.name = scenario.name
        self.state_kind = state
        self.attack_requires_sight = bool(attack_requires_sight)
        names = scenario.ally_names() + scenario.enemy_names()
        self.table = UnitTable.of(list(scenario.units.values()))
        t = self.table
        self.n_agents = scenario.n_agents
        self.n_enemies = scenario.n_enemies
        self.slot_types = np.array([t.index(n) for n in names], dtype=np.int64)
        ally_types = self.slot_types[: self.n_agents]
        enemy_types = self.slot_types[self.n_agents:]
        self.has_healer = bool(t.healer[ally_types].any())
        self.n_actions = N_FIXED_ACTIONS + max(self.n_enemies, self.n_agents if self.has_healer else 0)
        self.layout = FeatureLayout(
            type_names=scenario.unit_types, ally_shields=bool((t.shield[ally_types] > 0).any()),
            enemy_shields=bool((t.shield[enemy_types] > 0).any()), n_agents=self.n_agents,
            n_enemies=self.n_enemies, n_actions=self.n_actions)
        self.obs_dim = self.layout.obs_dim
        self.state_dim = (self.n_agents * self.obs_dim if state == "concat_obs" else self.layout.global_state_dim)
        self.episode_limit = scenario.episode_limit
        self.max_sight_range = float("inf")
        self.return_scale = scenario.return_scale
        self.onehot = np.full(len(t), -1, dtype=np.int64)
        for i, name in enumerate(scenario.unit_types):
            self.onehot[t.index(name)] = i
        self.max_reward = (self.n_enemies * REWARD_DEATH + REWARD_WIN
                           + float((t.hp[enemy_types] + t.shield[enemy_types]).sum()))
        self.reward_scale = self.max_reward / REWARD_SCALE_RATE
        team = np.array([0] * self.n_agents + [1] * self.n_enemies)
        self.world = BattleWorld(n_envs, team, t, scenario.playable)
        self._spawn = scenario.spawn_layout()
        r = t.radius[self.slot_types][:, None]
        self._spawn_lo = np.array(scenario.playable[:2]) + r
        self._spawn_hi = np.array(scenario.playable[2:]) - r
        self._types = np.ascontiguousarray(np.broadcast_to(self.slot_types, (n_envs, len(self.slot_types))))
        self._present = np.ones(self._types.shape, dtype=bool)
        self._attack_point = np.tile(np.array(scenario.attack_point, dtype=np.float64), (n_envs, 1))
        self._playable = np.array(scenario.playable, dtype=np.float64)
        mw, mh = scenario.map_size
        x0, y0, x1, y1 = scenario.playable
        self._centre = np.array([mw / 2, mh / 2])
        self._extent = np.array([x1 - x0, y1 - y0])
        self._last_action = np.full((n_envs, self.n_agents), -1, dtype=np.int64)
        self._steps = np.zeros(n_envs, dtype=np.int64)
        self._rngs: list[np.random.Generator] = []
        super().__init__(n_envs, sight_range, autoreset)
        self._seed(seed)

    # ----- VecEnv ----------------------------------------------------------------------------------
    def _seed(self, seed: int | None) -> None:
        root = np.random.SeedSequence(seed)
        self._rngs = [np.random.default_rng(s) for s in root.spawn(self.n_envs)]

    def _reset_envs(self, env_ids: np.ndarray) -> None:
        k = len(env_ids)
        pos = np.broadcast_to(self._spawn, (k,) + self._spawn.shape).copy()
        jitter = self.scenario.spawn_jitter
        if jitter > 0:
            for i, e in enumerate(env_ids):
                pos[i] += self._rngs[e].uniform(-jitter, jitter, size=self._spawn.shape)
            np.clip(pos, self._spawn_lo, self._spawn_hi, out=pos)
        self.world.reset_envs(env_ids, self._types[:k], pos, self._present[:k], self._attack_point[:k])
        self._last_action[env_ids] = -1
        self._steps[env_ids] = 0

    def _step(self, actions: np.ndarray):
        w, A, n = self.world, self.n_agents, self.n_envs
        issue_orders(actions, w.alive, w.type_id, self.table.healer, w.pos, w.order, w.target, w.goal, A)
        self._last_action[:] = actions
        before = w.hp[:, A:] + w.shield[:, A:]
        alive_before = w.alive[:, A:].copy()
        w.step()
        self._steps += 1
        reward = np.zeros(n, dtype=np.float32)
        won, terminated, timeout = (np.zeros(n, dtype=np.bool_) for _ in range(3))
        dead_allies, dead_enemies = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
        battle_outcome(before, alive_before, w.hp, w.shield, w.alive, w.type_id, self.table.healer, self._steps,
                       self.episode_limit, self.reward_scale, A, reward, won, terminated, timeout, dead_allies,
                       dead_enemies)
        infos = [{"battle_won": bool(won[e]), "dead_allies": int(dead_allies[e]),
                  "dead_enemies": int(dead_enemies[e]), "episode_limit": bool(timeout[e])} for e in range(n)]
        return reward, terminated, infos

    def _compute_avail(self) -> np.ndarray:
        w = self.world
        out = np.zeros((self.n_envs, self.n_agents, self.n_actions), dtype=np.int8)
        compute_avail(w.pos, w.alive, w.type_id, self.table.healer, self._playable, self._sight,
                      self.attack_requires_sight, self.n_agents, self.n_enemies, out)
        return out

    def _compute_obs(self) -> np.ndarray:
        w, lay = self.world, self.layout
        out = np.zeros((self.n_envs, self.n_agents, self.obs_dim), dtype=np.float32)
        compute_obs(w.pos, w.alive, w.type_id, w.hp, w.shield, self.get_avail_actions(), self._sight,
                    self.table.hp, self.table.shield, self.onehot, len(lay.type_names), int(lay.ally_shields),
                    int(lay.enemy_shields), self.n_agents, self.n_enemies, out)
        return out

    def _compute_state(self) -> np.ndarray:
        if self.state_kind == "concat_obs":
            return self.get_obs().reshape(self.n_envs, -1)
        w, lay, t = self.world, self.layout, self.table
        out = np.zeros((self.n_envs, self.state_dim), dtype=np.float32)
        compute_global_state(w.pos, w.alive, w.type_id, w.hp, w.shield, w.cooldown, w.energy, self._last_action,
                             t.hp, t.shield, t.cooldown_norm, t.healer, self.onehot, len(lay.type_names),
                             int(lay.ally_shields), int(lay.enemy_shields), self._centre, self._extent,
                             self.n_agents, self.n_enemies, self.n_actions, out)
        return out

    def action_name(self, action: int) -> str:
        if action < N_FIXED_ACTIONS:
            return ACTION_NAMES[action]
        return f"target {action - N_FIXED_ACTIONS}"

    def extra_env_info(self) -> dict:
        return {"n_enemies": self.n_enemies, "state_kind": self.state_kind,
                "obs_feature_names": self.layout.obs_names()}

    def render(self, env_id: int = 0) -> np.ndarray:
        from smaclite_dsr.envs.render import render_combat

        return render_combat(self, env_id)

    def close(self) -> None:
        self.world = None
