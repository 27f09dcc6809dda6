"""Cost per move of a plus planner by map side, with its prior over the whole map at every
refresh and as it runs (above :data:`~imipath.planners.imipath_plus.WHOLE_MAP_SIDE`: the field
tile by tile where read, the occupancy only where its input changed), side by side.

Maps: 5 ``large`` instances (side 30) and the first ``movingai_long`` row of each larger side;
the first ``--moves`` moves of each episode; the two settings alternate ``--repeats`` times per
map and the table gives each one's median, so a changing machine load falls on both alike.

Usage (from the repository root, one thread; maps read from ``../shared/data``)::

    OMP_NUM_THREADS=1 python benchmarks/occupancy_scale.py [--planner imipath_astar_local_plus]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any


def _ms_per_move(planner: Any, instances: Sequence[Any]) -> tuple[float, int]:
    spent, moves = 0.0, 0
    for inst in instances:
        t0 = time.perf_counter()
        moves += planner.plan(inst.grid, inst.start, inst.goal).steps
        spent += time.perf_counter() - t0
    return 1e3 * spent / max(moves, 1), moves


def main(argv: list[str] | None = None) -> int:
    """Print one Markdown row per side."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--planner", default="imipath_astar_local_plus")
    ap.add_argument("--moves", type=int, default=30)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--data-dir", type=Path, default=Path("../shared/data"))
    args = ap.parse_args(argv)
    import imipath.planners.imipath_plus as plus
    from imipath.evaluation.builders import load_suite
    from imipath.planners import make_planner

    groups = {"large": load_suite("large").instances[:5]}
    sides = {groups["large"][0].grid.shape[0]}
    for inst in load_suite("movingai_long", data_dir=args.data_dir).instances:
        if inst.grid.shape[0] not in sides:  # the first row of each side
            sides.add(inst.grid.shape[0])
            groups[inst.family] = (inst,)
    planner = make_planner(args.planner, max_steps=args.moves)
    tiled_above = plus.WHOLE_MAP_SIDE
    settings = {"whole": 10**9, "tiles": tiled_above}
    print(f"`{args.planner}`, first {args.moves} moves, median of {args.repeats} runs\n")
    print("| side | map | moves | whole map ms / move | as it runs ms / move | ratio |")
    print("|---:|---|---:|---:|---:|---:|")
    for name, insts in groups.items():
        times: dict[str, list[float]] = {k: [] for k in settings}
        moves = 0
        for repeat in range(args.repeats + 1):  # the first round warms up (compilation)
            for key, side in settings.items():
                plus.WHOLE_MAP_SIDE = side
                ms, moves = _ms_per_move(planner, insts)
                if repeat:
                    times[key].append(ms)
        whole, tiles = (statistics.median(times[k]) for k in settings)
        side = insts[0].grid.shape[0]
        print(
            f"| {side} | `{name}` | {moves} | {whole:.2f} | {tiles:.2f} | {whole / tiles:.1f} |",
            flush=True,
        )
    plus.WHOLE_MAP_SIDE = tiled_above
    return 0


if __name__ == "__main__":
    sys.exit(main())
