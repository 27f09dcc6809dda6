"""ImiPath_A*_Local against A*_Local on a generated map, with a picture

Generate a map, run ImiPath_A*_Local (with the shipped STAPNet model) and A*_Local under an 11x11
view, and A*_Global with the whole map for reference; print their results side by side and write a
PNG of the map, the executed paths, the windows along the ImiPath path and heat maps of the prior
phi at a few steps.
"""

from __future__ import annotations

import argparse

import numpy as np

from imipath.cli.options import SEED, int_in
from imipath.planners import PlanResult, make_planner

DEMO_PLANNERS = ("imipath_astar_local", "astar_local", "astar_global")
"""Planners the demo runs: ImiPath and its baseline under the 11x11 view, and the optimum."""

DEMO_SIZE_MAX = 512
"""Largest ``--size``: the picture of a bigger map is unreadable anyway."""

PRIOR_PANELS = 5
"""How many steps of the ImiPath path get a heat map of phi."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``imipath demo``; its help and description are the module docstring."""
    p.add_argument("--family", default="forest", help="map family (default forest)")
    p.add_argument(
        "--size",
        type=int_in(11, DEMO_SIZE_MAX),
        default=30,
        help=f"map side in cells, 11..{DEMO_SIZE_MAX} (default 30)",
    )
    p.add_argument("--seed", type=SEED, default=3, help="seed of the map and the query")
    p.add_argument("--model", default=None, help="checkpoint of the prior (default: shipped)")
    p.add_argument("--out", default="imipath_demo.png", help="PNG to write")


def _table(results: list[PlanResult]) -> str:
    head = f"{'planner':<20} {'status':<10} {'length':>8} {'explored':>9} {'steps':>6} {'ms':>9}"
    rows = [
        f"{r.planner:<20} {r.status.value:<10} {r.length:>8.3f} {r.expansions:>9d} "
        f"{r.steps:>6d} {r.time_s * 1e3:>9.2f}"
        for r in results
    ]
    return "\n".join([head, *rows])


def run(args: argparse.Namespace) -> int:
    from imipath.cli.exit_codes import EXIT_OK
    from imipath.extras import require_extra
    from imipath.grid.sampling import generate_instance
    from imipath.prior import resolve
    from imipath.viz.plot import plot_with_prior
    from imipath.viz.prior import prior_along_path

    require_extra("viz")  # before planning, not after
    rng = np.random.default_rng(args.seed)
    inst = generate_instance(args.family, args.size, rng=rng, min_distance=args.size / 2)
    prior = resolve(args.model)
    results = [
        make_planner(name, model=args.model if name.startswith("imipath") else None).plan(
            inst.grid, inst.start, inst.goal, rng=rng
        )
        for name in DEMO_PLANNERS
    ]
    print(f"{args.family} {args.size}x{args.size}, seed {args.seed}: {inst.start} -> {inst.goal}")
    print(_table(results))
    imipath = results[0]
    steps = sorted({int(k) for k in np.linspace(0, max(imipath.steps - 1, 0), PRIOR_PANELS)})
    phis = prior_along_path(inst.grid, inst.start, inst.goal, imipath.path, prior, steps)
    plot_with_prior(
        inst.grid,
        inst.start,
        inst.goal,
        results,
        phis,
        steps,
        args.out,
        fov=prior.encoder.fov,
        title=f"{args.family} {args.size}x{args.size}: windows along {imipath.planner}",
    )
    print(f"wrote {args.out}")
    return EXIT_OK
