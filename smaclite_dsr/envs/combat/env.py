"""SMAC-style combat maps as a `VecEnv`: SMAC's actions, observations, state, reward and end rules on
top of the pymunk simulator, for N envs at once with no Python loop over envs or units on the step.

Departures from SMAC, each deliberate:
- the unit-type one-hot uses the same ids for allies and enemies (SMAClite's choice; SMAC swaps
  stalker and zealot ids for enemies on 3s5z);
- with `attack_requires_sight=True`, an enemy beyond the sight range cannot be targeted (SMAC lets
  agents target any enemy within 6, seen or not, which is also our default);
- SC2's randomness is modelled by the scenario's `spawn_jitter`.

Dynamic-team scenarios (REFIL's SMAC-DT) run on the same env: slots are padded to the largest team,
unused slots are dead from the start (their agents can only take the no-op), and `split` picks the
training or the test team sizes. Every combat map also offers REFIL's entity view
(`get_entities`, `get_obs_mask`, `get_entity_mask`; see `smaclite_dsr.envs.combat.entity_features`).
"""
from __future__ import annotations

from typing import Any

import numpy as np

from smaclite_dsr.envs.base import VecEnv, check_flag, check_n_envs, check_seed
from smaclite_dsr.envs.combat.entity_features import EntityLayout, compute_entities, compute_obs_mask
from smaclite_dsr.envs.combat.features import (
    N_FIXED_ACTIONS,
    FeatureLayout,
    MapConstants,
    compute_avail,
    compute_global_state,
    compute_obs,
)
from smaclite_dsr.envs.combat.kernel_cache import compile_with_notice
from smaclite_dsr.envs.combat.rosters import DynamicRoster, FixedRoster
from smaclite_dsr.envs.combat.rules import REWARD_SCALE_RATE, StepOutcome, battle_outcome, issue_orders
from smaclite_dsr.envs.combat.unit_view import UnitView
from smaclite_dsr.envs.render import render_combat
from smaclite_dsr.scenario.combat_map import MAX_MAP_SIZE, CombatScenario
from smaclite_dsr.scenario.dynamic import DynamicTeamScenario
from smaclite_dsr.sim.dispatch import FixedTypes
from smaclite_dsr.sim.unit_types import UnitTable
from smaclite_dsr.sim.world import BattleWorld

STATES = ("concat_obs", "global")
ACTION_NAMES = ["no-op", "stop", "move north", "move south", "move east", "move west"]


