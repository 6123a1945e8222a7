"""The `eval` command's run: load the run's policy and play its test episodes (its arguments and `-h`
text: `cli.evaluate_args`)."""
from __future__ import annotations

import argparse
import json

import torch

from smaclite_dsr.cli.errors import fail
from smaclite_dsr.envs.render import write_replay
from smaclite_dsr.sight import check_ranges
from smaclite_dsr.train.evaluation import record_episode, run_test_episodes
from smaclite_dsr.train.policy import load_policy
from smaclite_dsr.train.rollout import make_envs
from smaclite_dsr.validate import ConfigError


def run(args: argparse.Namespace) -> int:
    cfg = args.config  # read and checked, with --model, --gif and --epsilon, by `evaluate_args.check`
    try:
        policy = load_policy(args.run_dir, args.model, args.device, cfg=cfg)  # a damaged file: the newest intact one
    except (ConfigError, FileNotFoundError, ValueError) as exc:
        return fail(str(exc), "eval")
    torch.set_num_threads(cfg.torch_threads)
    episodes = args.episodes or cfg.test_episodes
    n_envs = min(args.envs or cfg.test_parallel_envs, episodes)
    try:
        env = make_envs(cfg, n_envs, seed=args.seed)
    except ValueError as exc:
        return fail(str(exc), "eval")
    if args.sight is not None:
        try:
            check_ranges([args.sight], "--sight", servable=env.max_sight_range, scenario=str(cfg.scenario))
        except ValueError as exc:
            env.close()
            return fail(str(exc), "eval")
    sight = policy.eval_sight(args.sight)
    d = float(args.sight) if args.sight is not None else policy.eval_ranges()
    shown = ", ".join(f"{g} {x:g}" for g, x in d.items()) if isinstance(d, dict) else f"{d:g}"

    result = run_test_episodes(policy.learner, env, episodes, sight, args.seed)
    env.close()
    summary = {"checkpoint": str(policy.path), "t_env": policy.t_env, "sight_range": d,
               "episodes": result["episodes"], "return_mean": result["return_mean"],
               "return_std": result["return_std"], "ep_length_mean": result["ep_length_mean"]}
    if "win_rate" in result:
        summary["win_rate"] = result["win_rate"]
    if args.gif:
        gif_env = make_envs(cfg, 1, seed=args.seed, autoreset=False)
        try:
            frames, ep = record_episode(policy.learner, gif_env, sight, args.seed)
        except NotImplementedError as exc:
            return fail(f"--gif: {exc}", "eval")
        finally:
            gif_env.close()
        summary["gif"] = str(write_replay(frames, args.gif))
    if args.json:
        print(json.dumps(summary))
    else:
        line = (f"{cfg.scenario} | {cfg.trainer} | {policy.path.name} (step {summary['t_env']:,}) | d = {shown} | "
                f"{summary['episodes']} episodes: return {summary['return_mean']:.4f} ± {summary['return_std']:.4f}")
        if "win_rate" in summary:
            line += f", win rate {summary['win_rate']:.3f}"
        line += f", length {summary['ep_length_mean']:.1f}"
        if args.gif:
            line += f"\nreplay: {summary['gif']}"
        print(line)
    return 0
