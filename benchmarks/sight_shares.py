"""How much more a wider sight range shows on a combat map: the share of live allies and of live enemies
inside each live agent's sight at several ranges d, over the episodes of scripted policies and of saved
models.

    python benchmarks/sight_shares.py 3s_vs_5z                          # the scripted policies, 100 episodes each
    python benchmarks/sight_shares.py 3s_vs_5z --run RUN --model model_2000000.pt --ranges 3 6 9 15 21

A unit is inside an agent's sight when their centres are closer than d, the observation kernel's rule
(`envs/combat/features.py`). Every range is measured on the same states: those the policy visits at its
own acting range (the scenario's d, or the model's). Per policy the table gives, for each d, the mean
over agent-steps of the share of the other live allies and of the live enemies in sight, and the
share of agent-steps that see every live enemy. Written for the SMAC sight study
(`experiments/smac-sight.yaml`): if d = 21 sees barely more than d = 9 on a map, the paper's claim that
the full range hurts cannot be tested there. Not a test; the numbers depend on the episodes' seed.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from smaclite_dsr.envs import make_vec_env  # noqa: E402
from smaclite_dsr.envs.policies import POLICIES, RandomPolicy  # noqa: E402
from smaclite_dsr.train import checkpoint  # noqa: E402
from smaclite_dsr.train.policy import load_policy  # noqa: E402
from smaclite_dsr.train.rollout import make_envs, step_values  # noqa: E402

SCRIPTED = ["random", "stop", "attack_nearest", "focus_fire", "kite"]


class Shares:
    """Running sums of the shares in sight, per range."""

    def __init__(self, ranges: list[float]):
        self.ranges = np.asarray(ranges, dtype=float)
        k = len(ranges)
        self.ally, self.enemy, self.all_enemies = np.zeros(k), np.zeros(k), np.zeros(k)
        self.agent_steps = 0
        self.ally_steps = 0  # agent-steps with another live ally

    def add(self, view) -> None:
        n = view.n_agents
        dist = np.linalg.norm(view.pos[:, :n, None] - view.pos[:, None, :], axis=-1)  # (E, A, U)
        live_agent = view.alive[:, :n]
        other = view.alive[:, None, :] & ~np.eye(n, view.pos.shape[1], dtype=bool)[None]
        allies, enemies = other[:, :, :n] & live_agent[..., None], other[:, :, n:] & live_agent[..., None]
        n_allies, n_enemies = allies.sum(-1), enemies.sum(-1)  # (E, A)
        has_enemy, has_ally = live_agent & (n_enemies > 0), live_agent & (n_allies > 0)
        self.agent_steps += int(has_enemy.sum())
        self.ally_steps += int(has_ally.sum())
        for i, d in enumerate(self.ranges):
            inside = dist < d
            seen_e = (inside[:, :, n:] & enemies).sum(-1)
            seen_a = (inside[:, :, :n] & allies).sum(-1)
            self.enemy[i] += (seen_e[has_enemy] / n_enemies[has_enemy]).sum()
            self.all_enemies[i] += (seen_e[has_enemy] == n_enemies[has_enemy]).sum()
            self.ally[i] += (seen_a[has_ally] / n_allies[has_ally]).sum()

    def rows(self) -> list[tuple[float, float, float, float]]:
        a, s = max(self.ally_steps, 1), max(self.agent_steps, 1)
        return [(float(d), self.ally[i] / a, self.enemy[i] / s, self.all_enemies[i] / s)
                for i, d in enumerate(self.ranges)]


def scripted(scenario: str, name: str, episodes: int, ranges: list[float], seed: int) -> tuple[Shares, float]:
    n_envs = min(episodes, 20)
    env = make_vec_env(scenario, n_envs=n_envs, seed=seed)
    policy = RandomPolicy(seed=seed) if name == "random" else POLICIES[name]()
    shares, played, wins = Shares(ranges), 0, 0
    env.reset()
    while played < episodes:
        shares.add(env.unit_view())
        _, terminated, infos = env.step(policy(env))
        for e in np.flatnonzero(terminated):
            played += 1
            wins += bool(infos[e].get("battle_won", False))
    env.close()
    return shares, wins / played


def model(run_dir: Path, model_file: str | None, episodes: int, ranges: list[float],
          seed: int) -> tuple[Shares, float, str]:
    path = checkpoint.checkpoint_dir(run_dir) / model_file if model_file else checkpoint.latest_model(run_dir)
    policy = load_policy(run_dir, path, "cpu", agent_only=False)
    learner, n_envs = policy.learner, min(10, episodes)
    env = make_envs(policy.cfg, n_envs, seed=seed)
    env.reset(seed=seed, sight_range=policy.eval_sight())
    fields = tuple(learner.STEP_FIELDS)
    acting, rng = learner.start_acting(n_envs), np.random.default_rng(seed)
    shares, played, wins = Shares(ranges), 0, 0
    while played < episodes:
        shares.add(env.unit_view())
        actions = learner.act(acting, step_values(env, fields), env.get_avail_actions(), 0, True, rng)
        _, terminated, infos = env.step(actions)
        done = np.flatnonzero(terminated)
        for e in done:
            played += 1
            wins += bool(infos[e].get("battle_won", False))
        learner.reset_acting(acting, done)
    env.close()
    return shares, wins / played, f"{path.name} (step {policy.t_env:,}, d = {policy.eval_sight()})"


def table(label: str, shares: Shares, win: float) -> str:
    lines = [f"\n{label}: {shares.agent_steps:,} agent-steps, win rate {win:.2f}",
             "| d | allies in sight | enemies in sight | sees every enemy |", "|--:|--:|--:|--:|"]
    lines += [f"| {d:g} | {a:.2f} | {e:.2f} | {all_:.2f} |" for d, a, e, all_ in shares.rows()]
    return "\n".join(lines)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenario")
    p.add_argument("--policies", nargs="*", default=SCRIPTED, choices=SCRIPTED)
    p.add_argument("--run", type=Path, help="a run folder whose model plays too")
    p.add_argument("--model", help="its model file, by name (default: the newest)")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--ranges", type=float, nargs="+", default=[3, 6, 9, 12, 15, 18, 21])
    p.add_argument("--seed", type=int, default=4321)
    a = p.parse_args()
    print(f"{a.scenario}: share of the live units inside each live agent's sight (centre distance < d); one process")
    for name in a.policies:
        shares, win = scripted(a.scenario, name, a.episodes, a.ranges, a.seed)
        print(table(name, shares, win), flush=True)
    if a.run:
        shares, win, label = model(a.run, a.model, a.episodes, a.ranges, a.seed)
        print(table(label, shares, win), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
