"""run the paper's tables and compare with the published numbers

Run every method of the paper's Tables 1, 2, 3, 5 and 6 under the paper's protocol (the paper_*
suites, cut from the public datasets' test maps, with the paper-size models) through the benchmark
runner, then write per-table CSV, Markdown and LaTeX, a side-by-side comparison with the paper, the
like-for-like table fair.csv/fair.md, plots and results.md into --out, and end with three lines:
which of the paper's findings reproduced, which did not, and where to read. Rerunning into the
same --out resumes.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from imipath.cli.options import (
    PATH,
    POSITIVE,
    add_executor_options,
    add_progress_option,
    executor_arg,
    resume_note,
    show_progress,
    split_names,
)

if TYPE_CHECKING:
    from imipath.evaluation.experiments import TableSpec


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``imipath reproduce``; its help and description are the module docstring."""
    p.add_argument("--out", required=True, type=PATH, metavar="DIR", help="output folder")
    p.add_argument("--quick", action="store_true", help="10 instances per suite (a smoke run)")
    p.add_argument("--workers", type=POSITIVE, default=2, help="worker processes (default 2)")
    add_executor_options(p)
    p.add_argument(
        "--tables",
        default="paper",
        metavar="SET",
        help="paper (Tables 1, 2, 3, 5, 6 on the paper suites; default), generated (the same "
        "tables on our generated suites, with 64x64), classical (A*_Global, A*_Local, D* Lite on "
        "every suite), dynamic (Table 4 and the dynamic suite), all, or comma-separated table "
        "names such as tab_astar or tab_astar__generated",
    )
    p.add_argument(
        "--suites",
        metavar="A,B,...",
        help="run only the blocks (map scales) of these suites, e.g. paper_large,large",
    )
    p.add_argument(
        "--data-dir", metavar="DIR", help="external data folder (default ../shared/data)"
    )
    p.add_argument(
        "--publish",
        type=PATH,
        metavar="PAGE.md",
        help="also copy results.md to PAGE.md, with its plots in PAGE_plots/ beside it and, "
        "before the first table, the reading written in PAGE_reading.md (when that file exists)",
    )
    add_progress_option(p, "s")


def select_tables(spec: str) -> tuple[TableSpec, ...]:
    """The tables named by ``--tables``."""
    from imipath.errors import ConfigError
    from imipath.evaluation.experiments import (
        CLASSICAL_TABLE,
        DYNAMIC_TABLE,
        GENERATED_TABLES,
        PAPER_TABLES,
    )

    sets = {
        "paper": PAPER_TABLES,
        "generated": GENERATED_TABLES,
        "classical": (CLASSICAL_TABLE,),
        "dynamic": (DYNAMIC_TABLE,),
        "all": (*PAPER_TABLES, *GENERATED_TABLES, CLASSICAL_TABLE, DYNAMIC_TABLE),
    }
    if spec in sets:
        return tuple(sets[spec])
    every = {t.slug: t for t in sets["all"]}
    every.update({t.key: t for t in PAPER_TABLES})  # the paper's labels name its protocol's tables
    keys = split_names(spec, "--tables")
    unknown = [k for k in keys if k not in every]
    if unknown or not keys:
        raise ConfigError(
            f"unknown table(s) {', '.join(unknown) or spec!r}; use {', '.join(sets)} or "
            f"names among {', '.join(t.slug for t in sets['all'])}"
        )
    return tuple(dict.fromkeys(every[k] for k in keys))


def only_suites(tables: tuple[TableSpec, ...], suites: list[str]) -> tuple[TableSpec, ...]:
    """The tables cut down to their blocks on ``suites`` (tables left without a block go).

    Raises:
        ConfigError: a suite that none of the tables runs on.
    """
    import dataclasses

    from imipath.errors import ConfigError

    used = {b.suite for t in tables for b in t.blocks}
    unknown = [s for s in suites if s not in used]
    if unknown:
        raise ConfigError(
            f"--suites {', '.join(unknown)}: not a suite of the chosen tables "
            f"({', '.join(sorted(used))})"
        )
    cut = (
        dataclasses.replace(t, blocks=tuple(b for b in t.blocks if b.suite in suites))
        for t in tables
    )
    return tuple(t for t in cut if t.blocks)


def run(args: argparse.Namespace) -> int:
    from imipath.cli.exit_codes import EXIT_OK
    from imipath.evaluation.reproduce import reproduce
    from imipath.evaluation.tables import verdict

    tables = select_tables(args.tables)
    if args.suites is not None:
        tables = only_suites(tables, split_names(args.suites, "--suites"))
    argv = sys.argv[sys.argv.index("reproduce") + 1 :] if "reproduce" in sys.argv else []
    command = " ".join(["imipath reproduce", *(shlex.quote(a) for a in argv)])

    def announce(suite: str, planner: str) -> None:
        print(f"running {planner} on {suite}", file=sys.stderr, flush=True)

    def resumed(suite: str, planner: str, kept: int, to_run: int) -> None:
        resume_note(f"{planner} on {suite}", kept, to_run)

    rep, page = reproduce(
        args.out,
        quick=args.quick,
        workers=args.workers,
        data_dir=args.data_dir,
        progress=show_progress(args),
        on_resume=resumed,
        tables=tables,
        command=command,
        title="Results: the paper's tables, reproduced"
        if args.tables == "paper"
        else "Results: " + "; ".join(t.caption for t in tables),
        on_run=announce,
        executor=executor_arg(args),
    )
    for note in rep.skipped:
        print(f"skipped: {note}", file=sys.stderr)
    for line in verdict(rep, tables):
        print(line)
    print(
        f"read: {page} (the tables, the like-for-like comparison and the side by side; "
        f"{rep.wall_s / 60:.1f} min)"
    )
    if args.publish:
        print(f"published {publish(page, Path(args.publish))}")
    return EXIT_OK


def publish(page: Path, dest: Path) -> Path:
    """Copy ``page`` and its ``plots/`` to ``dest`` and ``DEST_plots/``, links rewritten; the
    reading in ``DEST_reading.md`` (its own source file, never edited in ``dest``) goes before
    the first table; the marked figures of both are written from the new tables (``imipath
    docs``, run from the checkout's root)."""
    from imipath.evaluation.figures import FIGURES
    from imipath.evaluation.pages import fill
    from imipath.files import atomic_write

    plots = dest.parent / f"{dest.stem}_plots"
    plots.mkdir(parents=True, exist_ok=True)
    for png in sorted((page.parent / "plots").glob("*.png")):
        with atomic_write(plots / png.name, "wb") as fh:
            fh.write(png.read_bytes())
    text = page.read_text().replace("](plots/", f"]({plots.name}/")
    reading = dest.parent / f"{dest.stem}_reading.md"
    if reading.is_file():
        head, sep, body = text.partition("\n### ")
        text = f"{head}\n{reading.read_text().strip()}\n{sep}{body}"
    with atomic_write(dest) as fh:
        fh.write(text)
    for marked in (dest, reading) if reading.is_file() else (dest,):
        fill(marked, Path.cwd(), FIGURES)
    return dest
