"""Write a replay (animated GIF, or MP4 with the `video` extra) of one episode of a combat map under a
scripted policy: unit types as letters, attack and heal lines, sight circles, a header and a legend.

  smaclite-train replay 3s5z --out replay.gif --policy focus_fire --sight 6 --seed 0
  smaclite-train replay MMM2 --out replay.mp4          # needs: pip install 'smaclite-dsr[video]'
"""
from __future__ import annotations

import argparse

from smaclite_dsr.cli.errors import fail
from smaclite_dsr.envs import make_vec_env
from smaclite_dsr.envs.policies import POLICIES, RandomPolicy
from smaclite_dsr.envs.render import check_replay_path, write_replay
from smaclite_dsr.scenario import load_scenario


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="scenario name (see `smaclite-train scenarios`) or YAML path")
    parser.add_argument("--out", default="replay.gif", help="file to write, .gif or .mp4 (default: replay.gif)")
    parser.add_argument("--policy", default="focus_fire", choices=sorted(POLICIES),
                        help="scripted policy of the agents (default: focus_fire)")
    parser.add_argument("--sight", type=float, default=None, help="sight range d (default: the scenario's)")
    parser.add_argument("--seed", type=int, default=0, help="episode seed (default: 0)")
    parser.add_argument("--fps", type=int, default=8, help="frames per second (default: 8)")


def run(args: argparse.Namespace) -> int:
    try:
        check_replay_path(args.out)
    except (ValueError, RuntimeError) as exc:
        return fail(str(exc), "replay")
    scen = load_scenario(args.scenario)
    if scen.kind not in ("combat", "dynamic_team"):
        return fail(f"replay draws combat maps; {scen.name} is a {scen.kind} scenario", "replay")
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
