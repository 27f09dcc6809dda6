"""Time one full-budget colony (30 ants x 20 iterations) on 11x11 windows, one thread.

Windows: for every instance of the ``fov`` suite, the window at the start with the local goal of
the online loop (``local_goal``); instances whose local goal is the start are skipped. Each
colony is timed ``--repeat`` times (different seeds); the script prints the median and the 90th
percentile per variant, for the compiled core alone and for :func:`run_colony` (the core plus the
per-replan set-up in numpy: padding, initial pheromone, heuristic field).

    python benchmarks/aco_colony_speed.py [--budget full] [--repeat 5]
"""

from __future__ import annotations

import argparse
import functools
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from imipath.evaluation.builders import load_suite  # noqa: E402
from imipath.observe.window import crop_window  # noqa: E402
from imipath.planners.aco.engine import (  # noqa: E402
    colony_core,
    heuristic_field,
    initial_pheromone,
    run_colony,
)
from imipath.planners.aco.rules import BUDGETS, VARIANTS, variant_rules  # noqa: E402
from imipath.planners.astar import pad_grid  # noqa: E402
from imipath.planners.online import local_goal, window_reachable  # noqa: E402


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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", default="full", choices=sorted(BUDGETS))
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    ants, iterations = BUDGETS[args.budget]
    cases = windows()
    print(f"{len(cases)} windows from the fov suite, {ants} ants x {iterations} iterations")
    print(
        f"{'variant':<10} {'core med ms':>12} {'core p90':>9} {'run_colony med ms':>18} {'p90':>7}"
    )
    for variant in VARIANTS:
        rules = variant_rules(variant)
        params = rules.packed()
        core_t, full_t = [], []
        for win, src, dst in cases:
            shape = win.shape
            wp = shape[1] + 2
            blocked = pad_grid(win)
            tau0 = initial_pheromone(rules, shape, src, dst)
            eta_beta, static = heuristic_field(rules, shape, dst, "goal")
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
            core(0)  # compile / warm
            for rep in range(args.repeat):
                t0 = time.perf_counter()
                core(rep)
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
