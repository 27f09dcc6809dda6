"""Entry point of the ``imipath`` command.

Subcommands live in sibling modules, each with ``add_parser(subparsers)`` and ``run(args) -> int``.
Exit codes: 0 success (a solved query), 2 bad input, 3 a query that was not solved, 130 interrupted.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys
from collections.abc import Sequence

from imipath import __version__
from imipath.cli.exit_codes import EXIT_BAD_INPUT, EXIT_INTERRUPTED
from imipath.errors import ImipathError

SUBCOMMANDS = ("plan", "navigate", "scen", "bench", "demo", "generate", "reproduce", "train")
"""Modules of :mod:`imipath.cli` that define a subcommand, in help order."""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every available subcommand."""
    parser = argparse.ArgumentParser(
        prog="imipath",
        description="Path planning under partial observability with learned decision priors.",
    )
    parser.add_argument("--version", action="version", version=f"imipath {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress details")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in SUBCOMMANDS:
        try:
            module = importlib.import_module(f"imipath.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"imipath.cli.{name}":
                raise
            continue
        module.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI and return its exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )
    try:
        code: int = args.run(args)
    except ImipathError as exc:
        print(f"imipath: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("imipath: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    return code


if __name__ == "__main__":
    sys.exit(main())
