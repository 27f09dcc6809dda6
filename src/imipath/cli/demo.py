"""``imipath demo``: plan on a generated map with several planners and draw the result."""

from __future__ import annotations

import argparse

import numpy as np

from imipath.planners import available_planners, make_planner

DEMO_PLANNERS = ("astar_global", "astar_local", "dstar_lite")
"""Planners the demo runs, in order, when they are available."""


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "demo",
        help="plan on a generated map and write a picture",
        description="Generate a map, run the planners side by side under an 11x11 view "
        "(A*_Global sees the whole map), print their results and write a PNG.",
    )
    p.add_argument("--family", default="bugtrap_forest", help="map family (default bugtrap_forest)")
    p.add_argument("--size", type=int, default=30, help="map side in cells (default 30)")
    p.add_argument("--seed", type=int, default=0, help="seed of the map and the query")
    p.add_argument("--out", default="imipath_demo.png", help="PNG to write")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from imipath.cli.main import EXIT_OK
    from imipath.grid.sampling import generate_instance
    from imipath.viz.plot import plot_results

    rng = np.random.default_rng(args.seed)
    inst = generate_instance(args.family, args.size, rng=rng, min_distance=args.size / 2)
    names = [n for n in DEMO_PLANNERS if n in available_planners()]
    results = [make_planner(n).plan(inst.grid, inst.start, inst.goal, rng=rng) for n in names]
    print(f"{args.family} {args.size}x{args.size}, seed {args.seed}: {inst.start} -> {inst.goal}")
    print(f"{'planner':<14} {'status':<10} {'length':>8} {'expanded':>9} {'time ms':>9}")
    for res in results:
        print(
            f"{res.planner:<14} {res.status.value:<10} {res.length:>8.3f} "
            f"{res.expansions:>9d} {res.time_s * 1e3:>9.2f}"
        )
    online = [r for r in results if r.planner != "astar_global"]
    shown = online + [r for r in results if r.planner == "astar_global"]
    plot_results(
        inst.grid,
        inst.start,
        inst.goal,
        shown,
        args.out,
        fov=11 if online else None,
        title=f"{args.family} {args.size}x{args.size}: windows of {shown[0].planner}",
    )
    print(f"wrote {args.out}")
    return EXIT_OK
