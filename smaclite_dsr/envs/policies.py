"""Scripted policies for combat maps: baselines for tests, the map fingerprint and replays.

A policy is called with a `CombatVecEnv` and returns actions (n_envs, n_agents); it decides from the
env's `UnitView` (`act(view)`), the units' state by name, so a test can hand it a built state. Every
policy is vectorised over envs and agents (no Python loop over either). Shared rules: a dead agent
takes the no-op; a healer (medivac) heals the most damaged ally it can target; an agent with nothing to
target walks toward the nearest live enemy (the cardinal move that closes the larger offset), or stops
when that move is unavailable.
"""
from __future__ import annotations

import numpy as np

from smaclite_dsr.envs.combat.features import N_FIXED_ACTIONS
from smaclite_dsr.envs.combat.rules import MOVE_AMOUNT
from smaclite_dsr.envs.combat.unit_view import UnitView
from smaclite_dsr.sim.clock import LOOPS_PER_STEP

NOOP, STOP, NORTH, SOUTH, EAST, WEST = range(N_FIXED_ACTIONS)
MOVES = np.array([[0.0, 1.0], [0.0, -1.0], [1.0, 0.0], [-1.0, 0.0]])
"""Unit steps of the move actions 2-5 (north, south, east, west)."""


class RandomPolicy:
    """A uniformly random available action per agent."""

    def __init__(self, seed: int | None = None):
        self.rng = np.random.default_rng(seed)

    def __call__(self, env) -> np.ndarray:
        avail = env.get_avail_actions()
        return (self.rng.random(avail.shape) * avail).argmax(axis=-1)


class StopPolicy:
    """Every live agent holds still (stop); the dead take the no-op."""

    def __call__(self, env) -> np.ndarray:
        avail = env.get_avail_actions()
        return np.where(avail[..., STOP] > 0, STOP, NOOP)


class _Scripted:
    """A policy that decides from the unit state: `act(view)`."""

    def __call__(self, env) -> np.ndarray:
        return self.act(env.unit_view())

    def act(self, view: UnitView) -> np.ndarray:
        raise NotImplementedError


def _geometry(v: UnitView):
    """Agent-to-enemy distances and reaches (n_envs, n_agents, n_enemies), and the attack mask."""
    A = v.n_agents
    J = v.pos.shape[1] - A
    dist = np.linalg.norm(v.pos[:, None, A:] - v.pos[:, :A, None], axis=-1)
    reach = v.attack_range[:, :A, None] + v.radius[:, :A, None] + v.radius[:, None, A:]
    targets = v.avail[:, :, N_FIXED_ACTIONS:N_FIXED_ACTIONS + J] > 0
    return dist, reach, targets


