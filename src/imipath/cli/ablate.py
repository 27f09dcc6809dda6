"""ablation studies: win ratio vs epoch for data scale, architecture, expert

Train the study's settings with --seeds seeds each (imipath train machinery), measure the win ratio
against A*_Local on fixed validation instances after every epoch, and write per-run folders,
curves.csv, summary.csv, the figure (PNG, PDF) and ablations.md into --out. Studies of one --out
share datasets and runs. Rerunning into the same --out resumes.
"""

from __future__ import annotations

import argparse
import shlex
import shutil
import sys
import time
from pathlib import Path

from imipath.cli.options import (
    PATH,
    POSITIVE,
    add_executor_options,
    add_progress_option,
    executor_arg,
    show_progress,
)

STUDY_NAMES = ("data-scale", "architecture", "expert")
"""``--study`` choices (:data:`imipath.evaluation.ablation.STUDIES`, kept here so that the parser
builds without importing the study code)."""

UNIT_NAMES = ("sample", "trajectory")
"""``--unit`` choices (:data:`imipath.evaluation.ablation.protocol.UNITS`)."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``imipath ablate``; its help and description are the module docstring."""
    p.add_argument("--study", required=True, choices=STUDY_NAMES, help="which study")
    p.add_argument("--out", required=True, type=PATH, metavar="DIR", help="output folder")
    p.add_argument("--seeds", type=POSITIVE, default=None, help="seeds per setting (default 3)")
    p.add_argument(
        "--epochs", type=POSITIVE, default=None, help="epochs per run (default 10; quick 2)"
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="a tiny version (demonstrations / 50, maps of side 11..20, 20 instances, "
        "2 epochs, 2 seeds)",
    )
    p.add_argument(
        "--unit",
        choices=UNIT_NAMES,
        default=None,
        help="what one demonstration counts: sample (default, the paper's dataset D) or "
        "trajectory (one whole expert path, a labelled variant with about 20-40x the data)",
    )
    p.add_argument("--workers", type=POSITIVE, default=1, help="runs trained at once (default 1)")
    p.add_argument("--threads", type=POSITIVE, default=1, help="torch threads per run (default 1)")
    add_executor_options(p)
    p.add_argument(
        "--report",
        action="store_true",
        help="train nothing: redraw the figures and rewrite the page from what --out holds "
        "(its protocol.json), e.g. while a study runs",
    )
    p.add_argument(
        "--publish",
        type=PATH,
        metavar="PAGE.md",
        help="also copy ablations.md to PAGE.md, with its figures and CSV files (curves, summary, "
        "per-instance outcomes and the expert table) in PAGE_plots/ beside it",
    )
    add_progress_option(p)


def run(args: argparse.Namespace) -> int:
    """Run ``imipath ablate``; return the exit code."""
    from imipath.evaluation import ablation
    from imipath.files import folder_lock

    out = Path(args.out)
    if args.report:  # a folder without a study is refused before the lock creates it
        ablation.read_protocol(out)
    with folder_lock(out):
        return _run(args, out)


def _run(args: argparse.Namespace, out: Path) -> int:
    """``imipath ablate`` with ``out`` locked."""
    from dataclasses import replace

    from imipath.cli.exit_codes import EXIT_OK
    from imipath.evaluation import ablation
    from imipath.evaluation.ablation_report import page_markdown, record_cpu
    from imipath.evaluation.figures import FIGURES
    from imipath.evaluation.pages import fill
    from imipath.files import atomic_write

    t0 = time.perf_counter()
    if args.report:
        protocol = ablation.read_protocol(out)
        result = ablation.collect(out, args.study, protocol)
    else:
        protocol = ablation.quick_protocol() if args.quick else ablation.Protocol()
        names = ("seeds", "epochs", "unit")
        changes = {k: getattr(args, k) for k in names if getattr(args, k) is not None}
        protocol = replace(protocol, **changes)
        cpu0 = _cpu_seconds()
        result = ablation.run_study(
            args.study,
            out,
            protocol,
            workers=args.workers,
            threads=args.threads,
            executor=executor_arg(args),
            progress=show_progress(args),
        )
        record_cpu(result.folder, _cpu_seconds() - cpu0)
    command = "imipath " + shlex.join(sys.argv[1:]) if sys.argv[1:] else ""
    figures = _figures(out, protocol.epochs)
    page = page_markdown(out, protocol, {s: f"{s}/figure.png" for s in figures}, command=command)
    with atomic_write(out / "ablations.md", "w") as fh:
        fh.write(page + "\n")
    if args.publish:
        target = Path(args.publish)
        plots = target.with_name(target.stem + "_plots")
        plots.mkdir(parents=True, exist_ok=True)
        for study, paths in figures.items():
            for path in paths:
                shutil.copyfile(path, plots / f"{study}{path.suffix}")
            for table in ("curves", "summary", "instances", "table"):
                if (out / study / f"{table}.csv").is_file():
                    shutil.copyfile(out / study / f"{table}.csv", plots / f"{study}_{table}.csv")
        links = {s: f"{plots.name}/{s}.png" for s in figures}
        summaries = {s: str(plots / f"{s}_summary.csv") for s in figures}
        with atomic_write(target, "w") as fh:
            fh.write(page_markdown(out, protocol, links, command, summaries) + "\n")
        fill(target, Path.cwd(), FIGURES)
    for row in _last_epoch(result.summary):
        print(
            f"{row['setting']}: epoch {row['epoch']}, seeds {row['seeds']}, "
            f"WR {row['wr_mean']:.3f} [{row['ci_low']:.3f}, {row['ci_high']:.3f}]"
        )
    print(
        f"{args.study}: {len(result.points)} curve points in {result.folder} "
        f"({time.perf_counter() - t0:.0f} s)"
    )
    return EXIT_OK


def _cpu_seconds() -> float:
    """User + system CPU seconds of this process and its finished child processes (the local
    pool's workers; Ray's are not children)."""
    import resource

    own, kids = (
        resource.getrusage(resource.RUSAGE_SELF),
        resource.getrusage(resource.RUSAGE_CHILDREN),
    )
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _figures(out: Path, epochs: int) -> dict[str, list[Path]]:
    """Draw the figure of every study in ``out`` that has curve points (study -> files)."""
    from imipath.evaluation import ablation
    from imipath.evaluation.ablation_report import STUDY_TITLES
    from imipath.viz.ablation import plot_win_ratio

    figures = {}
    for study in ablation.STUDIES:
        rows = ablation.read_csv(out / study / "summary.csv")
        if rows:
            figures[study] = plot_win_ratio(
                rows, title=STUDY_TITLES[study], epochs=epochs, out=out / study / "figure"
            )
    return figures


def _last_epoch(summary: list[dict[str, object]]) -> list[dict[str, object]]:
    """The summary row of each setting's last epoch, in setting order."""
    last: dict[str, dict[str, object]] = {}
    for row in summary:
        key = str(row["setting"])
        if key not in last or int(str(row["epoch"])) > int(str(last[key]["epoch"])):
            last[key] = row
    return list(last.values())
