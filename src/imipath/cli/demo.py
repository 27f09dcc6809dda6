"""ImiPath_A*_Local and ImiPath+ against A*_Local on a generated map, with a picture

Generate a map, run ImiPath_A*_Local (with the shipped STAPNet model), ImiPath+
(imipath_astar_local_plus, the shipped field prior; beyond the paper) and A*_Local under an 11x11
view, and A*_Global with the whole map for reference; print their results side by side with the
measured gain of each over A*_Local, and write a figure (PNG by default) of the map, the executed
paths, the windows along the ImiPath path and heat maps of the prior phi at a few steps.
"""

from __future__ import annotations

import argparse

import numpy as np

from imipath.cli.options import PATH, SEED, int_in, model_help
from imipath.planners import PlanResult, make_planner
from imipath.planners.base import warm_up

DEMO_PLANNERS = ("imipath_astar_local", "astar_local", "imipath_astar_local_plus", "astar_global")
"""Planners the demo runs: ImiPath, its baseline and ImiPath+ under the 11x11 view, and the
optimum."""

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
    p.add_argument("--model", metavar="NAME|PATH", default=None, help=model_help())
    p.add_argument(
        "--out",
        type=PATH,
        default="imipath_demo.png",
        help="figure to write (.png, .pdf, .svg or .jpg; default imipath_demo.png)",
    )


def _table(results: list[PlanResult]) -> str:
    w = max(20, *(len(r.planner) for r in results))
    head = f"{'planner':<{w}} {'status':<10} {'length':>8} {'explored':>9} {'steps':>6} {'ms':>9}"
    rows = [
        f"{r.planner:<{w}} {r.status.value:<10} {r.length:>8.3f} {r.expansions:>9d} "
        f"{r.steps:>6d} {r.time_s * 1e3:>9.2f}"
        for r in results
    ]
    return "\n".join([head, *rows])


def gain_line(imipath: PlanResult, baseline: PlanResult, page: str = "docs/results.md") -> str:
    """One line: what the prior changed against its baseline on this map, as measured
    (a negative change is a gain)."""
    if not (imipath.solved and baseline.solved):
        return (
            f"gain not measured here: {imipath.planner} {imipath.status.value}, "
            f"{baseline.planner} {baseline.status.value}"
        )
    return (
        f"gain of {imipath.planner} over {baseline.planner} here: path length "
        f"{imipath.length:.3f} vs {baseline.length:.3f} ({_change(imipath.length, baseline.length)}"
        f"), explored nodes {imipath.expansions} vs {baseline.expansions} "
        f"({_change(imipath.expansions, baseline.expansions)}); over the suites: {page}"
    )


def _change(ours: float, theirs: float) -> str:
    return f"{100.0 * (ours / theirs - 1.0):+.1f}%" if theirs else "n/a"


def run(args: argparse.Namespace) -> int:
    from imipath.cli.exit_codes import EXIT_OK
    from imipath.extras import require_extra
    from imipath.grid.sampling import generate_instance
    from imipath.prior import resolve
    from imipath.viz.plot import figure_format, plot_with_prior
    from imipath.viz.prior import prior_along_path

    require_extra("viz")  # before planning, not after
    figure_format(args.out)
    rng = np.random.default_rng(args.seed)
    inst = generate_instance(args.family, args.size, rng=rng, min_distance=args.size / 2)
    prior = resolve(args.model)
    planners = [
        make_planner(name, model=args.model if name == "imipath_astar_local" else None)
        for name in DEMO_PLANNERS
    ]
    for planner in planners:  # compiles once, so the times below are the searches' own
        warm_up(planner)
    results = [p.plan(inst.grid, inst.start, inst.goal, rng=rng) for p in planners]
    print(f"{args.family} {args.size}x{args.size}, seed {args.seed}: {inst.start} -> {inst.goal}")
    print(_table(results))
    print("(times exclude the one-off compilation: each planner ran once on a 5x5 map first)")
    print(gain_line(results[0], results[1]))
    print(gain_line(results[2], results[1], "docs/imipath_astar.md#imipath-beyond-the-paper"))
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
