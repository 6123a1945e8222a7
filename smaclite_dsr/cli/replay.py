"""The `replay` command's run: play one episode under a scripted policy and write it (its arguments and `-h`
text: `cli.replay_args`)."""
from __future__ import annotations

import argparse

from smaclite_dsr.envs import make_vec_env
from smaclite_dsr.envs.policies import POLICIES, RandomPolicy
from smaclite_dsr.envs.render import write_replay


def run(args: argparse.Namespace) -> int:
    scen = args.scenario_loaded  # read and checked by `replay_args.check`, with the --out path
    env = make_vec_env(scen, 1, sight_range=args.sight, seed=args.seed, autoreset=False)
    env.reset()
    policy = RandomPolicy(args.seed) if POLICIES[args.policy] is RandomPolicy else POLICIES[args.policy]()
    frames = [env.render(0)]
    while True:
        _, terminated, infos = env.step(policy(env))
        frames.append(env.render(0))
        if terminated[0]:
            break
    ep = infos[0]["episode"]
    path = write_replay(frames, args.out, fps=args.fps)
    outcome = "won" if ep["battle_won"] else ("timed out" if ep["episode_limit"] else "lost")
    print(f"wrote {path} ({len(frames)} frames, {ep['length']} steps): {scen.name}, {args.policy} policy, "
          f"d={env.sight_range[0]:g}, {outcome}, return {ep['return']:.2f}")
    return 0
