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
    MOVE_DIRECTIONS,
    N_FIXED_ACTIONS,
    FeatureLayout,
    compute_avail,
    compute_global_state,
    compute_obs,
)
from smaclite_dsr.scenario.combat import CombatScenario
from smaclite_dsr.sim import BattleWorld, Order, UnitTable

REWARD_DEATH = 10.0
REWARD_WIN = 200.0
REWARD_SCALE_RATE = 20.0
"""SMAC scales rewards so that the best possible episode return is 20."""
MOVE_AMOUNT = 2.0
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
            r = self.table.radius[self.slot_types]
            x0, y0, x1, y1 = self.scenario.playable
            pos[..., 0] = np.clip(pos[..., 0], x0 + r, x1 - r)
            pos[..., 1] = np.clip(pos[..., 1], y0 + r, y1 - r)
        types = np.broadcast_to(self.slot_types, (k, len(self.slot_types)))
        present = np.ones(types.shape, dtype=bool)
        attack_point = np.broadcast_to(np.array(self.scenario.attack_point), (k, 2))
        self.world.reset_envs(env_ids, types, pos, present, attack_point)
        self._last_action[env_ids] = -1
        self._steps[env_ids] = 0

    def _step(self, actions: np.ndarray):
        w, A = self.world, self.n_agents
        self._issue_orders(actions)
        self._last_action[:] = actions
        before = w.hp[:, A:] + w.shield[:, A:]
        alive_before = w.alive[:, A:].copy()
        w.step()
        after = w.hp[:, A:] + w.shield[:, A:]
        delta = np.where(alive_before, before - after, 0.0).sum(axis=1)
        kills = (alive_before & ~w.alive[:, A:]).sum(axis=1)
        self._steps += 1
        healer = self.table.healer[w.type_id]
        fighters = w.alive & ~healer
        ally_fighters = fighters[:, :A].any(axis=1)
        enemy_fighters = fighters[:, A:].any(axis=1)
        won = ally_fighters & ~enemy_fighters
        over = ~ally_fighters | ~enemy_fighters
        timeout = ~over & (self._steps >= self.episode_limit)
        reward = np.abs(delta + REWARD_DEATH * kills) + REWARD_WIN * won
        reward = (reward / self.reward_scale).astype(np.float32)
        terminated = over | timeout
        dead_allies = (~w.alive[:, :A]).sum(axis=1)
        dead_enemies = (~w.alive[:, A:]).sum(axis=1)
        infos = [{"battle_won": bool(won[e]), "dead_allies": int(dead_allies[e]),
                  "dead_enemies": int(dead_enemies[e]), "episode_limit": bool(timeout[e])}
                 for e in range(self.n_envs)]
        return reward, terminated, infos

    def _issue_orders(self, actions: np.ndarray) -> None:
        """SMAC's actions to unit orders: 1 stop, 2-5 move 2 units, 6+j attack enemy j (healers: heal ally j)."""
        w, A = self.world, self.n_agents
        alive = w.alive[:, :A]
        order = w.order[:, :A]
        target = w.target[:, :A]
        goal = w.goal[:, :A]
        stop = alive & (actions == 1)
        order[stop] = Order.STOP
        move = alive & (actions >= 2) & (actions <= 5)
        if move.any():
            dirs = MOVE_DIRECTIONS[np.clip(actions - 2, 0, 3)]
            goal[move] = w.pos[:, :A][move] + MOVE_AMOUNT * dirs[move]
            order[move] = Order.MOVE
        act = alive & (actions >= N_FIXED_ACTIONS)
        if act.any():
            healer = self.table.healer[w.type_id[:, :A]]
            j = actions - N_FIXED_ACTIONS
            heal = act & healer
            attack = act & ~healer
            order[heal] = Order.HEAL
            target[heal] = j[heal]
            order[attack] = Order.ATTACK
            target[attack] = A + j[attack]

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
