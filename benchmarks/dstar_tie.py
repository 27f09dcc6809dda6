"""D* Lite's tie-break among equally short next moves, against replanning A* (the same policy).

D* Lite and ``astar_replan`` follow a shortest path on the same optimistic belief; they differ only
in which of several equally short paths they take, and on open maps that choice decides what the
agent sees next. This compares ``dstar_lite`` (``tie=order``, the first move in move order) and
``dstar_lite@tie=goal`` (the move whose cell is nearest the goal in a straight line) with
``astar_replan``, paired per row: path length over the row's optimum (mean), and the ratio of
summed lengths to replanning A*'s.

Rows (maps read from ``../shared/data/movingai``):

- ``--rows validation`` (what the choice is made on): the 20 longest scenario rows of every map
  in no suite (longer side 65 to 255: game, room and warehouse maps) and the training city
  (Berlin_1_256);
- ``--rows test``: the first ``--per-map`` rows of each map of the ``movingai_long`` suite.

Usage (from the repository root, one thread)::

    python benchmarks/dstar_tie.py --rows validation > docs/scale_plots/dstar_tie_validation.md
    python benchmarks/dstar_tie.py --rows test --per-map 5 > docs/scale_plots/dstar_tie_test.md
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
from collections import defaultdict  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from imipath.grid.core import Cell  # noqa: E402

PLANNERS = ("astar_replan", "dstar_lite", "dstar_lite@tie=goal")
ROWS_PER_MAP = 20


def validation_rows(data_dir: Path) -> list[tuple[str, np.ndarray, Cell, Cell, float]]:
    """``(map name, grid, start, goal, optimum)`` of the 20 longest rows of each validation map."""
    from imipath.grid.formats import load_map
    from imipath.grid.scenarios import read_scen, resolve_scen_map

    out = []
    for scen_path in sorted((data_dir / "movingai").glob("*.scen")):
        found = [s for s in read_scen(scen_path) if not s.is_unreachable and s.start != s.goal]
        if not found:
            continue
        side = max(found[0].width, found[0].height)
        map_path = resolve_scen_map(scen_path, found[0])
        if not (64 < side < 256 or map_path.stem.startswith("Berlin_1_256")):
            continue
        grid = load_map(map_path)
        longest = sorted(found, key=lambda s: (-s.optimal, s.index))[:ROWS_PER_MAP]
        out += [(map_path.stem, grid, s.start, s.goal, s.optimal) for s in longest]
    return out


def test_rows(data_dir: Path, per_map: int) -> list[tuple[str, np.ndarray, Cell, Cell, float]]:
    """The first ``per_map`` rows of each map of ``movingai_long``."""
    from imipath.evaluation.builders import load_suite

    taken: dict[str, int] = defaultdict(int)
    out = []
    for inst in load_suite("movingai_long", data_dir=data_dir).instances:
        name = str(inst.family)
        if taken[name] < per_map and inst.optimal is not None:
            taken[name] += 1
            out.append((name, inst.grid, inst.start, inst.goal, float(inst.optimal)))
    return out


def main(argv: list[str] | None = None) -> int:
    """Run the rows and print a Markdown table per map and over all rows."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", choices=("validation", "test"), default="validation")
    ap.add_argument("--per-map", type=int, default=5)
    ap.add_argument("--data-dir", type=Path, default=Path("../shared/data"))
    args = ap.parse_args(argv)
    from imipath.planners import make_planner
    from imipath.planners.engine.result import Status

    if args.rows == "validation":
        rows = validation_rows(args.data_dir)
    else:
        rows = test_rows(args.data_dir, args.per_map)
    planners = [make_planner(p) for p in PLANNERS]
    lengths: dict[str, list[list[float]]] = defaultdict(list)
    for i, (name, grid, start, goal, optimum) in enumerate(rows):
        got = []
        for p in planners:
            res = p.plan(grid, start, goal)
            got.append(res.length if res.status is Status.SOLVED else float("nan"))
        lengths[name].append([optimum, *got])
        line = ", ".join(f"{x:.1f}" for x in got)
        print(f"row {i + 1}/{len(rows)} {name}: {line}", file=sys.stderr, flush=True)
    print(f"{args.rows} rows: {len(rows)}\n")
    head = " | ".join(f"`{p}` x opt" for p in PLANNERS)
    print(f"| map | rows | {head} | `dstar_lite` / A* | `@tie=goal` / A* |")
    print("|---|---:|" + "---:|" * (len(PLANNERS) + 2))
    groups = {**lengths, "all": [r for rs in lengths.values() for r in rs]}
    for name, rs in groups.items():
        a = np.array(rs)
        a = a[np.isfinite(a).all(axis=1)]
        over = [f"{np.mean(a[:, j + 1] / a[:, 0]):.3f}" for j in range(len(PLANNERS))]
        ratios = [f"{a[:, j].sum() / a[:, 1].sum():.3f}" for j in (2, 3)]
        print(f"| {name} | {len(a)} | " + " | ".join(over + ratios) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
