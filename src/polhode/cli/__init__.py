"""The ``polhode`` command line: one module per sub-command, each with ``register(subparsers)``
(its parser, ``func`` set to the function that runs it and returns the exit status).

Exit status: 0 success, 2 usage error or invalid input (the message names the field and rule),
1 a failure while computing. Tracebacks only with ``--debug``.
"""
from __future__ import annotations

import argparse
import re
import sys

from .._version import __version__
from . import assess, figure, info, report, simulate, stability, view
from . import map as map_

#: the sub-command modules, in the order ``polhode --help`` lists them
COMMANDS = (simulate, figure, report, assess, map_, stability, view, info)


class _Parser(argparse.ArgumentParser):
    """argparse, except that a value starting with a minus sign and a digit is a value
    (``--rate -60rpm``, ``--rotor-rpm -1000,1000``, ``--torque -1e-3``), not an unknown
    option; argparse itself only takes plain numbers such as ``-60`` for values. The
    sub-command parsers are of this class too (``add_subparsers`` uses the parent's class)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-\.?\d")


def build_parser():
    p = _Parser(
        prog="polhode", description="Spacecraft attitude dynamics and stability.")
    p.add_argument("--version", action="version", version=f"polhode {__version__}")
    p.add_argument("--debug", action="store_true", help="show full tracebacks on errors")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    for command in COMMANDS:
        command.register(sub)
    return p


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return args.func(args)
    except ValueError as exc:          # invalid input, named by field and rule
        if args.debug:
            raise
        print(f"polhode: error: {exc}", file=sys.stderr)
        return 2
    except Exception as exc:           # noqa: BLE001  (a failure while computing)
        if args.debug:
            raise
        print(f"polhode: failed: {type(exc).__name__}: {exc}\n(rerun with --debug for the "
              "traceback)", file=sys.stderr)
        return 1
