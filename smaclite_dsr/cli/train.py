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
from __future__ import annotations

import argparse
import dataclasses
import shutil
import sys
from pathlib import Path

import yaml

from smaclite_dsr.cli.errors import fail
from smaclite_dsr.envs.combat import kernel_cache
from smaclite_dsr.paths import known_trainers
from smaclite_dsr.scenario import known_scenarios, load_scenario, scenario_label
from smaclite_dsr.sight import CONTROLLERS
from smaclite_dsr.sight.cost import COSTS
from smaclite_dsr.sight.grammar import CLI_SPELLING, as_items, cli_modifiers, parse_sight
from smaclite_dsr.train import checkpoint, files
from smaclite_dsr.train import config as config_mod
from smaclite_dsr.train.loop import finished_step, resolve_sight, run_dir_for, train
from smaclite_dsr.train.run_lock import RunLockedError, check_free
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
    sight.add_argument("--ucb-c", type=float, metavar="C", help="SW-UCB exploration constant (default 2)")
    sight.add_argument("--ucb-window", type=int, metavar="W", help="SW-UCB window in episodes (default 5000)")
    sight.add_argument("--dsr-per-type", nargs="+", metavar="GROUP=D1,D2,..",
                       help="per-type DSR: one SW-UCB per group, a group being a unit type or agent<i> "
                            "(e.g. marine=3,6,9 medivac=6,9,12)")
    sight.add_argument("--dsr-joint", action="store_true", help="per-type DSR with one SW-UCB over the product of "
                                                                "the groups' sets")
    sight.add_argument("--controller", choices=list(CONTROLLERS), help="the bandit of --dsr (default swucb, the "
                                                                       "paper's); its constants: --set sight.KEY=VALUE")
    sight.add_argument("--sight-cost", choices=COSTS, help="sensing cost in the DSR objective: range (d), area (d^2) "
                                                           "or table (--set sight.cost_table={3: 0.1, ...})")
    sight.add_argument("--cost-lambda", type=float, metavar="L", help="weight of the sensing cost: the controller "
                                                                      "maximises scaled return - L * cost(d)")
    parser.add_argument("--t-max", type=int, metavar="N", help="training env steps (also extends a resumed run)")
    parser.add_argument("--seed", type=int, metavar="K", help="run seed (default 0)")
    parser.add_argument("--out", default="runs", metavar="DIR", help="folder of runs (default: runs)")
    parser.add_argument("--variant", metavar="NAME", help="run folder name instead of the sight setting's")
    parser.add_argument("--device", choices=["cpu", "cuda"], help="torch device (default cpu)")
    parser.add_argument("--threads", type=int, metavar="N", help="torch threads (default: the config's, 1)")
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


def _yaml(value) -> str:
    if isinstance(value, tuple):
        value = list(value)
    text = yaml.safe_dump(value, default_flow_style=True, width=10_000).strip()
    return text.removesuffix("...").strip()


def settings_epilog(scenario: str, trainer: str) -> str:
    """Every setting of TRAINER on SCENARIO with its resolved value (all layers but the command line)."""
    cfg = resolve_sight(config_mod.resolve_config(scenario, trainer))
    docs = {**config_mod.known_keys(), **config_mod.field_docs(type(cfg.algo))}  # this learner's own docs
    flat = cfg.to_dict()
    rows = [(k, _yaml(v)) for k, v in flat.items() if k not in ("scenario", "trainer", "sight", "env_args")]
    rows += [(f"sight.{k}", _yaml(v)) for k, v in flat["sight"].items()]
    rows += [(f"env_args.{k}", _yaml(v)) for k, v in flat["env_args"].items()] or [("env_args.KEY", "(none set)")]
    width = max(len(f"{k} = {v}") for k, v in rows)
    lines = [f"  {f'{k} = {v}':<{width}}  {docs.get(k, docs['env_args.KEY'])}" for k, v in rows]
    return (f"settings of {cfg.trainer} on {scenario_label(scenario)} ({cfg.learner}), with their values "
            f"(defaults < trainers/{cfg.trainer}.yaml < its env_overrides for this kind); change one with "
            f"--set KEY=VALUE:\n" + "\n".join(lines))


def explain(parser: argparse.ArgumentParser, argv: list[str]) -> None:
    """Before `-h` is handled: with a SCENARIO and a TRAINER given, list that run's settings and values."""
    try:
        known, _ = parser.parse_known_args([a for a in argv if a not in ("-h", "--help")])
    except SystemExit:  # a malformed option: argparse has said so; -h then shows the general help
        return
    if not (known.scenario and known.trainer):
        return
    try:
        parser.epilog = settings_epilog(known.scenario, known.trainer)
    except (ConfigError, ValueError) as exc:
        parser.epilog = f"cannot list the settings of {known.trainer} on {known.scenario}: {exc}"


