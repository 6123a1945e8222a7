"""Does DSR inside the env (the gymnasium ids `smaclite_dsr/<scenario>-dsr<d>-v0`, for EPyMARL users)
learn like the package's DSR at the same budget? (issue 23; report: docs/results/epymarl-dsr/)

Two arms, 5 seeds each, MAPPO on lbf-8x8-2p-2f-coop at 100k env steps with the settings of
experiments/cpu-dilemma.yaml's lbf-8x8 group (standardise_rewards, 50 test episodes every 10k steps):

  package   smaclite-train's DSR: one SW-UCB over {2, 4, 6, 8} shared by the 10 parallel envs, told the
            return of every training episode; test episodes at its best window mean, not told.
  env       the same trainer (train/loop.py's Run, unchanged) on 10 envs made from the id
            `smaclite_dsr/lbf-8x8-2p-2f-coop-dsr8-v0`: each env its own SW-UCB over {2, 4, 6, 8}, choosing
            at every reset and told every episode it plays, test episodes included.

The package's trainer builds its envs with `make_vec_env`, so for the env arm this script gives it
(through `loop.make_envs`) a VecEnv over the gymnasium envs that steps them as EPyMARL's parallel runner
does: an env whose episode ended waits until the next round resets all of them (the package's own
VecEnv starts a new, unrecorded episode instead, which here would be told to the env's controller), and
the test view, over the same 10 envs (EPyMARL tests on its training envs), plays exactly
test_episodes / 10 episodes in each. The trainer's own controller is fixed at d = 8 and ignored: the
envs choose. Both arms use the package's valid-action mask (gymma would report every action available;
cpu-dilemma.yaml explains why that condition learns little at 100k steps).

    python experiments/epymarl_dsr.py --out ~/smaclite-runs/epymarl-dsr --seeds 0-4   # about 30 min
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

import smaclite_dsr  # noqa: F401  (registers the ids)
from smaclite_dsr.envs.base import VecEnv
from smaclite_dsr.sight import spec_from_cli
from smaclite_dsr.train import config as config_mod
from smaclite_dsr.train import loop

SCENARIO = "lbf-8x8-2p-2f-coop"
ENV_ID = f"smaclite_dsr/{SCENARIO}-dsr8-v0"
RANGES = "2,4,6,8"
T_MAX = 100_000
SETTINGS = {"standardise_rewards": True, "test_episodes": 50, "test_interval": 10_000, "log_interval": 10_000}
METHODS = {"package": "mappo+dsr", "env": "mappo+env_dsr8"}
"""Arm -> the run folder's method name (`smaclite-train report` compares DSR against every other method)."""


class RunnerEnvs(VecEnv):
    """The package's VecEnv over gymnasium envs of this package, stepped as EPyMARL's parallel runner
    steps them: an env whose episode ended waits (its last observation shown, its actions ignored)
    until `reset()` restarts all envs; with `episodes`, each env plays that many back to back first.
    `set_sight_range` does nothing: the envs choose their own ranges."""

    def __init__(self, envs: list, episodes: int = 1):
        u = envs[0]
        self.envs, self.episodes = envs, episodes
        self.name, self.n_agents, self.n_actions = SCENARIO, u.n_agents, u.n_actions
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


def env_arm_envs(cfg) -> list:
    """The trainer's two calls of make_envs (training, then testing) get two views of the same envs."""
    envs = [gymnasium.make(ENV_ID).unwrapped for _ in range(cfg.parallel_envs)]
    views = iter([RunnerEnvs(envs), RunnerEnvs(envs, episodes=cfg.test_episodes // cfg.parallel_envs)])
    return envs, lambda *args, **kwargs: next(views)


def run(arm: str, seed: int, out: Path, t_max: int = T_MAX) -> None:
    base = config_mod.resolve_config(SCENARIO, "mappo", SETTINGS, {"seed": seed, "t_max": t_max})
    sight = spec_from_cli(dsr=RANGES, base=base.sight) if arm == "package" else spec_from_cli(sight="8",
                                                                                             base=base.sight)
    cfg = loop.resolve_sight(config_mod.replace(base, sight=sight))
    run_dir = out / SCENARIO / METHODS[arm] / f"seed{seed}"
    if (run_dir / "config.yaml").exists():
        print(f"{run_dir} exists: skipped")
        return
    t0 = time.perf_counter()
    if arm == "package":
        result = loop.train(cfg, run_dir, progress=False)
    else:
        envs, make = env_arm_envs(cfg)
        builder, loop.make_envs = loop.make_envs, make
        try:
            result = loop.train(cfg, run_dir, progress=False)
        finally:
            loop.make_envs = builder
        stats = [{f"{d:g}": list(v) for d, v in env.controller.stats().items()} for env in envs]
        (run_dir / "env_controllers.json").write_text(json.dumps(stats, indent=1))
    print(f"{arm} seed {seed}: test return {result['test/return_mean']:.3f} in {time.perf_counter() - t0:.0f} s",
          flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--seeds", default="0-4", help="A-B or a list: 0,1,2")
    parser.add_argument("--arms", default="package,env")
    parser.add_argument("--t-max", type=int, default=T_MAX)
    args = parser.parse_args()
    a, _, b = args.seeds.partition("-")
    seeds = list(range(int(a), int(b) + 1)) if b else [int(s) for s in args.seeds.split(",")]
    for seed in seeds:
        for arm in args.arms.split(","):
            run(arm, seed, args.out, args.t_max)


if __name__ == "__main__":
    main()
