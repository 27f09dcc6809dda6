"""Cost per move of a planner by map side: 5 ``large`` instances (side 30) and the first
``movingai_long`` row of each larger side, the first ``--moves`` moves of each episode.

``--whole-map`` runs the plus planners' priors over the whole map at every refresh, whatever the
side (as before they were computed tile by tile on maps above
:data:`~imipath.planners.imipath_plus.WHOLE_MAP_SIDE`), for a side-by-side comparison.

Usage (from the repository root, one thread; maps read from ``../shared/data``)::

    OMP_NUM_THREADS=1 python benchmarks/occupancy_scale.py [--planner imipath_astar_local_plus]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    """Print one Markdown row per side."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--planner", default="imipath_astar_local_plus")
    ap.add_argument("--moves", type=int, default=30)
    ap.add_argument("--data-dir", type=Path, default=Path("../shared/data"))
    ap.add_argument("--whole-map", action="store_true")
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
    if args.whole_map:
        plus.WHOLE_MAP_SIDE = 10**9
    planner = make_planner(args.planner, max_steps=args.moves)
    how = "the whole map at every refresh" if args.whole_map else "tiles above side 128"
    print(f"`{args.planner}`, first {args.moves} moves, prior over {how}\n")
    print("| side | map | moves | ms / move |")
    print("|---:|---|---:|---:|")
    for name, insts in groups.items():
        first = insts[0]
        planner.plan(first.grid, first.start, first.goal)  # warm-up: compilation, session
        spent, moves = 0.0, 0
        for inst in insts:
            t0 = time.perf_counter()
            moves += planner.plan(inst.grid, inst.start, inst.goal).steps
            spent += time.perf_counter() - t0
        side = first.grid.shape[0]
        print(f"| {side} | `{name}` | {moves} | {1e3 * spent / max(moves, 1):.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
