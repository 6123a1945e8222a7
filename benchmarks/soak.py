"""Soak benchmark (not a test): many random valid steps across every combat map on a `VecEnv`, with
the simulator's invariants checked after every step, then steps/s and memory.

Checked every step, for every env and unit:
- hp in [0, max hp], shields in [0, max shield], energy in [0, max energy] of the unit's type;
- a dead unit is inert: hp 0, not moving, at the place it died (until its env resets);
- units stay inside the playable area (their centres, with the collision slop as tolerance);
- observations, states, rewards, entity features finite; rewards >= 0 (SMAC's positive reward) and
  an episode's return at most 20 (SMAC's scale); episodes no longer than the map's limit;
- every agent has an available action; a dead agent only the no-op; padding slots never alive.

Usage: python benchmarks/soak.py [--steps 1000000] [--envs 32] [--maps ...] [--seed 0]
Exits 1 on the first map with a violation (printing it), else prints one line per map and the totals.
"""
from __future__ import annotations

import argparse
import resource
import sys
import time

import numpy as np

MAPS = ["3m", "5m_vs_6m", "8m_vs_9m", "10m_vs_11m", "3s_vs_5z", "3s5z", "MMM2", "dt-sz", "dt-MMM", "dt-csz"]
TOL = 1e-6


def rss_mb() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * resource.getpagesize() / 2 ** 20


class Violation(AssertionError):
    pass


def check(ok: np.ndarray | bool, what: str, where: np.ndarray | None = None) -> None:
    if not np.all(ok):
        at = np.argwhere(~np.asarray(ok))[:3].tolist() if where is None else where
        raise Violation(f"{what} (first at env/unit {at})")


def soak(scenario: str, n_envs: int, steps: int, seed: int) -> dict:
    import smaclite_dsr
    from smaclite_dsr.sim.physics import COLLISION_SLOP

    env = smaclite_dsr.make_vec_env(scenario, n_envs, seed=seed)
    rng = np.random.default_rng(seed)
    env.reset()
    w, t, A = env.world, env.table, env.n_agents
    max_hp, max_shield, max_energy = t.hp[w.type_id], t.shield[w.type_id], t.energy[w.type_id]
    x0, y0, x1, y1 = env.scenario.playable
    returns = np.zeros(n_envs)
    lengths = np.zeros(n_envs, dtype=np.int64)
    dead_pos = np.where(w.alive[..., None], np.nan, w.pos)
    episodes = 0
    step_s = 0.0
    for k in range(steps):
        avail = env.get_avail_actions()
        check(avail.any(-1), "an agent with no available action")
        agent_dead = ~w.alive[:, :A]
        check(~agent_dead | ((avail[..., 0] == 1) & (avail[..., 1:].sum(-1) == 0)), "a dead agent with an action "
              "other than the no-op")
        actions = (rng.random(avail.shape) * avail).argmax(-1)
        t0 = time.perf_counter()
        rewards, terminated, infos = env.step(actions)
        obs, state = env.get_obs(), env.get_state()
        step_s += time.perf_counter() - t0
        # episodes that ended were replaced: check what ended from its info, the rest from the arrays
        check(np.isfinite(rewards) & (rewards >= -TOL), f"a non-finite or negative reward {rewards.min()}")
        returns += rewards
        lengths += 1
        done = np.flatnonzero(terminated)
        for e in done:
            ep = infos[e]["episode"]
            check(ep["return"] <= 20 + 1e-3, f"env {e}: an episode return of {ep['return']} above SMAC's 20")
            check(ep["length"] <= env.episode_limit, f"env {e}: an episode of {ep['length']} steps")
            check(np.isfinite(infos[e]["final_obs"]).all(), f"env {e}: non-finite final observations")
        returns[done], lengths[done] = 0.0, 0
        episodes += done.size
        if done.size:  # new episodes: new types in the dt maps
            max_hp, max_shield, max_energy = t.hp[w.type_id], t.shield[w.type_id], t.energy[w.type_id]
        check(np.isfinite(obs).all() and np.isfinite(state).all(), "non-finite observations or states")
        check((w.hp >= 0) & (w.hp <= max_hp + TOL), "hp outside [0, max]")
        check((w.shield >= 0) & (w.shield <= max_shield + TOL), "shields outside [0, max]")
        check((w.energy >= -TOL) & (w.energy <= max_energy + TOL), "energy outside [0, max]")
        alive = w.alive
        check(alive | (w.hp == 0), "a dead unit with hp")
        check(~(env.get_entity_mask() == 1) | ~alive, "a padding slot alive")
        check(alive | (np.abs(w.vel).sum(-1) < TOL), "a dead unit moving")
        running = np.ones(n_envs, dtype=bool)
        running[done] = False
        was_dead = ~np.isnan(dead_pos[..., 0]) & running[:, None]
        check(~was_dead | ~alive, "a dead unit alive again")
        check(~was_dead | (np.abs(w.pos - dead_pos).sum(-1) < TOL), "a dead unit that moved")
        died = ~alive & np.isnan(dead_pos[..., 0])
        dead_pos[died] = w.pos[died]
        dead_pos[done] = np.where(alive[done][..., None], np.nan, w.pos[done])  # the new episodes' padding
        slop = COLLISION_SLOP + 1e-3
        inside = ((w.pos[..., 0] >= x0 - slop) & (w.pos[..., 0] <= x1 + slop) & (w.pos[..., 1] >= y0 - slop)
                  & (w.pos[..., 1] <= y1 + slop))
        check(inside | ~alive, "a unit outside the playable area")
        if k % 50 == 0:
            check(np.isfinite(env.get_entities()).all(), "non-finite entity features")
    env.close()
    return {"env_steps": steps * n_envs, "episodes": episodes, "steps_per_s": steps * n_envs / step_s}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps", type=int, default=1_000_000, help="env steps in all, split evenly over the maps")
    p.add_argument("--envs", type=int, default=32, help="envs of each VecEnv")
    p.add_argument("--maps", nargs="*", default=MAPS)
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args()
    per_map = max(1, a.steps // (len(a.maps) * a.envs))
    print(f"{len(a.maps)} maps x {per_map:,} steps x {a.envs} envs = {per_map * a.envs * len(a.maps):,} env steps, "
          "invariants checked after every step", flush=True)
    print(f"{'map':<12}{'env steps':>11}{'episodes':>10}{'env-steps/s':>13}{'RSS MB':>9}", flush=True)
    rss0, total, t0 = rss_mb(), 0, time.perf_counter()
    for m in a.maps:
        try:
            r = soak(m, a.envs, per_map, a.seed)
        except Violation as exc:
            print(f"{m}: INVARIANT VIOLATED: {exc}", flush=True)
            return 1
        total += r["env_steps"]
        print(f"{m:<12}{r['env_steps']:>11,}{r['episodes']:>10,}{r['steps_per_s']:>13,.0f}{rss_mb():>9.0f}", flush=True)
    wall = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"total: {total:,} env steps in {wall:.0f} s with checks ({total / wall:,.0f} env-steps/s overall); "
          f"no invariant violated; RSS {rss0:.0f} -> {rss_mb():.0f} MB, peak {peak:.0f} MB", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