def _algo_label(algo) -> str:
    """What tells the trainers of one learner family apart: the mixer (Q-learning) or the critic (PPO)."""
    names = {f.name for f in dataclasses.fields(algo)}
    return ", ".join(f"{key} {getattr(algo, key)}" for key in ("mixer", "critic_type") if key in names)


def run(args: argparse.Namespace) -> int:
    try:
        if args.resume:
            cfg, run_dir = _resume_config(args)
        else:
            cfg, run_dir = _new_config(args)
    except (ConfigError, ValueError) as exc:
        return fail(str(exc))
    if not args.resume:
        try:
            cfg = resolve_sight(cfg)
        except (ConfigError, ValueError) as exc:
            return fail(str(exc))
        run_dir = run_dir_for(cfg, args.out, args.variant)
        try:
            check_free(run_dir)  # a live writer is named, whatever else the folder holds
        except RunLockedError as exc:
            return fail(str(exc))
        if (run_dir / "config.yaml").exists():
            if not args.overwrite:
                return fail(f"{run_dir} already holds a run: continue it with --resume {run_dir}, "
                              "or pass --overwrite (or another --variant/--seed)")
            try:
                with files.writing(run_dir):
                    shutil.rmtree(run_dir)
            except OSError as exc:
                return fail(str(exc))
    print(f"run {run_dir}\n  {scenario_label(cfg.scenario)} | {cfg.trainer} ({cfg.learner}, {_algo_label(cfg.algo)}) | "
          f"sight {cfg.sight.variant()} | t_max {cfg.t_max:,} | "
          f"seed {cfg.seed} | {cfg.device}", file=sys.stderr)
    if args.resume and (done := finished_step(run_dir, cfg.t_max)) is not None:
        print(f"{run_dir} is finished: its last checkpoint is at step {done:,} (t_max {cfg.t_max:,}); nothing to do "
              f"(give a larger --t-max to train it further)")
        return 0
    if load_scenario(cfg.scenario).kind in kernel_cache.KINDS:
        kernel_cache.compile_with_notice(sys.stderr)
    try:
        result = train(cfg, run_dir, resume=bool(args.resume), progress=not args.no_progress)
    except ValueError as exc:
        return fail(str(exc))
    except OSError as exc:  # a full or read-only disk, a path through a file: one line, and what to do next
        return fail(f"{_write_error(exc)}; {_after_write_error(run_dir)}")
    line = f"step {cfg.t_max:,}: test return {result.get('test/return_mean', float('nan')):.4f}"
    if "test/win_rate" in result:
        line += f", win rate {result['test/win_rate']:.3f}"
    d = ", ".join(f"{k[len('sight/eval_range_'):]} {v:g}" for k, v in result.items()
                  if k.startswith("sight/eval_range_")) or f"{result.get('sight/eval_range', float('nan')):g}"
    print(f"{line} (d = {d}); logs in {run_dir}")
    return 0


def _write_error(exc: OSError) -> str:
    if isinstance(exc, files.RunWriteError):
        return str(exc)
    return f"cannot write {exc.filename}: {exc.strerror}" if exc.filename else f"cannot write the run: {exc}"


def _after_write_error(run_dir: Path) -> str:
    """What to do once the disk is fixed: resume from the checkpoints (left as they were), or start over."""
    newest = checkpoint.newest_resume(run_dir)
    if newest is not None:
        return (f"the checkpoints are as they were (the newest, {newest.name}); once that is fixed, continue with "
                f"smaclite-train --resume {run_dir}")
    again = " with --overwrite" if (run_dir / "config.yaml").exists() else ""
    return f"no checkpoint was written yet; once that is fixed, run the command again{again}"


def _new_config(args: argparse.Namespace):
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
    return config_mod.resolve_config(args.scenario, args.trainer, set_items, flags), None


def _resume_config(args: argparse.Namespace):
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
    run_dir = Path(args.resume)
    cfg = config_mod.load_run_config(run_dir)
    if not checkpoint.has_resume(run_dir):
        raise ConfigError(f"{run_dir}: no checkpoint to resume from (checkpoints/resume_<step>.pt)")
    changes = {k: v for k, v in (("t_max", args.t_max), ("device", args.device), ("torch_threads", args.threads))
               if v is not None}
    return config_mod.replace(cfg, **changes), run_dir
