"""run planners on a benchmark suite and print the results table

Run every planner on every instance of --suite, writing instances.csv, summary.csv, summary.md and
config.json into --out. Rerunning into the same --out resumes: finished rows are kept. The table
(APL ± SD, Time(s), SR(%), Explored Nodes, APL_p) is printed at the end.
"""

from __future__ import annotations

import argparse
import functools
from typing import TYPE_CHECKING

from imipath.cli.options import (
    PATH,
    POSITIVE,
    add_connectivity_option,
    add_executor_options,
    add_online_options,
    add_progress_option,
    executor_arg,
    planner_options,
    require_options,
    resume_note,
    show_progress,
    split_names,
)

if TYPE_CHECKING:
    from imipath.registry import Spec


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``imipath bench``; its help and description are the module docstring."""
    p.add_argument("--list", action="store_true", help="list the suites and exit")
    p.add_argument("--suite", metavar="NAME", help="suite name (see --list)")
    p.add_argument(
        "--planners", metavar="A,B,...", help="comma-separated planner names, in table order"
    )
    p.add_argument("--out", type=PATH, metavar="DIR", help="output folder")
    p.add_argument("--workers", type=POSITIVE, default=1, help="worker processes (default 1)")
    add_executor_options(p)
    p.add_argument(
        "--reference", metavar="NAME", help="planner the others are tested against (APL_p)"
    )
    p.add_argument("--limit", type=POSITIVE, default=None, help="run only the first N instances")
    p.add_argument("--restart", action="store_true", help="discard earlier results in --out")
    add_online_options(p)
    add_connectivity_option(p)
    p.add_argument(
        "--data-dir",
        metavar="DIR",
        default=None,
        help="external data folder for the data suites (default ../shared/data)",
    )
    add_progress_option(p)


def _list(data_dir: str | None) -> str:
    """The suites, one line each under a header and a line explaining the columns; the data
    suites say whether their data folder is there."""
    from pathlib import Path

    from imipath.data.sources import default_data_dir
    from imipath.evaluation.suites import list_suites, suite_spec

    folder = Path(data_dir) if data_dir is not None else default_data_dir()
    data = "data found" if folder.is_dir() else "data missing"
    names = list_suites()
    width = max(len(n) for n in names)
    lines = [f"{'suite':<{width}}  {'ver':<4}{'instances':<12}  description"]
    for name in names:
        spec = suite_spec(name)
        where = data if spec.needs_data else "stored"
        lines.append(
            f"{name:<{width}}  {'v' + str(spec.version):<4}{where:<12}  {spec.description}"
        )
    state = "found" if folder.is_dir() else "not found: pass --data-dir DIR"
    lines.append(
        "(ver: the suite's version, bumped whenever its instances change; instances: 'stored' "
        "= shipped in the package, 'data found' or 'data missing' = built from the data folder)"
    )
    lines.append(f"(data suites are built from the data folder {folder}: {state})")
    return "\n".join(lines)


def _check_connectivity(planners: list[Spec], options: dict[str, dict[str, object]]) -> None:
    """Every planner takes ``--connectivity`` (none may silently keep 8 moves).

    Raises:
        ConfigError: naming the planners without the option.
    """
    from imipath.errors import ConfigError

    bad = [
        p.text
        for p in planners
        if "connectivity" not in options[p.text] and "connectivity" not in p.given
    ]
    if bad:
        raise ConfigError(f"--connectivity: {', '.join(bad)} take no connectivity option")


def run(args: argparse.Namespace) -> int:
    """Run ``imipath bench`` on the parsed ``args``; return the exit code."""
    from imipath.cli.exit_codes import EXIT_OK
    from imipath.evaluation.builders import load_suite
    from imipath.evaluation.runner import run_bench, shared_options
    from imipath.planners import planner_spec

    if args.list:
        print(_list(args.data_dir))
        return EXIT_OK
    require_options(args, "bench", ("suite", "planners", "out"), " (or --list to see the suites)")
    planners = [planner_spec(p) for p in split_names(args.planners, "--planners")]
    suite = load_suite(args.suite, data_dir=args.data_dir)
    if args.limit is not None:
        suite = suite.head(args.limit)
    options = shared_options(planners, **planner_options(args))
    if args.connectivity is not None:
        _check_connectivity(planners, options)
    summary = run_bench(
        suite,
        planners,
        args.out,
        workers=args.workers,
        reference=args.reference,
        planner_options=options,
        progress=show_progress(args),
        on_resume=functools.partial(resume_note, str(args.out)),
        restart=args.restart,
        executor=executor_arg(args),
    )
    print(summary.to_markdown(), end="")
    if args.reference is None:
        print(
            "(APL_p is empty: it marks each planner against the one --reference names; "
            "pass --reference NAME to fill it)"
        )
    return EXIT_OK
