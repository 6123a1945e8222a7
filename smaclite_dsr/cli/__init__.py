"""`smaclite-train`: train a run (`smaclite-train SCENARIO TRAINER ...`) or one of the subcommands.

Each subcommand lives in its own module with `add_arguments(parser)` and `run(args) -> int`.
"""
from __future__ import annotations

import argparse
import importlib
import sys

SUBCOMMANDS = {
    "demo": ("smaclite_dsr.cli.demo", "the main job on a small default: DSR against fixed ranges (~3 min)"),
    "scenarios": ("smaclite_dsr.cli.scenarios", "list the scenarios with their sizes"),
    "replay": ("smaclite_dsr.cli.replay", "write an animated GIF of an episode"),
    "eval": ("smaclite_dsr.cli.evaluate", "run test episodes from a run's latest checkpoint"),
    "compare": ("smaclite_dsr.cli.compare", "compare methods over seeds on one scenario, with a report"),
    "sweep": ("smaclite_dsr.cli.sweep", "run an experiment file's grid (local pool or Ray), resumably"),
    "report": ("smaclite_dsr.cli.report", "tables (Table 1 form) and figures of the runs under a folder"),
}
"""name -> (module, one-line help); `train` is the default when the first argument is a scenario."""

TRAIN_MODULE = "smaclite_dsr.cli.train"


def _parser(name: str, module: str, help_text: str) -> argparse.ArgumentParser:
    mod = importlib.import_module(module)
    parser = argparse.ArgumentParser(prog=f"smaclite-train {name}".strip(), description=(mod.__doc__ or help_text),
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    mod.add_arguments(parser)
    parser.set_defaults(_run=mod.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in SUBCOMMANDS:
        module, help_text = SUBCOMMANDS[argv[0]]
        parser = _parser(argv[0], module, help_text)
        args = parser.parse_args(argv[1:])
    elif not argv or argv[0] in ("-h", "--help"):
        lines = [f"  {name:<10} {h}" for name, (_, h) in SUBCOMMANDS.items()]
        print("usage: smaclite-train SCENARIO TRAINER [options]   (train a run; see smaclite-train SCENARIO TRAINER -h)\n"
              "       smaclite-train SUBCOMMAND [options]\n\nsubcommands:\n" + "\n".join(lines))
        return 0
    else:
        parser = _parser("", TRAIN_MODULE, "train a run")
        args = parser.parse_args(argv)
    from smaclite_dsr.validate import ConfigError

    try:
        return int(args._run(args) or 0)
    except ConfigError as exc:  # a bad file, scenario name or override: the message says what and where
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


