"""run a MovingAI .scen file and count rows matching the optimal length

Run every scenario row, write one CSV row each, and print `matched X/Y`. A row matches when |length
- optimal| <= max(1e-4, 1e-5 * optimal); rows of optimal length 0 with start != goal are unreachable
pairs and match when the planner reports no_path.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

import numpy as np

from imipath.cli.options import (
    PATH,
    POSITIVE,
    add_planner_options,
    add_progress_option,
    planner_options,
    show_progress,
)
from imipath.errors import MapFormatError
from imipath.files import atomic_write
from imipath.planners import Status, make_planner
from imipath.planners.engine.base import warm_up

COLUMNS = (
    "index",
    "start_row",
    "start_col",
    "goal_row",
    "goal_col",
    "optimal",
    "length",
    "status",
    "explored",
    "time_s",
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``imipath scen``; its help and description are the module docstring."""
    p.add_argument("scen", metavar="PATH.scen", help="MovingAI scenario file")
    p.add_argument("--map", metavar="PATH", help="map file (default: the map named in the rows)")
    add_planner_options(p, default="astar_global")
    p.add_argument("--limit", type=POSITIVE, default=None, help="run only the first N rows")
    p.add_argument(
        "--out", type=PATH, metavar="FILE.csv", help="write per-row results here (atomically)"
    )
    add_progress_option(p)


def row_matches(optimal: float, length: float, status: Status, unreachable: bool) -> bool:
    """The match rule of ``imipath scen`` (see the subcommand's help)."""
    if unreachable:
        return status is Status.NO_PATH
    return status is Status.SOLVED and abs(length - optimal) <= max(1e-4, 1e-5 * optimal)


def run(args: argparse.Namespace) -> int:
    """Run ``imipath scen`` on the parsed ``args``; return the exit code."""
    from tqdm import tqdm

    from imipath.cli.exit_codes import EXIT_NOT_SOLVED, EXIT_OK
    from imipath.grid.formats import load_map
    from imipath.grid.scenarios import check_scenario, read_scen, resolve_scen_map

    rows = read_scen(args.scen)
    if args.limit is not None:
        rows = rows[: args.limit]
    if not rows:
        raise MapFormatError(f"{args.scen} holds no scenario rows")
    planner = make_planner(args.planner, **planner_options(args))
    warm_up(planner)
    rng = np.random.default_rng(args.seed)
    grids: dict[Path, np.ndarray] = {}
    records = []
    matched = 0
    bar = tqdm(rows, desc="scenarios", unit="row", disable=not show_progress(args), file=sys.stderr)
    for sc in bar:
        map_path = Path(args.map) if args.map else resolve_scen_map(args.scen, sc)
        if map_path not in grids:
            grids[map_path] = load_map(map_path)
        grid = grids[map_path]
        check_scenario(grid, sc)
        result = planner.plan(grid, sc.start, sc.goal, rng=rng)
        ok = row_matches(sc.optimal, result.length, result.status, sc.is_unreachable)
        matched += ok
        records.append(
            (
                sc.index,
                *sc.start,
                *sc.goal,
                sc.optimal,
                result.length if result.solved else math.nan,
                result.status.value,
                result.explored,
                result.time_s,
            )
        )
    if args.out:
        with atomic_write(args.out, newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(COLUMNS)
            writer.writerows(records)
    print(f"matched {matched}/{len(rows)}")
    return EXIT_OK if matched == len(rows) else EXIT_NOT_SOLVED
