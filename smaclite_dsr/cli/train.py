"""Train a run: smaclite-train SCENARIO TRAINER [options], or continue one: smaclite-train --resume RUN_DIR.

The run goes to OUT/<scenario>/<trainer>/<variant>/seed<k>/ (variant: sight9, dsr3-6-9, schedule2-4-6-8-10),
which holds config.yaml (the full resolved config, written first), TensorBoard event files,
metrics.jsonl (one line per test point) and checkpoints/.

Examples:
  smaclite-train lbf-10x10-4p-2f-coop qmix --dsr 2,4,6,8,10
  smaclite-train 8m_vs_9m qmix --sight 21 --dsr 3,6,9,12,15,18,21 --seed 1
  smaclite-train 5m_vs_6m vdn --schedule 3,6,9 --t-max 500000 --set lr=0.001 --set env_args.state=global
  smaclite-train lbf-10x10-4p-2f-coop mappo --dsr 2,4,6,8,10
  smaclite-train --resume runs/8m_vs_9m/qmix/dsr3-6-9-12-15-18-21/seed1
"""
from __future__ import annotations

import argparse
import dataclasses
import shutil
import sys
from pathlib import Path

from smaclite_dsr.scenario import known_scenarios
from smaclite_dsr.sight import spec_from_cli
from smaclite_dsr.train import checkpoint
from smaclite_dsr.train import config as config_mod
from smaclite_dsr.train.run_lock import RunLockedError, check_free
from smaclite_dsr.validate import ConfigError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", nargs="?", help="scenario name (see `smaclite-train scenarios`) or YAML path")
    parser.add_argument("trainer", nargs="?", help="trainer name (a file of trainers/: qmix, vdn, iql, ippo, mappo) "
                                                   "or YAML path")
    sight = parser.add_argument_group("sight range (default: the scenario's fixed range)")
    sight.add_argument("--sight", metavar="D", help="fixed sight range D; with --dsr/--schedule, names the setting "
                                                    "and must be the set's largest range")
    sight.add_argument("--dsr", metavar="D1,D2,..", help="DSR: SW-UCB chooses each episode's range from this set")
    sight.add_argument("--schedule", metavar="D1,D2,..", help="fixed schedule: the ranges in turn over equal phases")
    sight.add_argument("--ucb-c", type=float, metavar="C", help="SW-UCB exploration constant (default 2)")
    sight.add_argument("--ucb-window", type=int, metavar="W", help="SW-UCB window in episodes (default 5000)")
    parser.add_argument("--t-max", type=int, metavar="N", help="training env steps (also extends a resumed run)")
    parser.add_argument("--seed", type=int, metavar="K", help="run seed (default 0)")
    parser.add_argument("--out", default="runs", metavar="DIR", help="folder of runs (default: runs)")
    parser.add_argument("--variant", metavar="NAME", help="run folder name instead of the sight setting's")
    parser.add_argument("--device", choices=["cpu", "cuda"], help="torch device (default cpu)")
    parser.add_argument("--threads", type=int, metavar="N", help="torch threads (default: the config's, 1)")
    parser.add_argument("--set", action="extend", nargs="+", default=[], metavar="KEY=VALUE",
                        help="override settings (one or more, repeatable; values are YAML); keys are listed below")
    parser.add_argument("--resume", metavar="RUN_DIR", help="continue the run in RUN_DIR from its last checkpoint")
    parser.add_argument("--overwrite", action="store_true", help="replace an existing run folder")
    parser.add_argument("--no-progress", action="store_true", help="no progress line on stderr")
    keys = config_mod.known_keys()
    width = max(map(len, keys))
    parser.epilog = "settings for --set KEY=VALUE:\n" + "\n".join(f"  {k:<{width}}  {doc}" for k, doc in keys.items())


def _algo_label(algo) -> str:
    """What tells the trainers of one learner family apart: the mixer (Q-learning) or the critic (PPO)."""
    names = {f.name for f in dataclasses.fields(algo)}
    return ", ".join(f"{key} {getattr(algo, key)}" for key in ("mixer", "critic_type") if key in names)


