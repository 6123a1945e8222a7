"""Write a replay (animated GIF, or MP4 with the `video` extra) of one episode of a combat map under a
scripted policy: unit types as letters, attack and heal lines, sight circles, a header and a legend.

  smaclite-train replay 3s5z --out replay.gif --policy focus_fire --sight 6 --seed 0
  smaclite-train replay MMM2 --out replay.mp4          # needs the video extra: pip install -e '.[video]'
"""
# (The docstring above is the command's `-h`.) The arguments live apart from the run (`cli.replay`), which
# loads the simulator, so `-h`, a bad --out and a grid-world scenario are answered in a fraction of a second.
from __future__ import annotations

import argparse

from smaclite_dsr.cli.values import FPS, SEED, SIGHT, replay_file
from smaclite_dsr.scenario import load_scenario

POLICY_NAMES = ("attack_nearest", "focus_fire", "kite", "random", "stop")
"""The scripted policies of `envs.policies.POLICIES` (named here so that -h loads no simulator)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="scenario name (see `smaclite-train scenarios`) or YAML path")
    parser.add_argument("--out", type=replay_file, default="replay.gif",
                        help="file to write, .gif or .mp4 (default: replay.gif)")
    parser.add_argument("--policy", default="focus_fire", choices=POLICY_NAMES,
                        help="scripted policy of the agents (default: focus_fire)")
    parser.add_argument("--sight", type=SIGHT, default=None, help="sight range d (default: the scenario's)")
    parser.add_argument("--seed", type=SEED, default=0, help="episode seed (default: 0)")
    parser.add_argument("--fps", type=FPS, default=8, help="frames per second (default: 8)")


def check(args: argparse.Namespace) -> None:
    """The scenario (`args.scenario_loaded`), before the simulator loads (--out: checked as it parses)."""
    scen = load_scenario(args.scenario)
    if scen.kind not in ("combat", "dynamic_team"):
        raise ValueError(f"replay draws combat maps; {scen.name} is a {scen.kind} scenario")
    args.scenario_loaded = scen