class CombatVecEnv(VecEnv):
    """N battles of one combat scenario.

    Options: `state` ("concat_obs": all agents' observations concatenated, the paper's default;
    "global": SMAC's global state with last actions), `attack_requires_sight`, and `split` (dynamic
    teams: draw the "train" or the "test" team sizes).
    """

    OPTIONS = ("state", "attack_requires_sight", "split")
    FINAL_FIELDS = VecEnv.FINAL_FIELDS + ("entities", "obs_mask", "entity_mask", "health")

    def __init__(self, scenario: CombatScenario | DynamicTeamScenario, n_envs: int = 1, sight_range: Any = 9.0,
                 seed: int | None = None, autoreset: bool = True, state: str = "concat_obs",
                 attack_requires_sight: bool = False, split: str = "train"):
        if state not in STATES:
            raise ValueError(f"state must be one of {STATES}, got {state!r}")
        if split not in ("train", "test"):
            raise ValueError(f"split must be 'train' or 'test', got {split!r}")
        n_envs, seed = check_n_envs(n_envs), check_seed(seed)
        self.scenario = scenario
        self.name = scenario.name
        self.state_kind = state
        self.split = split
        self.attack_requires_sight = check_flag(attack_requires_sight, "attack_requires_sight")
        self.table = t = UnitTable.of(list(scenario.units.values()))
        self.unit_type_names = t.names
        self.roster = (DynamicRoster(scenario, t, n_envs, split) if scenario.kind == "dynamic_team"
                       else FixedRoster(scenario, t, n_envs))
        ro = self.roster
        self.n_agents, self.n_enemies = ro.n_agents, ro.n_enemies
        self.has_healer = bool(t.healer[ro.ally_types].any())
        self.n_actions = N_FIXED_ACTIONS + max(self.n_enemies, self.n_agents if self.has_healer else 0)
        self.layout = FeatureLayout(
            type_names=scenario.unit_types, ally_shields=bool((t.shield[ro.ally_types] > 0).any()),
            enemy_shields=bool((t.shield[ro.enemy_types] > 0).any()), n_agents=self.n_agents,
            n_enemies=self.n_enemies, n_actions=self.n_actions)
        self.entity_layout = EntityLayout(
            n_agents=self.n_agents, n_enemies=self.n_enemies, n_actions=self.n_actions,
            type_names=scenario.unit_types, shields=self.layout.ally_shields or self.layout.enemy_shields)
        self.obs_dim = self.layout.obs_dim
        self.state_dim = (self.n_agents * self.obs_dim if state == "concat_obs" else self.layout.global_state_dim)
        self.episode_limit = scenario.episode_limit
        self.max_sight_range = MAX_MAP_SIZE
        """The scenario files' bound: no map is wider, so no range sees more."""
        self.return_scale = scenario.return_scale
        self.onehot = np.full(len(t), -1, dtype=np.int64)
        for i, name in enumerate(scenario.unit_types):
            self.onehot[t.index(name)] = i
        self.max_reward = ro.max_reward
        self.reward_scale = self.max_reward / REWARD_SCALE_RATE
        team = np.array([0] * self.n_agents + [1] * self.n_enemies)
        self.world = BattleWorld(n_envs, team, t, scenario.playable, search_range=scenario.enemy_search_range)
        mw, mh = scenario.map_size
        x0, y0, x1, y1 = scenario.playable
        lay = self.layout
        self.consts = MapConstants(
            n_agents=self.n_agents, n_enemies=self.n_enemies, n_actions=self.n_actions, onehot=self.onehot,
            n_bits=len(lay.type_names), ally_shields=int(lay.ally_shields), enemy_shields=int(lay.enemy_shields),
            shields=int(self.entity_layout.shields), playable=np.array(scenario.playable, dtype=np.float64),
            centre=np.array([mw / 2, mh / 2]), extent=np.array([x1 - x0, y1 - y0], dtype=np.float64))
        # the kernels of every step, dispatched on their first call only (`smaclite_dsr.sim.dispatch`)
        self._issue_orders, self._battle_outcome, self._avail_kernel, self._obs_kernel, self._state_kernel = map(
            FixedTypes, (issue_orders, battle_outcome, compute_avail, compute_obs, compute_global_state))
        self._entities_kernel, self._obs_mask_kernel = FixedTypes(compute_entities), FixedTypes(compute_obs_mask)
        self._present = np.zeros((n_envs, self.n_agents + self.n_enemies), dtype=bool)
        self._last_action = np.full((n_envs, self.n_agents), -1, dtype=np.int64)
        self._steps = np.zeros(n_envs, dtype=np.int64)
        self._rngs: list[np.random.Generator] = []
        super().__init__(n_envs, sight_range, autoreset)
        self._seed(seed)

    # ----- VecEnv ----------------------------------------------------------------------------------
    def _seed(self, seed: int | None) -> None:
        root = np.random.SeedSequence(seed)
        self._rngs = [np.random.default_rng(s) for s in root.spawn(self.n_envs)]
        # a reseeded env must play as a fresh one: the pymunk spaces' contact caches would carry over
        self.world.fresh_physics()

    def _reset_envs(self, env_ids: np.ndarray) -> None:
        compile_with_notice()  # the process's first battle: on a cold numba cache, say so before compiling
        types, present, pos, attack_point = self.roster.draw(self._rngs, env_ids)
        self.world.reset_envs(env_ids, types, pos, present, attack_point)
        self._present[env_ids] = present
        self._last_action[env_ids] = -1
        self._steps[env_ids] = 0

    def _invalidate(self) -> None:
        super()._invalidate()
        self._entities = self._obs_mask = None

    def _step(self, actions: np.ndarray):
        w, A, n = self.world, self.n_agents, self.n_envs
        self._issue_orders(w.state, w.types, self.consts, np.ascontiguousarray(actions))  # C order, as bound
        self._last_action[:] = actions
        before = w.hp[:, A:] + w.shield[:, A:]
        alive_before = w.alive[:, A:].copy()
        w.step()
        self._steps += 1
        out = StepOutcome.empty(n)
        self._battle_outcome(w.state, w.types, self.consts, before, alive_before, self._steps, self.episode_limit,
                             self.reward_scale, out)
        infos = [{"battle_won": bool(out.won[e]), "dead_allies": int(out.dead_allies[e]),
                  "dead_enemies": int(out.dead_enemies[e]), "episode_limit": bool(out.timeout[e])} for e in range(n)]
        return out.reward, out.terminated, infos

    def _compute_avail(self) -> np.ndarray:
        w = self.world
        out = np.zeros((self.n_envs, self.n_agents, self.n_actions), dtype=np.int8)
        self._avail_kernel(w.state, w.types, self.consts, self._sight, self.attack_requires_sight, out)
        return out

    def _compute_obs(self) -> np.ndarray:
        w = self.world
        out = np.zeros((self.n_envs, self.n_agents, self.obs_dim), dtype=np.float32)
        self._obs_kernel(w.state, w.types, self.consts, self.get_avail_actions(), self._sight, out)
        return out

    def _compute_state(self) -> np.ndarray:
        if self.state_kind == "concat_obs":
            return self.get_obs().reshape(self.n_envs, -1)
        w = self.world
        out = np.zeros((self.n_envs, self.state_dim), dtype=np.float32)
        self._state_kernel(w.state, w.types, self.consts, self._last_action, out)
        return out

    # ----- the entity view (REFIL's scheme) --------------------------------------------------------
    def get_entities(self) -> np.ndarray:
        """(n_envs, n_entities, entity_dim) float32 entity features; `entity_layout.names()` names them."""
        if self._entities is None:
            self._check_open()
            w, lay = self.world, self.entity_layout
            out = np.zeros((self.n_envs, lay.n_entities, lay.entity_dim), dtype=np.float32)
            self._entities_kernel(w.state, w.types, self.consts, self._present, self.get_avail_actions(), out)
            self._entities = out
        return self._entities

    def get_obs_mask(self) -> np.ndarray:
        """(n_envs, n_agents, n_entities) int8: 1 where the entity is hidden from the agent under d."""
        if self._obs_mask is None:
            self._check_open()
            w = self.world
            out = np.zeros((self.n_envs, self.n_agents, self.n_agents + self.n_enemies), dtype=np.int8)
            self._obs_mask_kernel(w.state, self.consts, self._present, self._sight, out)
            self._obs_mask = out
        return self._obs_mask

    def get_entity_mask(self) -> np.ndarray:
        """(n_envs, n_entities) int8: 1 where the slot holds no unit this episode (padding)."""
        return (~self._present).astype(np.int8)

    def unit_view(self) -> UnitView:
        """The unit state that scripted policies read (`smaclite_dsr.envs.policies`), a copy."""
        self._check_open()
        return UnitView.of_world(self.world, self.n_agents, self.get_avail_actions())

    def get_health(self) -> np.ndarray:
        """(n_envs, n_agents + n_enemies) hp + shield of every unit, agents first; an ended episode's
        info carries it as `final_health` (what damage dealt and taken are counted from)."""
        self._check_open()
        return self.world.hp + self.world.shield

    def agent_type_ids(self) -> np.ndarray:
        """(n_envs, n_agents) int64: each agent slot's index in `unit_type_names`; -1 for an empty slot
        (dynamic teams draw the types each episode)."""
        return np.where(self._present[:, :self.n_agents], self.world.type_id[:, :self.n_agents], -1)

    def action_name(self, action: int) -> str:
        if action < N_FIXED_ACTIONS:
            return ACTION_NAMES[action]
        return f"target {action - N_FIXED_ACTIONS}"

    def extra_env_info(self) -> dict:
        return {"n_enemies": self.n_enemies, "state_kind": self.state_kind,
                "obs_feature_names": self.layout.obs_names(), "n_entities": self.entity_layout.n_entities,
                "entity_shape": self.entity_layout.entity_dim}

    def render(self, env_id: int = 0) -> np.ndarray:
        return render_combat(self, env_id)

    def close(self) -> None:
        self.world = None
        super().close()
