"""The ``elastocap`` command.

One module per subcommand (``elastocap.cli.<name>``), each exposing
``register(subparsers)`` which adds its parser and sets ``func``.  Heavy imports
happen inside the commands so that ``elastocap --version`` stays fast.  Library
``ValueError`` s become one-line usage errors with exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from .._version import __version__

#: Subcommand modules, in the order ``--help`` lists them.
COMMANDS = [
    "equilibria",
    "simulate",
    "asymptotics",
    "detach",
    "lab",
    "sweep",
    "figure",
    "paper",
    "explore",
]


class UsageError(Exception):
    """Bad input detected by a command; printed as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump, exit 2
        raise UsageError(message)


class _one_line_help(argparse.HelpFormatter):
    """Help formatter wide enough that every subcommand and its help fit on one line."""

    def __init__(self, prog):
        super().__init__(prog, max_help_position=22, width=120)
        self._action_max_length = 20  # argparse under-counts the indent of subcommands


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="elastocap",
        description="Elasto-capillary adhesion of a tense clamped membrane (Butler et al. 2019).",
        formatter_class=_one_line_help,
    )
    parser.add_argument("--version", action="version", version=f"elastocap {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        importlib.import_module(f"{__name__}.{name.replace('-', '_')}").register(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            parser.print_help()
            return 2
        rc = args.func(args)
        return 0 if rc is None else int(rc)
    except (UsageError, ValueError) as exc:
        print(f"elastocap: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("elastocap: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
