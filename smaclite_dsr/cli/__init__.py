"""`smaclite-train`: train a run (`smaclite-train SCENARIO TRAINER ...`) or one of the subcommands.

Each command has its arguments (`add_arguments(parser)`, the module's docstring as its `-h` text) and its
run (`run(args) -> int`). A command whose run needs torch or the simulators keeps them in two modules:
its arguments (`<command>_args`, light), which answer `-h` and a mistyped option, and its run, loaded
only once the command line has parsed and passed the arguments module's `check`: the train command's
builds and checks the run's config (`train_args.new_config`), the sweep's reads its experiment file.
So a mistake in a command line, or in the file it names, is answered before torch loads.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from smaclite_dsr.cli.errors import PROG, fail
from smaclite_dsr.validate import ConfigError

SUBCOMMANDS = {
    "demo": ("demo_args", "demo", "the main job on a small default: DSR against fixed ranges (~3 min)"),
    "scenarios": ("scenarios", "scenarios", "list the scenarios with their sizes"),
    "replay": ("replay_args", "replay", "write a replay (GIF, or MP4) of an episode under a scripted policy"),
    "eval": ("evaluate_args", "evaluate", "run test episodes from a run's latest checkpoint"),
    "compare": ("compare_args", "compare", "compare methods over seeds on one scenario, with a report"),
    "sweep": ("sweep_args", "sweep", "run an experiment file's grid (local pool or Ray), resumably"),
    "report": ("report_args", "report", "tables (Table 1 form) and figures of the runs under a folder"),
}
"""name -> (its arguments' module, its run's module, one-line help), modules of `smaclite_dsr.cli`;
`train` is the default when the first argument is a scenario."""

TRAIN = ("train_args", "train", "train a run")
"""The train command, in SUBCOMMANDS' form: its arguments and config (no torch, no simulator), and its
run (torch and the simulators), loaded once its command line has passed."""


def _module(name: str):
    """A module of this package, imported on demand (the CLI's one on-demand import): only the command
    asked for is loaded, its arguments first and its run once the command line has parsed; each module
    imports what it needs at its top."""
    return importlib.import_module(f"{__name__}.{name}")


class Parser(argparse.ArgumentParser):
    """argparse's parser, except that a refusal is the CLI's one line (`errors.fail`: no usage block above
    it), so every refusal of every command reads the same, whoever found it."""

    def error(self, message: str):
        sys.exit(fail(message, self.prog.removeprefix(PROG).strip()))


def _parser(name: str, module: str, help_text: str) -> argparse.ArgumentParser:
    """The command's parser, from its arguments' module; its `check(args)`, where it has one, reads what
    the command line names (a run's config, an experiment file) and stores it on `args` for the run."""
    mod = _module(module)
    parser = Parser(prog=f"smaclite-train {name}".strip(), description=(mod.__doc__ or help_text),
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    mod.add_arguments(parser)
    parser.set_defaults(_check=getattr(mod, "check", None))
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in SUBCOMMANDS:
        command, rest = argv[0], argv[1:]
        args_module, run_module, help_text = SUBCOMMANDS[command]
        parser = _parser(command, args_module, help_text)
    elif not argv or argv[0] in ("-h", "--help"):
        args_module, _, help_text = TRAIN
        parser = _parser("", args_module, help_text)
        lines = [f"  {name:<10} {h}" for name, (_, _, h) in SUBCOMMANDS.items()]
        parser.epilog = ("subcommands (smaclite-train SUBCOMMAND -h for each):\n" + "\n".join(lines) +
                         "\n\nsmaclite-train SCENARIO TRAINER -h lists every setting of --set with its value "
                         "for that scenario and trainer.")
        parser.print_help()
        return 0
    else:
        command, rest, (args_module, run_module, help_text) = "", argv, TRAIN
        parser = _parser("", args_module, help_text)
        if "-h" in argv or "--help" in argv:  # with a SCENARIO and a TRAINER: that run's settings and values
            _module(run_module).explain(parser, argv)
    try:
        args = parser.parse_args(rest)
    except SystemExit as exc:  # argparse's refusal (exit 2, its line printed) or -h (exit 0): a status to return
        return int(exc.code or 0) if not isinstance(exc.code, str) else 2
    if args._check is not None:  # the config or file the command line names, read before torch and the
        try:  # simulators load: a bad name, key, value or field is answered in a fraction of a second
            args._check(args)
        except (ConfigError, ValueError) as exc:
            return fail(str(exc), command)
    args._run = _module(run_module).run
    try:
        return int(args._run(args) or 0)
    except ConfigError as exc:  # a bad file, scenario name or override: the message says what and where
        return fail(str(exc), command)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


