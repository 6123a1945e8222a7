"""Where a combat policy's agents stand when its episodes run out the clock: play a saved model's test
episodes and, over the last `--tail` steps of every episode that timed out, measure each live agent's
edge-to-edge gap to the nearest live enemy.

    python benchmarks/standoff.py RUN                      # the run's newest model, 100 episodes
    python benchmarks/standoff.py RUN model_200015.pt model_300015.pt --episodes 200

Prints, a model a line: the share of timeouts, the median gap, and the share of agent-steps with the
nearest enemy within its weapon's reach, beyond it but within 9 (SMAC's sight range: an enemy there is
in view of the agent, and the agent of it), and beyond 9. Written for the 3m calibration runs that hid
(docs/results/combat-calibration): a policy that waits just out of the enemies' reach, inside their
sight, is one that SMAClite's scripted AI (acquire within the scan range, else hold at the attack point)
never finds. Not a test; the numbers depend on the episodes' seed (`--seed`).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from smaclite_dsr.train import checkpoint  # noqa: E402
from smaclite_dsr.train.policy import load_policy  # noqa: E402
from smaclite_dsr.train.rollout import make_envs, step_values  # noqa: E402

SIGHT = 9.0
"""SMAC's sight range: the enemies' marines see 9 as well."""


def nearest_gaps(view) -> tuple[np.ndarray, np.ndarray]:
    """(n_envs, n_agents) edge-to-edge gap from each agent to its nearest live enemy (inf where the agent
    or every enemy is dead) and that enemy's weapon range."""
    n = view.n_agents
    d = np.linalg.norm(view.pos[:, :n, None] - view.pos[:, None, n:], axis=-1)
    gap = d - view.radius[:, :n, None] - view.radius[:, None, n:]
    gap = np.where(view.alive[:, :n, None] & view.alive[:, None, n:], gap, np.inf)
    j = gap.argmin(-1)
    return np.take_along_axis(gap, j[..., None], -1)[..., 0], np.take_along_axis(view.attack_range[:, n:], j, -1)


def standoff(run_dir: Path, model: Path, episodes: int, seed: int, tail: int) -> str:
    policy = load_policy(run_dir, model, "cpu", agent_only=False)
    cfg, learner = policy.cfg, policy.learner
    n_envs = min(10, episodes)
    env = make_envs(cfg, n_envs, seed=seed)
    env.reset(seed=seed, sight_range=policy.eval_sight())
    fields = tuple(learner.STEP_FIELDS)
    acting, rng = learner.start_acting(n_envs), np.random.default_rng(seed)
    history: list[list[tuple[np.ndarray, np.ndarray]]] = [[] for _ in range(n_envs)]  # each env's episode so far
    played, timeouts, gaps, reach = 0, 0, [], []
    while played < episodes:
        g, r = nearest_gaps(env.unit_view())  # the state each agent acts in
        for e in range(n_envs):
            history[e].append((g[e], r[e]))
        values, avail = step_values(env, fields), env.get_avail_actions()
        actions = learner.act(acting, values, avail, 0, True, rng)
        _, terminated, infos = env.step(actions)
        done = np.flatnonzero(terminated)
        for e in done:
            if played < episodes:
                played += 1
                if infos[e].get("episode_limit", False):
                    timeouts += 1
                    for ge, re in history[e][-tail:]:
                        live = np.isfinite(ge)
                        gaps.append(ge[live])
                        reach.append(re[live])
            history[e] = []
        learner.reset_acting(acting, done)
    env.close()
    if not timeouts:
        return f"{model.name} (step {policy.t_env:,}): no episode of {played} timed out"
    g, r = np.concatenate(gaps), np.concatenate(reach)
    share = lambda m: f"{m.mean():.2f}"  # noqa: E731
    return (f"{model.name} (step {policy.t_env:,}): timeouts {timeouts}/{played}; over their last {tail} steps, "
            f"{len(g):,} agent-steps, the nearest enemy's gap: median {np.median(g):.1f}; within its reach "
            f"{share(g <= r)}, out of reach within {SIGHT:g} {share((g > r) & (g <= SIGHT))}, beyond "
            f"{SIGHT:g} {share(g > SIGHT)}")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run_dir", type=Path)
    p.add_argument("models", nargs="*", help="model files of the run, by name (default: its newest)")
    p.add_argument("--episodes", type=int, default=100, help="test episodes a model")
    p.add_argument("--tail", type=int, default=20, help="steps at the end of each timed-out episode")
    p.add_argument("--seed", type=int, default=4321, help="the test episodes' seed")
    a = p.parse_args()
    try:
        chosen = [checkpoint.checkpoint_dir(a.run_dir) / m for m in a.models] or [checkpoint.latest_model(a.run_dir)]
        for model in chosen:
            print(standoff(a.run_dir, model, a.episodes, a.seed, a.tail), flush=True)
    except (checkpoint.CheckpointError, FileNotFoundError) as exc:
        raise SystemExit(f"standoff: {exc}") from None
    return 0


if __name__ == "__main__":
    sys.exit(main())
