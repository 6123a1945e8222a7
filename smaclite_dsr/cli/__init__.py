"""`smaclite-train`: train a run (`smaclite-train SCENARIO TRAINER ...`) or one of the subcommands.

Each subcommand lives in its own module with `add_arguments(parser)` and `run(args) -> int`. The train
command has two: its arguments and config (`train_args`, light), which answer `-h` and every mistake in a
command line, and its run (`train`), loaded after them with torch and the simulators.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from smaclite_dsr.cli.errors import fail
from smaclite_dsr.cli.train_args import new_config
from smaclite_dsr.validate import ConfigError

SUBCOMMANDS = {
    "demo": ("smaclite_dsr.cli.demo", "the main job on a small default: DSR against fixed ranges (~3 min)"),
    "scenarios": ("smaclite_dsr.cli.scenarios", "list the scenarios with their sizes"),
    "replay": ("smaclite_dsr.cli.replay", "write a replay (GIF, or MP4) of an episode under a scripted policy"),
    "eval": ("smaclite_dsr.cli.evaluate", "run test episodes from a run's latest checkpoint"),
    "compare": ("smaclite_dsr.cli.compare", "compare methods over seeds on one scenario, with a report"),
    "sweep": ("smaclite_dsr.cli.sweep", "run an experiment file's grid (local pool or Ray), resumably"),
    "report": ("smaclite_dsr.cli.report", "tables (Table 1 form) and figures of the runs under a folder"),
}
"""name -> (module, one-line help); `train` is the default when the first argument is a scenario."""

TRAIN_ARGS = "smaclite_dsr.cli.train_args"
"""The train command's arguments and config (no torch, no simulator)."""
TRAIN_MODULE = "smaclite_dsr.cli.train"
"""The train command's run (torch and the simulators), loaded once its command line has passed."""


def _parser(name: str, module: str, help_text: str) -> argparse.ArgumentParser:
    # the CLI's on-demand import: only the subcommand asked for is loaded (each imports what it needs
    # at its top), so a light one (`scenarios`, `replay`) answers without torch, which the others load;
    # a run is parsed and checked with `cli.train_args` first and `cli.train` loaded after
    mod = importlib.import_module(module)
    parser = argparse.ArgumentParser(prog=f"smaclite-train {name}".strip(), description=(mod.__doc__ or help_text),
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    mod.add_arguments(parser)
    parser.set_defaults(_run=getattr(mod, "run", None))
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in SUBCOMMANDS:
        module, help_text = SUBCOMMANDS[argv[0]]
        parser = _parser(argv[0], module, help_text)
        args = parser.parse_args(argv[1:])
    elif not argv or argv[0] in ("-h", "--help"):
        parser = _parser("", TRAIN_ARGS, "train a run")
        lines = [f"  {name:<10} {h}" for name, (_, h) in SUBCOMMANDS.items()]
        parser.epilog = ("subcommands (smaclite-train SUBCOMMAND -h for each):\n" + "\n".join(lines) +
                         "\n\nsmaclite-train SCENARIO TRAINER -h lists every setting of --set with its value "
                         "for that scenario and trainer.")
        parser.print_help()
        return 0
    else:
        parser = _parser("", TRAIN_ARGS, "train a run")
        if "-h" in argv or "--help" in argv:  # with a SCENARIO and a TRAINER: that run's settings and values
            importlib.import_module(TRAIN_MODULE).explain(parser, argv)
        args = parser.parse_args(argv)
        if not args.resume:  # a new run's config, resolved before torch and the simulators load: a bad
            try:  # name, `--set` key or value or sight flag is answered in a fraction of a second
                args.config = new_config(args)
            except (ConfigError, ValueError) as exc:
                return fail(str(exc))
        args._run = importlib.import_module(TRAIN_MODULE).run
    try:
        return int(args._run(args) or 0)
    except ConfigError as exc:  # a bad file, scenario name or override: the message says what and where
        return fail(str(exc), argv[0] if argv[0] in SUBCOMMANDS else "")
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


