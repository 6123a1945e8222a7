"""List the scenarios (files in scenarios/) with their sizes: agents, enemies or objects, actions,
observation and state sizes, episode limit and default sight range."""
from __future__ import annotations

import argparse

from smaclite_dsr.envs import make_env
from smaclite_dsr.scenario import known_scenarios, load_scenario


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--state", default="concat_obs", choices=["concat_obs", "global"],
                        help="state used for the state size column of combat maps (default: concat_obs)")


def run(args: argparse.Namespace) -> int:
    rows = [("scenario", "kind", "agents", "actions", "obs", "state", "limit", "sight", "description")]
    for name in known_scenarios():
        scen = load_scenario(name)
        kwargs = {"state": args.state} if scen.kind == "combat" else {}
        info = make_env(scen, **kwargs).get_env_info()
        rows.append((name, scen.kind, str(info["n_agents"]), str(info["n_actions"]), str(info["obs_shape"]),
                     str(info["state_shape"]), str(info["episode_limit"]), f"{scen.sight_range:g}",
                     scen.description))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]) - 1)]
    for r in rows:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths)) + "  " + r[-1])
    return 0
