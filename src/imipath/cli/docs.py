"""write the figures of README.md and docs/ from the committed results files

Each number or table between markers (see imipath.evaluation.pages) is computed from the results
file it names and written in place. --check writes nothing, runs no benchmark, prints one line
per marker whose text differs (page, line, figure, expected value) and exits with code 1 when any
does.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from imipath.cli.exit_codes import EXIT_OK, EXIT_STALE
from imipath.cli.options import PATH


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``docs`` options."""
    parser.add_argument(
        "--check",
        action="store_true",
        help="compare the pages with the results files; exit 1 on any difference",
    )
    parser.add_argument(
        "--root",
        type=PATH,
        default=".",
        metavar="DIR",
        help="the checkout whose README.md and docs/ to read (default: the current folder)",
    )


def run(args: argparse.Namespace) -> int:
    """Check or write the pages; print what differed, or what was rewritten."""
    from imipath.evaluation import pages
    from imipath.evaluation.figures import FIGURES

    root = Path(args.root)
    if args.check:
        stale = pages.check(root, FIGURES)
        for s in stale:
            print(s, file=sys.stderr)
        return EXIT_STALE if stale else EXIT_OK
    errors, written = pages.write(root, FIGURES)
    for s in errors:
        print(s, file=sys.stderr)
    for path in written:
        print(f"wrote {path.relative_to(root)}")
    return EXIT_STALE if errors else EXIT_OK
