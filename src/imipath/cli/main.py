"""Entry point of the ``imipath`` command.

Subcommands live in sibling modules, each with ``add_arguments(parser)`` and ``run(args) -> int``;
the module's docstring is the subcommand's help (its first paragraph) and description (the rest).
Exit codes: 0 success (a solved query), 1 a stale figure (``docs --check``), 2 bad input or a
file that cannot be read or written, 3 a query that was not solved, 130 interrupted (Ctrl-C),
143 terminated (SIGTERM: the same cleanup as Ctrl-C), 141 stdout closed early (``imipath ... |
head``: nothing more is printed, like other Unix tools killed by SIGPIPE). Every error is one
line on stderr.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import inspect
import logging
import os
import re
import signal
import sys
from collections.abc import Sequence
from typing import NoReturn

from imipath import __version__
from imipath.cli.exit_codes import (
    EXIT_BAD_INPUT,
    EXIT_BROKEN_PIPE,
    EXIT_INTERRUPTED,
    EXIT_TERMINATED,
    Terminated,
    describe_os_error,
)
from imipath.errors import ImipathError
from imipath.parallel import signal_handled

SUBCOMMANDS = (
    "plan", "navigate", "scen", "bench", "demo", "generate", "reproduce", "train", "ablate",
    "docs",
)  # fmt: skip
"""Modules of :mod:`imipath.cli` that define a subcommand, in help order."""


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors, reading ``-1,0`` as a value (a negative cell), not a flag."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]
        self._negative_number_matcher = re.compile(r"^-\d+(,\s*-?\d+)*$|^-\d*\.\d+$")

    def error(self, message: str) -> NoReturn:
        """Print ``PROG: error: MESSAGE`` as one line and exit with code 2."""
        _say(f"{self.prog}: error: {message} (see {self.prog} --help)")
        sys.exit(EXIT_BAD_INPUT)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every available subcommand."""
    parser = Parser(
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
        help_, _, description = inspect.cleandoc(module.__doc__ or "").partition("\n\n")
        p = sub.add_parser(name, help=" ".join(help_.split()), description=description)
        module.add_arguments(p)
        p.set_defaults(run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI and return its exit code (argparse errors exit with code 2 from inside)."""
    try:
        with _sigterm_as_interrupt():
            args = build_parser().parse_args(argv)  # Ctrl-C while the imports load is caught
            logging.basicConfig(
                level=logging.INFO if args.verbose else logging.WARNING,
                format="%(levelname)s %(name)s: %(message)s",
            )
            code: int = args.run(args)
            sys.stdout.flush()
    except KeyboardInterrupt as exc:
        return _interrupted(exc)
    except Exception as exc:
        return _failed(exc)
    return code


def _failed(exc: Exception) -> int:
    """One line and the exit code of an error; anything unexpected is raised again.

    An error raised while an interrupt unwinds (compiled code wrapping Ctrl-C in a
    ``SystemError``, a writer failing as its block is left) counts as that interrupt.
    """
    interrupt = _interrupt_cause(exc)
    if interrupt is not None:
        return _interrupted(interrupt)
    if isinstance(exc, ImipathError):
        _say(f"imipath: error: {exc}")
    elif isinstance(exc, BrokenPipeError):
        _silence_stdout()
        return EXIT_BROKEN_PIPE
    elif isinstance(exc, OSError):
        _say(f"imipath: error: {describe_os_error(exc)}")
    elif isinstance(exc, MemoryError):
        _say("imipath: error: out of memory (a map, a view or a budget too large for this machine)")
    else:
        raise exc
    return EXIT_BAD_INPUT


def _interrupted(exc: KeyboardInterrupt) -> int:
    """One line and the exit code of Ctrl-C (130) or SIGTERM (143)."""
    if isinstance(exc, Terminated):
        _say("imipath: terminated")
        return EXIT_TERMINATED
    _say("imipath: interrupted")
    return EXIT_INTERRUPTED


def _sigterm_as_interrupt() -> contextlib.AbstractContextManager[None]:
    """Raise :class:`Terminated` on the first SIGTERM while the block runs (a second one ends
    the process at once, as SIGTERM does by default)."""

    def terminate(signum: int, frame: object) -> None:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        raise Terminated

    return signal_handled(signal.SIGTERM, terminate)


def _interrupt_cause(exc: BaseException) -> KeyboardInterrupt | None:
    """The KeyboardInterrupt in the chain of causes of ``exc``, if any."""
    seen: set[int] = set()
    current: BaseException | None = exc
    while current is not None and id(current) not in seen:
        if isinstance(current, KeyboardInterrupt):
            return current
        seen.add(id(current))
        current = current.__cause__ or current.__context__
    return None


def _say(line: str) -> None:
    """Print one line on stderr; a closed stderr is ignored."""
    with contextlib.suppress(OSError, ValueError):
        print(line, file=sys.stderr, flush=True)


def _silence_stdout() -> None:
    """Point stdout at /dev/null, so the interpreter's last flush finds no broken pipe."""
    with contextlib.suppress(OSError, ValueError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)


if __name__ == "__main__":
    sys.exit(main())