def _error(message: str) -> int:
    print(f"smaclite-train: error: {message}", file=sys.stderr)
    return 2


def run(args: argparse.Namespace) -> int:
    from smaclite_dsr.train.loop import resolve_sight, run_dir_for, scenario_label, train

    try:
        if args.resume:
            cfg, run_dir = _resume_config(args)
        else:
            cfg, run_dir = _new_config(args)
    except (ConfigError, ValueError) as exc:
        return _error(str(exc))
    if not args.resume:
        try:
            cfg = resolve_sight(cfg)
        except (ConfigError, ValueError) as exc:
            return _error(str(exc))
        run_dir = run_dir_for(cfg, args.out, args.variant)
        try:
            check_free(run_dir)  # a live writer is named, whatever else the folder holds
        except RunLockedError as exc:
            return _error(str(exc))
        if (run_dir / "config.yaml").exists():
            if not args.overwrite:
                return _error(f"{run_dir} already holds a run: continue it with --resume {run_dir}, "
                              "or pass --overwrite (or another --variant/--seed)")
            shutil.rmtree(run_dir)
    print(f"run {run_dir}\n  {scenario_label(cfg.scenario)} | {cfg.trainer} ({cfg.learner}, {_algo_label(cfg.algo)}) | "
          f"sight {cfg.sight.mode} {','.join(f'{d:g}' for d in cfg.sight.ranges)} | t_max {cfg.t_max:,} | "
          f"seed {cfg.seed} | {cfg.device}", file=sys.stderr)
    try:
        result = train(cfg, run_dir, resume=bool(args.resume), progress=not args.no_progress)
    except ValueError as exc:
        return _error(str(exc))
    line = f"step {cfg.t_max:,}: test return {result.get('test/return_mean', float('nan')):.4f}"
    if "test/win_rate" in result:
        line += f", win rate {result['test/win_rate']:.3f}"
    print(f"{line} (d = {result.get('sight/eval_range', float('nan')):g}); logs in {run_dir}")
    return 0


def _new_config(args: argparse.Namespace):
    if not args.scenario or not args.trainer:
        raise ConfigError("give a SCENARIO and a TRAINER (e.g. smaclite-train 5m_vs_6m qmix), or --resume RUN_DIR; "
                          f"scenarios: {', '.join(known_scenarios())}; trainers: "
                          f"{', '.join(config_mod.known_trainers())}")
    set_items = config_mod.parse_set(args.set)
    flags = {"seed": args.seed, "t_max": args.t_max, "device": args.device, "torch_threads": args.threads}
    base = config_mod.resolve_config(args.scenario, args.trainer, set_items, flags)
    sight = spec_from_cli(args.sight, args.dsr, args.schedule, args.ucb_c, args.ucb_window, base=base.sight)
    return config_mod.replace(base, sight=sight), None


def _resume_config(args: argparse.Namespace):
    changed = [flag for flag, value in (("SCENARIO", args.scenario), ("--sight", args.sight), ("--dsr", args.dsr),
                                        ("--schedule", args.schedule), ("--ucb-c", args.ucb_c),
                                        ("--ucb-window", args.ucb_window), ("--seed", args.seed),
                                        ("--variant", args.variant), ("--set", args.set or None))
               if value is not None]
    if changed:
        raise ConfigError(f"--resume continues a run with its own config.yaml; drop {', '.join(changed)} "
                          "(only --t-max, --device, --threads and --no-progress may change)")
    run_dir = Path(args.resume)
    cfg = config_mod.load_run_config(run_dir)
    if not checkpoint.has_resume(run_dir):
        raise ConfigError(f"{run_dir}: no checkpoint to resume from (checkpoints/resume_<step>.pt)")
    changes = {k: v for k, v in (("t_max", args.t_max), ("device", args.device), ("torch_threads", args.threads))
               if v is not None}
    return config_mod.replace(cfg, **changes), run_dir
