"""The `train` command's run: resolve the sight set against the env, take the run folder, train, and
say how it ended (its arguments and config: `cli.train_args`). `smaclite-train SCENARIO TRAINER -h`
lists that run's settings with their values here, since the default sight range comes from its env.
"""
from __future__ import annotations

import argparse
import dataclasses
import shutil
import sys
from pathlib import Path

import yaml

from smaclite_dsr.cli.errors import fail
from smaclite_dsr.cli.train_args import check_run_folder
from smaclite_dsr.envs.combat import kernel_cache
from smaclite_dsr.scenario import load_scenario, scenario_label
from smaclite_dsr.train import checkpoint, files
from smaclite_dsr.train import config as config_mod
from smaclite_dsr.train.loop import finished_step, resolve_sight, train
from smaclite_dsr.train.run_lock import RunLockedError, check_free
from smaclite_dsr.validate import ConfigError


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
    cfg, run_dir = args.config, None  # read before torch loaded (`cli.train_args.check`)
    if args.resume:
        run_dir = Path(args.resume)
        if not checkpoint.has_resume(run_dir):
            return fail(f"{run_dir}: no checkpoint to resume from (checkpoints/resume_<step>.pt)")
    else:
        try:
            cfg = resolve_sight(cfg)
        except (ConfigError, ValueError) as exc:
            return fail(str(exc))
        run_dir = check_run_folder(cfg, args.out, args.variant)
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


