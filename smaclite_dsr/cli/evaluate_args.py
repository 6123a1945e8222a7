"""Run test episodes from a run's latest checkpoint (or --model) and print the result. A damaged model
file is refused, naming the newest intact one before it.

The policy plays with its evaluation epsilon (PPO: sampling from itself) at the controller's evaluation
range (DSR: the range with the best window mean; fixed: its range; schedule: the current phase's), unless
--sight says otherwise.

Examples:
  smaclite-train eval runs/5m_vs_6m/qmix/dsr3-6-9/seed0
  smaclite-train eval runs/5m_vs_6m/qmix/dsr3-6-9/seed0 --episodes 200 --sight 9 --gif replay.gif
"""
# (The docstring above is the command's `-h`.) The arguments live apart from the run (`cli.evaluate`),
# which loads torch and the simulators, so `-h` and a mistyped option are answered in a fraction of a second.
from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from smaclite_dsr.cli.values import ENVS, EPISODES, SEED, SIGHT, check_cuda, device, number, replay_file
from smaclite_dsr.train.checkpoint_files import MODEL_RE, models, run_identity
from smaclite_dsr.train.config import load_run_config
from smaclite_dsr.validate import ConfigError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run_dir", metavar="RUN_DIR", help="a run folder (holds config.yaml and checkpoints/)")
    parser.add_argument("--model", "--checkpoint", dest="model", metavar="PATH",
                        help="a model_<step>.pt file (default: the latest)")
    parser.add_argument("--episodes", type=EPISODES, metavar="N",
                        help="test episodes (default: the run's test_episodes)")
    parser.add_argument("--sight", type=SIGHT, metavar="D", help="sight range (default: the controller's choice)")
    parser.add_argument("--epsilon", type=number(0.0, 1.0, what="an epsilon"), metavar="E",
                        help="exploration epsilon (default: the run's evaluation_epsilon)")
    parser.add_argument("--seed", type=SEED, default=12345, metavar="K", help="seed of the test episodes")
    parser.add_argument("--envs", type=ENVS, metavar="N", help="envs stepped together (default: test_parallel_envs)")
    parser.add_argument("--device", type=device, choices=["cpu", "cuda"], help="torch device (default: the run's)")
    parser.add_argument("--gif", type=replay_file, metavar="PATH",
                        help="also write a replay of one episode (combat maps), the same "
                             "as `smaclite-train replay`: a .gif, or an .mp4 with the "
                             "video extra")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")


def check_same_run(model: Path, cfg, run_dir: str) -> None:
    """A model file inside another run's folder (`<run>/checkpoints/model_<step>.pt`) whose config names another
    scenario, trainer or learner is refused at once, from the two config files (a file elsewhere, or one of the
    same trainer with other shapes, is checked against the network as it loads: `train.checkpoint`)."""
    owner = model.resolve().parent.parent
    if owner == Path(run_dir).resolve() or not (owner / "config.yaml").is_file():
        return
    try:
        theirs = load_run_config(owner)
    except ConfigError:
        return
    ours, other = run_identity(cfg), run_identity(theirs)
    diff = [f"{k} {other[k]!r}" for k in ours if other[k] != ours[k]]
    if diff:
        raise ConfigError(f"--model {model}: a model of the run in {owner} ({', '.join(diff)}), not of this run "
                          f"({run_dir}: scenario {ours['scenario']!r}, trainer {ours['trainer']!r}, {ours['learner']})")


def check(args: argparse.Namespace) -> None:
    """The run's config (`args.config`, with --epsilon applied) and its model file, before torch loads: a
    folder that is not a run, a run with no model, a --model that is not a model file, an --epsilon for a
    trainer without one. Whether the model belongs to the run is checked as it loads (`train.checkpoint`)."""
    cfg = load_run_config(args.run_dir)
    if args.model is not None:
        model = Path(args.model)
        if not model.is_file():
            raise ConfigError(f"--model {model}: no such file")
        if not MODEL_RE.fullmatch(model.name):
            raise ConfigError(f"--model {model}: not a model file (model_<step>.pt); a run's are in "
                              f"{Path(args.run_dir) / 'checkpoints'}")
        check_same_run(model, cfg, args.run_dir)
    else:
        try:
            models(args.run_dir)
        except FileNotFoundError as exc:
            raise ConfigError(str(exc)) from None
    if args.epsilon is not None:
        if "evaluation_epsilon" not in {f.name for f in dataclasses.fields(cfg.algo)}:
            raise ConfigError(f"--epsilon: trainer {cfg.trainer} ({cfg.learner}) has no epsilon: it samples from its "
                              "policy")
        cfg = dataclasses.replace(cfg, algo=dataclasses.replace(cfg.algo, evaluation_epsilon=args.epsilon))
    if args.device is None and cfg.device.startswith("cuda"):
        try:
            check_cuda()
        except argparse.ArgumentTypeError:
            raise ConfigError(f"{args.run_dir}: the run trained on {cfg.device}, and this machine shows no GPU: "
                              "evaluate it here with --device cpu") from None
    args.config = cfg
