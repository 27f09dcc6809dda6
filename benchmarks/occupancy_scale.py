"""Cost per move of a plus planner by map side, with its prior over the whole map at every
refresh and as it runs (above :data:`~imipath.planners.imipath_plus.WHOLE_MAP_SIDE`: the field
tile by tile where read, the occupancy only where its input changed), side by side.

Maps: 5 ``large`` instances (side 30) and the first ``movingai_long`` row of each larger side;
the first ``--moves`` moves of each episode; the two settings alternate ``--repeats`` times per
map and the table gives each one's median, so a changing machine load falls on both alike.

``--profile N`` instead runs the first N moves on the largest map as it runs, under cProfile,
and prints the costliest functions (where a move's time goes; ``--whole-map`` for the other
setting).

Usage (from the repository root, one thread; maps read from ``../shared/data``)::

    OMP_NUM_THREADS=1 python benchmarks/occupancy_scale.py [--planner imipath_astar_local_plus]
    OMP_NUM_THREADS=1 python benchmarks/occupancy_scale.py --profile 20 [--whole-map]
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


def _profile(spec: str, inst: Any, moves: int, *, whole_map: bool) -> int:
    """Profile ``moves`` moves of ``inst`` after a warm-up episode; print the top functions."""
    import cProfile
    import pstats

    import imipath.planners.imipath_plus as plus
    from imipath.planners import make_planner

    if whole_map:
        plus.WHOLE_MAP_SIDE = 10**9
    planner = make_planner(spec, max_steps=moves)
    planner.plan(inst.grid, inst.start, inst.goal)
    profile = cProfile.Profile()
    profile.runcall(planner.plan, inst.grid, inst.start, inst.goal)
    how = "whole map" if whole_map else "as it runs"
    print(f"`{spec}` on `{inst.family}`, {moves} moves, {how}")
    pstats.Stats(profile).sort_stats("tottime").print_stats(12)
    return 0


def main(argv: list[str] | None = None) -> int:
    """Print one Markdown row per side."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--planner", default="imipath_astar_local_plus")
    ap.add_argument("--moves", type=int, default=30)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--data-dir", type=Path, default=Path("../shared/data"))
    ap.add_argument("--profile", type=int, default=0, help="moves to profile on the largest map")
    ap.add_argument("--whole-map", action="store_true", help="with --profile: whole-map passes")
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
    if args.profile:
        return _profile(args.planner, max(groups.values(), key=lambda g: g[0].grid.size)[0],
                        args.profile, whole_map=args.whole_map)  # fmt: skip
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
