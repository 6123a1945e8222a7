"""Train a run: smaclite-train SCENARIO TRAINER [options], or continue one: smaclite-train --resume RUN_DIR.

The run goes to OUT/<scenario>/<trainer>/<variant>/seed<k>/ (variant: sight9, dsr3-6-9, schedule2-4-6-8-10),
which holds config.yaml (the full resolved config, written first), TensorBoard event files,
metrics.jsonl (one line per test point) and checkpoints/.

Examples (each trainer's default budget, t_max, and its wall time on a 2-core CPU):
  smaclite-train lbf-8x8-2p-2f-coop qmix --dsr 2,4,6,8 --t-max 20000    # a quick look: about a minute
  smaclite-train lbf-10x10-4p-2f-coop qmix --dsr 2,4,6,8,10             # 2.05M steps: about 3 hours
  smaclite-train 8m_vs_9m qmix --sight 21 --dsr 3,6,9,12,15,18,21 --seed 1 # 2.05M steps: about 3.5 hours
  smaclite-train MMM2 qmix --dsr-per-type marine=3,6,9 marauder=3,6,9 medivac=6,9,12  # per-type DSR
  smaclite-train 3s5z mappo --dsr 1:21 --controller halving --sight-cost range --cost-lambda 0.005
  smaclite-train 5m_vs_6m vdn --schedule 3,6,9 --t-max 500000 --set lr=0.001 --set env_args.state=global
  smaclite-train lbf-10x10-4p-2f-coop mappo --dsr 2,4,6,8,10            # 20.05M steps: about 8 hours
  smaclite-train --resume runs/8m_vs_9m/qmix/dsr3-6-9-12-15-18-21/seed1  # continue a killed run
A run estimated to take over an hour says so once its early speed is measured.
`smaclite-train SCENARIO TRAINER -h` lists every setting with its value for that scenario and trainer.
"""
# (The docstring above is the command's `-h`.) This module holds the command's arguments and the config
# they give, and loads neither torch nor a simulator: the dispatcher (`cli/__init__.py`) parses a run's
# command line here and checks its config (the names, each `--set` key and value, the sight flags)
# before it loads `cli.train`, which trains. So a mistake is answered in a fraction of a second.
from __future__ import annotations

import argparse
from pathlib import Path

from smaclite_dsr.cli.values import COUNT, SEED, device, integer, number, output_folder
from smaclite_dsr.output_paths import check_new_path, name_problem
from smaclite_dsr.paths import known_trainers
from smaclite_dsr.scenario import known_scenarios, load_scenario, scenario_label
from smaclite_dsr.sight import CONTROLLERS
from smaclite_dsr.sight.cost import COSTS
from smaclite_dsr.sight.grammar import CLI_SPELLING, as_items, cli_modifiers, parse_sight
from smaclite_dsr.train import config as config_mod
from smaclite_dsr.train.checkpoint_files import resume_step
from smaclite_dsr.validate import ConfigError