def _masked_argmin(x: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """argmin over the last axis among `mask` (ties: the lowest index); rows with no mask give 0."""
    return np.where(mask, x, np.inf).argmin(axis=-1)


def _walk_to_nearest(v: UnitView, dist: np.ndarray) -> np.ndarray:
    """(n_envs, n_agents): the move toward the nearest live enemy, STOP when unavailable or none is alive."""
    A = v.n_agents
    alive_enemy = np.broadcast_to(v.alive[:, None, A:], dist.shape)
    near = _masked_argmin(dist, alive_enemy)
    offset = np.take_along_axis(v.pos[:, A:], near[..., None].repeat(2, -1), axis=1) - v.pos[:, :A]
    dx, dy = offset[..., 0], offset[..., 1]
    move = np.where(np.abs(dy) > np.abs(dx), np.where(dy > 0, NORTH, SOUTH), np.where(dx > 0, EAST, WEST))
    ok = alive_enemy.any(-1) & (np.take_along_axis(v.avail, move[..., None], -1)[..., 0] > 0)
    return np.where(ok, move, STOP)


def _base_actions(v: UnitView, dist: np.ndarray, choice: np.ndarray, has_target: np.ndarray) -> np.ndarray:
    """Attack `choice` where an agent has a target, heal for healers, else walk to the nearest enemy."""
    A = v.n_agents
    acts = _walk_to_nearest(v, dist)
    fighter = ~v.healer[:, :A]
    acts = np.where(fighter & has_target, N_FIXED_ACTIONS + choice, acts)
    n_slots = v.avail.shape[-1] - N_FIXED_ACTIONS
    if v.healer[:, :A].any() and n_slots >= A:
        heal = v.avail[:, :, N_FIXED_ACTIONS:N_FIXED_ACTIONS + A] > 0
        missing = np.broadcast_to((v.max_hp - v.hp)[:, None, :A], heal.shape)
        pick = np.where(heal, missing, -np.inf).argmax(axis=-1)
        acts = np.where(~fighter & heal.any(-1), N_FIXED_ACTIONS + pick, acts)
    return np.where(v.alive[:, :A], acts, NOOP)


class AttackNearest(_Scripted):
    """Every agent attacks the nearest enemy it can target."""

    def act(self, view: UnitView) -> np.ndarray:
        dist, _, targets = _geometry(view)
        return _base_actions(view, dist, _masked_argmin(dist, targets), targets.any(-1))


class FocusFire(_Scripted):
    """SMAC's classic heuristic: every agent shoots the weakest (least hp + shield) enemy within its
    weapon's reach (ties: the lowest id, so agents in reach of the same enemies shoot the same one),
    else attacks (walks to) the nearest enemy it can target."""

    def act(self, view: UnitView) -> np.ndarray:
        return self._focus(view, *_geometry(view))

    @staticmethod
    def _focus(view: UnitView, dist, reach, targets) -> np.ndarray:
        A = view.n_agents
        inside = targets & (dist <= reach)
        health = np.broadcast_to(view.health[:, None, A:], dist.shape)
        choice = np.where(inside.any(-1), _masked_argmin(health, inside), _masked_argmin(dist, targets))
        return _base_actions(view, dist, choice, targets.any(-1))


class Kite(FocusFire):
    """Stalkers against melee (3s_vs_5z): focus fire when the weapon fires within the coming step,
    otherwise step away: the available move whose end point (MOVE_AMOUNT ahead) is farthest from the
    nearest live enemy. Healers act as in `FocusFire`."""

    def act(self, view: UnitView) -> np.ndarray:
        A = view.n_agents
        dist, reach, targets = _geometry(view)
        acts = self._focus(view, dist, reach, targets)
        ahead = view.pos[:, :A, None] + MOVE_AMOUNT * MOVES  # (E, A, 4, 2)
        gap = np.linalg.norm(view.pos[:, None, None, A:] - ahead[:, :, :, None], axis=-1)  # (E, A, 4, J)
        gap = np.where(view.alive[:, None, None, A:], gap, np.inf).min(axis=-1)
        gap = np.where(view.avail[:, :, NORTH:WEST + 1] > 0, gap, -np.inf)
        away = NORTH + gap.argmax(axis=-1)
        kiting = (view.alive[:, :A] & ~view.healer[:, :A] & (view.cooldown[:, :A] >= LOOPS_PER_STEP)
                  & view.alive[:, None, A:].any(-1) & np.isfinite(gap.max(axis=-1)))
        return np.where(kiting, away, acts)


POLICIES = {"random": RandomPolicy, "stop": StopPolicy, "attack_nearest": AttackNearest, "focus_fire": FocusFire,
            "kite": Kite}


def play_episodes(env, policy, n: int) -> list[dict]:
    """Reset `env` (a self-resetting VecEnv), play `policy` until `n` episodes have ended; their
    `info["episode"]` records, in the order they ended."""
    env.reset()
    done: list[dict] = []
    while len(done) < n:
        _, terminated, infos = env.step(policy(env))
        done += [infos[e]["episode"] for e in np.flatnonzero(terminated)]
    return done[:n]
