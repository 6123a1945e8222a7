"""The CLI's one form of error: argparse's `smaclite-train[ SUBCOMMAND]: error: MESSAGE` on stderr and exit
status 2, so a script or a sweep's log reads every command's refusals the same way. Light (no torch), so
the early checks of `cli/__init__.py` use it too."""
from __future__ import annotations

import sys

PROG = "smaclite-train"
USAGE_ERROR = 2
"""argparse's exit status for a bad command line; used here for every input refused before work starts."""


def fail(message: str, command: str = "") -> int:
    """Print the error line of `command` ("" for a training run) and return the status to exit with."""
    print(f"{PROG}{' ' + command if command else ''}: error: {message}", file=sys.stderr)
    return USAGE_ERROR