USAGE = ("smaclite-train SCENARIO TRAINER [options]\n"
         "       smaclite-train --resume RUN_DIR [--t-max N]\n"
         "       smaclite-train SUBCOMMAND [options]   (smaclite-train -h lists them)")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.usage = USAGE
    parser.add_argument("scenario", nargs="?", metavar="SCENARIO",
                        help="scenario name (see `smaclite-train scenarios`) or YAML path")
    parser.add_argument("trainer", nargs="?", metavar="TRAINER",
                        help=f"trainer name, a file of trainers/ ({', '.join(known_trainers())}), "
                             "or YAML path")
    sight = parser.add_argument_group("sight range (default: the scenario's fixed range)")
    sight.add_argument("--sight", metavar="D", help="fixed sight range D; with --dsr/--schedule, names the setting "
                                                    "and must be the set's largest range")
    sight.add_argument("--dsr", metavar="D1,D2,..", help="DSR: SW-UCB chooses each episode's range from this set")
    sight.add_argument("--schedule", metavar="D1,D2,..", help="fixed schedule: the ranges in turn over equal phases")
    sight.add_argument("--ucb-c", type=number(0.0, 1e6, what="an exploration constant"), metavar="C",
                       help="SW-UCB exploration constant (default 2)")
    sight.add_argument("--ucb-window", type=integer(1, 10 ** 9, "a window of episodes"), metavar="W",
                       help="SW-UCB window in episodes (default 5000)")
    sight.add_argument("--dsr-per-type", nargs="+", metavar="GROUP=D1,D2,..",
                       help="per-type DSR: one SW-UCB per group, a group being a unit type or agent<i> "
                            "(e.g. marine=3,6,9 medivac=6,9,12)")
    sight.add_argument("--dsr-joint", action="store_true", help="per-type DSR with one SW-UCB over the product of "
                                                                "the groups' sets")
    sight.add_argument("--controller", choices=list(CONTROLLERS), help="the bandit of --dsr (default swucb, the "
                                                                       "paper's); its constants: --set sight.KEY=VALUE")
    sight.add_argument("--sight-cost", choices=COSTS, help="sensing cost in the DSR objective: range (d), area (d^2) "
                                                           "or table (--set sight.cost_table={3: 0.1, ...})")
    sight.add_argument("--cost-lambda", type=number(0.0, 1e6, what="a cost weight"), metavar="L",
                       help="weight of the sensing cost: the controller "
                            "maximises scaled return - L * cost(d)")
    parser.add_argument("--t-max", type=COUNT, metavar="N", help="training env steps (also extends a resumed run)")
    parser.add_argument("--seed", type=SEED, metavar="K", help="run seed (default 0)")
    parser.add_argument("--out", type=output_folder, default="runs", metavar="DIR",
                        help="folder of runs (default: runs)")
    parser.add_argument("--variant", metavar="NAME", help="run folder name instead of the sight setting's")
    parser.add_argument("--device", type=device, choices=["cpu", "cuda"], help="torch device (default cpu)")
    parser.add_argument("--threads", type=integer(1, 4096, "a number of threads"), metavar="N",
                        help="torch threads (default: the config's, 1)")
    parser.add_argument("--set", action="extend", nargs="+", default=[], metavar="KEY=VALUE",
                        help="override settings (one or more, repeatable; values are YAML); keys are listed below")
    parser.add_argument("--resume", metavar="RUN_DIR", help="continue the run in RUN_DIR from its last checkpoint "
                                                            "(a finished run is left as it is)")
    parser.add_argument("--overwrite", action="store_true", help="replace an existing run folder")
    parser.add_argument("--no-progress", action="store_true", help="no progress line (nor time warning) on stderr")
    keys = config_mod.known_keys()
    width = max(map(len, keys))
    parser.epilog = ("settings for --set KEY=VALUE (every trainer's; `smaclite-train SCENARIO TRAINER -h` shows "
                     "one trainer's with their values):\n"
                     + "\n".join(f"  {k:<{width}}  {doc}" for k, doc in keys.items()))


def check(args: argparse.Namespace) -> None:
    """The run's config (`args.config`), before torch and the simulators load: a new run's resolved from
    its command line, a resumed run's read from its folder; a new run's folder must be one it can make."""
    if args.variant is not None and (problem := name_problem(args.variant)) is not None:
        raise ConfigError(f"--variant {args.variant[:60]!r}{'...' if len(args.variant) > 60 else ''}: {problem}; "
                          "a variant is one folder name, e.g. --variant dsr-wide")
    args.config = resumed_config(args) if args.resume else new_config(args)
    if not args.resume:
        check_run_folder(args.config, args.out, args.variant)


