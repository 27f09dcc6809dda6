"""ImiPath_A*_Local and ImiPath+ against A*_Local on a generated map, with a picture

Generate a map, run ImiPath_A*_Local (with the shipped STAPNet model), ImiPath+
(imipath_astar_local_plus, the shipped occupancy prior; beyond the paper) and A*_Local under an
11x11 view, and A*_Global with the whole map for reference; print their results side by side, the
measured change of each learned planner against A*_Local (signed, with its direction in words), one
line saying which planner gave the shortest path, the fewest explored nodes and the least time
here, and write a figure (PNG by default; --out, default imipath_demo.png in the current folder) of
the map, the executed paths, the windows along the ImiPath path and heat maps of the prior phi at a
few steps. The default map (forest, seed 5) is a typical one: there, as over the benchmark suites,
ImiPath_A*_Local finds A*_Local's path with more explored nodes, and ImiPath+ a shorter one at
several times the time.
"""

from __future__ import annotations

import argparse

import numpy as np

from imipath.cli.options import PATH, SEED, int_in, model_help
from imipath.planners import PlanResult, make_planner
from imipath.planners.engine.base import warm_up

OMNISCIENT = "astar_global"
"""The demo's reference planner: it sees the whole map, so it is left out of the advice line."""

DEMO_PLANNERS = ("imipath_astar_local", "astar_local", "imipath_astar_local_plus", OMNISCIENT)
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
    p.add_argument("--seed", type=SEED, default=5, help="seed of the map and the query (default 5)")
    p.add_argument("--model", metavar="NAME|PATH", default=None, help=model_help())
    p.add_argument(
        "--out",
        type=PATH,
        default="imipath_demo.png",
        help="figure to write (.png, .pdf, .svg or .jpg; default imipath_demo.png in the current "
        "folder)",
    )


def _table(results: list[PlanResult]) -> str:
    w = max(20, *(len(r.planner) for r in results))
    head = f"{'planner':<{w}} {'status':<10} {'length':>8} {'explored':>9} {'steps':>6} {'ms':>9}"
    rows = [
        f"{r.planner:<{w}} {r.status.value:<10} {r.length:>8.3f} {r.explored:>9d} "
        f"{r.steps:>6d} {r.time_s * 1e3:>9.2f}"
        for r in results
    ]
    return "\n".join([head, *rows])


def change_line(imipath: PlanResult, baseline: PlanResult, page: str = "docs/results.md") -> str:
    """One line: what the prior changed against its baseline on this map, as measured, each
    change signed and spelled out ("2.1% longer", "27.2% fewer")."""
    if not (imipath.solved and baseline.solved):
        return (
            f"change not measured here: {imipath.planner} {imipath.status.value}, "
            f"{baseline.planner} {baseline.status.value}"
        )
    length = _change(imipath.length, baseline.length, ("shorter", "longer"))
    explored = _change(imipath.explored, baseline.explored, ("fewer", "more"))
    time = f"{imipath.time_s / baseline.time_s:.1f}x" if baseline.time_s else "n/a"
    return (
        f"change of {imipath.planner} against {baseline.planner} here: path length "
        f"{imipath.length:.3f} vs {baseline.length:.3f} ({length}), explored nodes "
        f"{imipath.explored} vs {baseline.explored} ({explored}), time "
        f"{imipath.time_s * 1e3:.2f} vs {baseline.time_s * 1e3:.2f} ms ({time}); "
        f"over the suites: {page}"
    )


def _change(ours: float, theirs: float, words: tuple[str, str]) -> str:
    """``ours`` against ``theirs`` as a signed percentage and its direction, e.g.
    ``-27.2%, 27.2% fewer``; ``words`` are (below, above)."""
    if not theirs:
        return "n/a"
    pct = 100.0 * (ours / theirs - 1.0)
    if round(pct, 1) == 0:
        return "+0.0%, the same"
    return f"{pct:+.1f}%, {abs(pct):.1f}% {words[pct > 0]}"


def advice_line(results: list[PlanResult]) -> str:
    """One line: which planner under the window gave the shortest path, the fewest explored
    nodes and the least time on this map (ties named together), the one to use for each."""
    local = [r for r in results if r.solved and not r.planner.startswith(OMNISCIENT)]
    if not local:
        return "which planner to use: none of the planners under the window solved this map"

    def best(key: str, value: list[float]) -> str:
        low = min(value)
        names = [r.planner for r, v in zip(local, value, strict=True) if round(v - low, 9) == 0]
        return f"{key}: {' or '.join(names)}"

    return "which planner to use, as measured here: " + "; ".join(
        (
            best("for the shortest path", [round(r.length, 3) for r in local]),
            best("for the fewest explored nodes", [float(r.explored) for r in local]),
            best("for the least time", [r.time_s for r in local]),
        )
    )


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
    print(change_line(results[0], results[1]))
    print(change_line(results[2], results[1], "docs/occupancy.md"))
    print(advice_line(results))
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
