"""Time one full-budget colony (30 ants x 20 iterations) on 11x11 windows, one thread.

Windows: for every instance of the ``fov`` suite, the window at the start with the local goal of
the online loop (``local_goal``); instances whose local goal is the start are skipped. Each
colony is timed ``--repeat`` times (different seeds); the script prints the median and the 90th
percentile per variant, for the compiled core alone and for :func:`run_colony` (the core plus the
per-replan set-up in numpy: padding, initial pheromone, heuristic field).

``--prior N``: instead, what the window prior of ImiPath_PFACO costs on the first ``N`` instances
of ``paper_large`` (``--model``, default ``paper_pfaco``; :func:`prior_cost`).

    python benchmarks/aco_colony_speed.py [--budget full] [--repeat 5]
    python benchmarks/aco_colony_speed.py --prior 30 [--model paper_pfaco]
"""

from __future__ import annotations

import argparse
import functools
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from imipath.evaluation.builders import load_suite  # noqa: E402
from imipath.observe.window import crop_window  # noqa: E402
from imipath.planners.engine.online import local_goal, window_reachable  # noqa: E402
from imipath.search.astar import pad_grid  # noqa: E402
from imipath.search.colony import (  # noqa: E402
    colony_core,
    heuristic_field,
    initial_pheromone,
    run_colony,
)
from imipath.search.colony_rules import (  # noqa: E402
    BUDGETS,
    DEFAULT_HEURISTIC,
    VARIANTS,
    draw_rho,
    variant_rules,
)


def windows(fov: int = 11) -> list[tuple[np.ndarray, tuple[int, int], tuple[int, int]]]:
    """(window, centre, local goal in window coords) for every usable ``fov`` instance."""
    out = []
    r = (fov - 1) // 2
    for inst in load_suite("fov").instances:
        win = crop_window(inst.grid, inst.start, fov)
        reach = window_reachable(win)
        g = local_goal(win, inst.start, inst.goal, reachable=reach)
        dst = (g[0] - inst.start[0] + r, g[1] - inst.start[1] + r)
        if dst != (r, r):
            out.append((np.ascontiguousarray(win), (r, r), dst))
    return out


def prior_cost(n: int, model: str) -> None:
    """Print what the window prior of ImiPath_PFACO costs on ``paper_large[:n]`` (one thread).

    Side by side, instance by instance: ``pfaco``, ``imipath_pfaco`` (phi evaluated where the
    ants stand, :class:`~imipath.planners.aco.fusion.LazyWindowPhi`), the same with every wanted
    cell evaluated up front (the former path), and ``imipath_pfaco_agent`` (the agent's cell
    only); then per replan the cells evaluated and the network calls.
    """
    from imipath.planners import make_planner
    from imipath.planners.aco import fusion, planners

    instances = load_suite("paper_large").head(n).instances
    print(f"first {n} instances of paper_large, model {model}, one thread: s per episode (mean)")
    made: list[fusion.LazyWindowPhi] = []

    class Counted(fusion.LazyWindowPhi):
        def __init__(self, *args, **kwargs):  # type: ignore[no-untyped-def]
            super().__init__(*args, **kwargs)
            made.append(self)

    class UpFront(Counted):
        def __init__(self, *args, **kwargs):  # type: ignore[no-untyped-def]
            super().__init__(*args, **kwargs)
            self.fill_all()

    rows = {
        "pfaco": ("pfaco", Counted),
        "imipath_pfaco (lazy)": (f"imipath_pfaco@model={model}", Counted),
        "imipath_pfaco (up front)": (f"imipath_pfaco@model={model}", UpFront),
        "imipath_pfaco_agent": (f"imipath_pfaco_agent@model={model}", Counted),
    }
    seconds = dict.fromkeys(rows, 0.0)
    paths: dict[str, list[tuple[tuple[int, int], ...]]] = {name: [] for name in rows}
    cells: dict[str, list[int]] = {name: [] for name in rows}
    calls: dict[str, list[int]] = {name: [] for name in rows}
    real = planners.LazyWindowPhi
    try:
        for k, inst in enumerate([instances[0], *instances]):  # the first run warms up
            for name, (spec, source) in rows.items():
                planners.LazyWindowPhi = source  # type: ignore[misc]
                made.clear()
                planner = make_planner(spec)
                t0 = time.perf_counter()
                result = planner.plan(inst.grid, inst.start, inst.goal, rng=inst.rng())
                if k == 0:
                    continue
                seconds[name] += time.perf_counter() - t0
                paths[name].append(result.path)
                cells[name] += [m.evaluated for m in made]
                calls[name] += [m.calls for m in made]
    finally:
        planners.LazyWindowPhi = real  # type: ignore[misc]
    base = seconds["pfaco"]
    for name in rows:
        c = np.mean(cells[name]) if cells[name] else 0.0
        q = np.mean(calls[name]) if calls[name] else 0.0
        print(f"  {name:<26} {seconds[name] / n:8.4f} s  x{seconds[name] / base:6.1f} pfaco  "
              f"{c:5.1f} cells {q:5.1f} calls per colony replan")  # fmt: skip
    same = paths["imipath_pfaco (lazy)"] == paths["imipath_pfaco (up front)"]
    print(f"lazy and up-front paths identical on all {n} instances: {same}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", default="full", choices=sorted(BUDGETS))
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--prior", type=int, default=0, metavar="N")
    parser.add_argument("--model", default="paper_pfaco", help="the prior of --prior")
    args = parser.parse_args()
    if args.prior:
        prior_cost(args.prior, args.model)
        return
    ants, iterations = BUDGETS[args.budget]
    cases = windows()
    print(f"{len(cases)} windows from the fov suite, {ants} ants x {iterations} iterations")
    print(
        f"{'variant':<10} {'core med ms':>12} {'core p90':>9} {'run_colony med ms':>18} {'p90':>7}"
    )
    for variant in VARIANTS:
        rules = draw_rho(variant_rules(variant), np.random.default_rng(0))
        params = rules.packed()
        core_t, full_t = [], []
        for win, src, dst in cases:
            shape = win.shape
            wp = shape[1] + 2
            blocked = pad_grid(win)
            tau0 = initial_pheromone(rules, shape, src, dst)
            eta_beta, static = heuristic_field(rules, shape, dst, DEFAULT_HEURISTIC)
            s, g = (src[0] + 1) * wp + src[1] + 1, (dst[0] + 1) * wp + dst[1] + 1
            core = functools.partial(
                colony_core,
                blocked,
                wp,
                s,
                g,
                ants,
                iterations,
                params,
                tau0,
                static,
                eta_beta,
                rules.smooth,
                False,
            )
            known = np.ones(blocked.shape[0], dtype=np.bool_)
            core(0, known)  # compile / warm
            for rep in range(args.repeat):
                t0 = time.perf_counter()
                core(rep, known)
                core_t.append(time.perf_counter() - t0)
                rng = np.random.default_rng(rep)
                t0 = time.perf_counter()
                run_colony(win, src, dst, rules, ants=ants, iterations=iterations, rng=rng)
                full_t.append(time.perf_counter() - t0)
        c = np.array(core_t) * 1e3
        f = np.array(full_t) * 1e3
        print(
            f"{variant:<10} {np.median(c):12.3f} {np.percentile(c, 90):9.3f} "
            f"{np.median(f):18.3f} {np.percentile(f, 90):7.3f}"
        )


if __name__ == "__main__":
    main()