def check_run_folder(cfg, out: str, variant: str | None) -> Path:
    """OUT/<scenario>/<trainer>/<variant>/seed<k>, refused when it cannot be made (a name over the OS's
    limit, OUT under a file); the variant is the sight setting's where the command line gives the set
    (a bare fixed range is named once the scenario's default is known, `cli.train.run`)."""
    try:
        run_dir = config_mod.run_dir_for(cfg, out, variant or (None if cfg.sight.ranges else "sight0"))
        if variant or cfg.sight.ranges:
            return check_new_path(run_dir, "the run folder", folder=True)
        check_new_path(run_dir.parent.parent, "the run folder", folder=True)  # its variant: once d is known
        return run_dir
    except ValueError as exc:
        long_name = "NAME_MAX" in str(exc) and not variant
        raise ConfigError(f"{exc}{' (named for the sight setting: give a shorter one with --variant NAME)' * long_name}"
                          ) from None


def resumed_config(args: argparse.Namespace):
    """The config of the run in `--resume RUN_DIR`, with the flags `--resume` may change applied."""
    changed = [flag for flag, value in (("SCENARIO", args.scenario), ("--sight", args.sight), ("--dsr", args.dsr),
                                        ("--schedule", args.schedule), ("--ucb-c", args.ucb_c),
                                        ("--ucb-window", args.ucb_window), ("--seed", args.seed),
                                        ("--dsr-per-type", args.dsr_per_type), ("--dsr-joint", args.dsr_joint or None),
                                        ("--controller", args.controller), ("--sight-cost", args.sight_cost),
                                        ("--cost-lambda", args.cost_lambda),
                                        ("--variant", args.variant), ("--set", args.set or None))
               if value is not None]
    if changed:
        raise ConfigError(f"--resume continues a run with its own config.yaml; drop {', '.join(changed)} "
                          "(only --t-max, --device, --threads and --no-progress may change)")
    cfg = config_mod.load_run_config(Path(args.resume))
    changes = {k: v for k, v in (("t_max", args.t_max), ("device", args.device), ("torch_threads", args.threads))
               if v is not None}
    if args.threads is not None and args.threads < 1:
        raise ConfigError(f"--threads: expected a positive integer, got {args.threads}")
    if args.t_max is not None and not 1 <= args.t_max <= config_mod.MAX_T_MAX:
        raise ConfigError(f"--t-max: expected an integer in 1..{config_mod.MAX_T_MAX:,} (10^12 env steps), "
                          f"got {args.t_max}")
    step = resume_step(args.resume)
    if args.t_max is not None and step is not None and args.t_max < step:
        raise ConfigError(f"--t-max {args.t_max:,}: below the step of the run's newest checkpoint ({step:,}); a "
                          f"resumed run only goes on (its t_max is {cfg.t_max:,}): give a larger --t-max or none")
    return config_mod.check_threads(config_mod.replace(cfg, **changes), "--threads")


def new_config(args: argparse.Namespace):
    """A new run's config from its command line (all layers, checked), before its sight set meets the env."""
    if not args.scenario or not args.trainer:
        raise ConfigError("give a SCENARIO and a TRAINER (e.g. smaclite-train 5m_vs_6m qmix), or --resume RUN_DIR; "
                          f"scenarios: {', '.join(known_scenarios())}; trainers: "
                          f"{', '.join(known_trainers())}")
    set_items = config_mod.parse_set(args.set)
    sight = parse_sight(cli_modifiers(args.sight, args.dsr, args.schedule, args.dsr_per_type, args.dsr_joint,
                                      args.controller, args.ucb_c, args.ucb_window, args.sight_cost, args.cost_lambda),
                        spelling=CLI_SPELLING)
    flags = {"seed": args.seed, "t_max": args.t_max, "device": args.device, "torch_threads": args.threads,
             **{f"sight.{key}": value for key, value in as_items(sight).items()}}  # over --set sight.KEY
    cfg = config_mod.resolve_config(args.scenario, args.trainer, set_items, flags)
    kind = load_scenario(cfg.scenario).kind
    if cfg.test_generalisation and kind != "dynamic_team":
        raise ConfigError(f"test_generalisation: {scenario_label(cfg.scenario)} is a {kind} map; only dynamic-team "
                          "maps have test_sizes to generalise to")
    return cfg
