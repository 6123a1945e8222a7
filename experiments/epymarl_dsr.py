"""Does DSR inside the env (the gymnasium ids `smaclite_dsr/<scenario>-dsr<d>-v0`, for EPyMARL users)
learn like the package's DSR at the same budget? (issue 23; report: docs/results/epymarl-dsr/)

Two arms, 5 seeds each, MAPPO with the settings of experiments/cpu-dilemma.yaml's LBF groups
(standardise_rewards, 50 test episodes at every tenth of the budget): lbf-8x8-2p-2f-coop at 100k env
steps, DSR over {2, 4, 6, 8}; lbf-10x10-4p-2f-coop at 200k, DSR over {2, 4, 6, 8, 10}.

  package   smaclite-train's DSR: one SW-UCB shared by the 10 parallel envs, told the return of every
            training episode; test episodes at its best window mean, not told.
  env       the same trainer (train/loop.py's Run, unchanged) on 10 envs made from the id
            `smaclite_dsr/<scenario>-dsr<d>-v0`: each env its own SW-UCB over the same set, choosing at
            every reset and told every episode it plays, test episodes included.

The package's trainer builds its envs with `make_vec_env`, so for the env arm this script gives it
(through `loop.make_envs`) a VecEnv over the gymnasium envs that steps them as EPyMARL's parallel runner
does: an env whose episode ended waits until the next round resets all of them (the package's own
VecEnv starts a new, unrecorded episode instead, which here would be told to the env's controller), and
the test view, over the same 10 envs (EPyMARL tests on its training envs), plays exactly
test_episodes / 10 episodes in each. The trainer's own controller is fixed at d = 8 and ignored: the
envs choose. Both arms use the package's valid-action mask (gymma would report every action available;
cpu-dilemma.yaml explains why that condition learns little at 100k steps).

    python experiments/epymarl_dsr.py --out ~/smaclite-runs/epymarl-dsr              # about 25 min here
    python experiments/epymarl_dsr.py --out ~/smaclite-runs/epymarl-dsr --scenario lbf-10x10-4p-2f-coop
    python experiments/epymarl_dsr.py --out ~/smaclite-runs/epymarl-dsr --summary [--scenario ...]
    smaclite-train report ~/smaclite-runs/epymarl-dsr --out docs/results/epymarl-dsr

Each env arm run also writes `env_controllers.json`: every env's window statistics at the end.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import gymnasium
import numpy as np

from smaclite_dsr.envs.base import VecEnv
from smaclite_dsr.experiments import stats
from smaclite_dsr.experiments.records import discover
from smaclite_dsr.experiments.report import group
from smaclite_dsr.sight import paper_set, spec_from_cli
from smaclite_dsr.train import config as config_mod
from smaclite_dsr.train import loop

TASKS = {"lbf-8x8-2p-2f-coop": (8, 100_000), "lbf-10x10-4p-2f-coop": (10, 200_000)}
"""Scenario -> (d: DSR over the paper's set {2, 4, ..., d}, t_max), as in cpu-dilemma.yaml."""
SETTINGS = {"standardise_rewards": True, "test_episodes": 50}
TESTS = 10
"""Test points (and log lines) per run: every t_max / 10 steps."""
METHODS = {"package": "mappo+dsr", "env": "mappo+env_dsr"}
"""Arm -> the run folder's method name (`smaclite-train report` compares DSR against every other method)."""


class RunnerEnvs(VecEnv):
    """The package's VecEnv over gymnasium envs of this package, stepped as EPyMARL's parallel runner
    steps them: an env whose episode ended waits (its last observation shown, its actions ignored)
    until `reset()` restarts all envs; with `episodes`, each env plays that many back to back first.
    `set_sight_range` does nothing: the envs choose their own ranges."""

    def __init__(self, envs: list, episodes: int = 1):
        u = envs[0]
        self.envs, self.episodes = envs, episodes
        self.name, self.n_agents, self.n_actions = u.env.name, u.n_agents, u.n_actions
        self.obs_dim, self.state_dim, self.episode_limit = u.obs_dim, u.state_dim, u.episode_limit
        self.max_sight_range, self.return_scale = u.env.max_sight_range, u.env.vec.return_scale
        self._left = np.zeros(len(envs), dtype=np.int64)
        """Per env, the episodes it may still start before the next reset()."""
        self._waiting = np.zeros(len(envs), dtype=bool)
        super().__init__(len(envs), u.sight_range, autoreset=True)

    def reset(self, seed=None, sight_range=None):
        self._left[:] = self.episodes
        return super().reset(seed=seed)

    def set_sight_range(self, d, env_ids=None) -> None:
        pass

    def _seed(self, seed):
        seeds = np.random.SeedSequence(seed).generate_state(self.n_envs) if seed is not None else [None] * self.n_envs
        for env, s in zip(self.envs, seeds):
            env.seed(None if s is None else int(s))

    def _reset_envs(self, env_ids):
        for i in env_ids:
            self._waiting[i] = self._left[i] == 0
            if not self._waiting[i]:
                self._left[i] -= 1
                self.envs[i].reset()
                self._sight[i] = self.envs[i].sight_range

    def _step(self, actions):
        rewards, terminated, infos = np.zeros(self.n_envs), np.zeros(self.n_envs, dtype=bool), []
        for i, env in enumerate(self.envs):
            if self._waiting[i]:
                infos.append({})
                continue
            _, rewards[i], term, trunc, info = env.step(actions[i])
            terminated[i] = term or trunc
            infos.append(info)
        return rewards, terminated, infos

    def _compute_obs(self):
        return np.stack([env.get_obs() for env in self.envs])

    def _compute_state(self):
        return np.stack([env.get_state() for env in self.envs])

    def _compute_avail(self):
        return np.stack([env.get_avail_actions() for env in self.envs])


def env_arm_envs(cfg, env_id: str) -> list:
    """The trainer's two calls of make_envs (training, then testing) get two views of the same envs."""
    envs = [gymnasium.make(env_id).unwrapped for _ in range(cfg.parallel_envs)]
    views = iter([RunnerEnvs(envs), RunnerEnvs(envs, episodes=cfg.test_episodes // cfg.parallel_envs)])
    return envs, lambda *args, **kwargs: next(views)


def run(scenario: str, arm: str, seed: int, out: Path, t_max: int) -> None:
    d = TASKS[scenario][0]
    settings = {**SETTINGS, "test_interval": t_max // TESTS, "log_interval": t_max // TESTS}
    base = config_mod.resolve_config(scenario, "mappo", settings, {"seed": seed, "t_max": t_max})
    ranges = ",".join(f"{r:g}" for r in paper_set("lbf", d))
    sight = spec_from_cli(dsr=ranges, base=base.sight) if arm == "package" else spec_from_cli(sight=str(d),
                                                                                             base=base.sight)
    cfg = loop.resolve_sight(config_mod.replace(base, sight=sight))
    run_dir = out / scenario / METHODS[arm] / f"seed{seed}"
    if (run_dir / "config.yaml").exists():
        print(f"{run_dir} exists: skipped")
        return
    t0 = time.perf_counter()
    if arm == "package":
        result = loop.train(cfg, run_dir, progress=False)
    else:
        envs, make = env_arm_envs(cfg, f"smaclite_dsr/{scenario}-dsr{d}-v0")
        builder, loop.make_envs = loop.make_envs, make
        try:
            result = loop.train(cfg, run_dir, progress=False)
        finally:
            loop.make_envs = builder
        stats = [{f"{d:g}": list(v) for d, v in env.controller.stats().items()} for env in envs]
        (run_dir / "env_controllers.json").write_text(json.dumps(stats, indent=1))
    print(f"{arm} seed {seed}: test return {result['test/return_mean']:.3f} in {time.perf_counter() - t0:.0f} s",
          flush=True)


def best_ranges(run) -> str:
    """The range with the best window mean at the run's end: the package's controller's, or for the env
    arm how many of the 10 envs' controllers have each range as their best (`2:7/4:3`)."""
    path = run.run_dir / "env_controllers.json"
    if not path.is_file():
        last = json.loads((run.run_dir / "metrics.jsonl").read_text().splitlines()[-1])
        return f"{last['sight/eval_range']:g}"
    picks = [max(env, key=lambda d: np.nan_to_num(env[d][0], nan=-np.inf)) for env in json.loads(path.read_text())]
    return "/".join(f"{d}:{picks.count(d)}" for d in sorted(set(picks), key=float))


def summary(out: Path, scenario: str) -> None:
    """Per arm: each seed's final test return, IQM [95% CI] of the finals and of the means over training,
    the best range per seed, and P(env > package) on both scores."""
    metric = "test/return_mean"
    settings = {s.method: s for s in group(discover(out)) if s.scenario == scenario}
    arms = {arm: settings[method] for arm, method in METHODS.items()}
    print(f"{scenario}\n\n| arm | final test return, seeds " + ", ".join(str(r.seed) for r in arms["package"].runs)
          + " | final, IQM [95% CI] | mean over training, IQM [95% CI] | best range at the end, per seed |")
    print("|---|---|---|---|---|")
    for arm, s in arms.items():
        finals, means = s.finals(metric), s.means_over_training(metric)
        print(f"| {arm} | {', '.join(f'{v:.2f}' for v in finals)} | {stats.iqm(finals).text(2)} | "
              f"{stats.iqm(means).text(2)} | {'; '.join(best_ranges(r) for r in s.runs)} |")
    for label, scores in (("final", "finals"), ("mean over training", "means_over_training")):
        x, y = (getattr(arms[arm], scores)(metric) for arm in ("env", "package"))
        print(f"P(env > package), {label}: {stats.probability_of_improvement(x, y).text(2)}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--seeds", default="0-4", help="A-B or a list: 0,1,2")
    parser.add_argument("--arms", default="package,env")
    parser.add_argument("--scenario", default="lbf-8x8-2p-2f-coop", choices=sorted(TASKS))
    parser.add_argument("--t-max", type=int, help="default: the task's (100k on 8x8, 200k on 10x10)")
    parser.add_argument("--summary", action="store_true", help="print the report's table of the runs in OUT")
    args = parser.parse_args()
    if args.summary:
        summary(args.out, args.scenario)
        return
    a, _, b = args.seeds.partition("-")
    seeds = list(range(int(a), int(b) + 1)) if b else [int(s) for s in args.seeds.split(",")]
    for seed in seeds:
        for arm in args.arms.split(","):
            run(args.scenario, arm, seed, args.out, args.t_max or TASKS[args.scenario][1])


if __name__ == "__main__":
    main()
