"""Time one full-budget colony (30 ants x 20 iterations) on 11x11 windows, one thread.

Windows: for every instance of the ``fov`` suite, the window at the start with the local goal of
the online loop (``local_goal``); instances whose local goal is the start are skipped. Each
colony is timed ``--repeat`` times (different seeds); the script prints the median and the 90th
percentile per variant, for the compiled core alone and for :func:`run_colony` (the core plus the
per-replan set-up in numpy: padding, initial pheromone, heuristic field).

``--prior N``: instead, what the window prior of ImiPath_PFACO costs on the first ``N`` instances
of suite ``large`` (shipped ``default`` model, one thread): per replan, the batched observations
built cell by cell with ``ObservationEncoder.encode`` (the former path) and in one compiled pass
(``window_observations``), the network call, and per episode the time of ``pfaco``,
``imipath_pfaco`` (window prior) and ``imipath_pfaco_agent`` (agent's cell only), interleaved
instance by instance.

    python benchmarks/aco_colony_speed.py [--budget full] [--repeat 5]
    python benchmarks/aco_colony_speed.py --prior 30
"""

from __future__ import annotations

import argparse
import functools
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from requires import require  # noqa: E402

from imipath.evaluation.builders import load_suite  # noqa: E402
from imipath.observe.window import crop_window  # noqa: E402
from imipath.planners.aco.engine import (  # noqa: E402
    colony_core,
    heuristic_field,
    initial_pheromone,
    run_colony,
)
from imipath.planners.aco.rules import (  # noqa: E402
    BUDGETS,
    DEFAULT_HEURISTIC,
    VARIANTS,
    draw_rho,
    variant_rules,
)
from imipath.planners.online import local_goal, window_reachable  # noqa: E402
from imipath.search.astar import pad_grid  # noqa: E402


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


def prior_cost(n: int) -> None:
    """Print the window prior's cost per replan and per episode on ``large[:n]``."""
    require("train")
    import torch

    from imipath.planners import make_planner
    from imipath.planners.aco import fusion, planners
    from imipath.prior import resolve

    torch.set_num_threads(1)
    resolve(None)  # load the network once, under one thread
    instances = load_suite("large").head(n).instances
    print(f"first {n} instances of large, one thread, ONNX Runtime: seconds per episode (mean)")
    names = ("pfaco", "imipath_pfaco", "imipath_pfaco_agent")
    planners_by_name = {name: make_planner(name) for name in names}
    for planner in planners_by_name.values():  # warm: compile, load the network
        planner.plan(instances[0].grid, instances[0].start, instances[0].goal)
    seconds = dict.fromkeys(names, 0.0)
    replans = dict.fromkeys(names, 0)
    for inst in instances:  # interleaved: every instance by the three planners back to back
        for name, planner in planners_by_name.items():
            t0 = time.perf_counter()
            replans[name] += planner.plan(inst.grid, inst.start, inst.goal, rng=inst.rng()).replans
            seconds[name] += time.perf_counter() - t0
    for name in names:
        per, steps = seconds[name] / n, replans[name] / n
        print(f"  {name:<22} {per:.4f} s/episode  {steps:.1f} replans/episode")
    timings: list[tuple[int, float, float, float]] = []
    real_window_phi = fusion.window_phi

    def measured(ctx, prior, *, radius=None, target=None):  # type: ignore[no-untyped-def]
        timings.append(_replan_costs(ctx, prior, target))
        return real_window_phi(ctx, prior, radius=radius, target=target)

    planners.window_phi = measured
    try:
        planner = make_planner("imipath_pfaco")
        for inst in instances:
            planner.plan(inst.grid, inst.start, inst.goal, rng=inst.rng())
    finally:
        planners.window_phi = real_window_phi
    arr = np.array(timings)
    print(f"per replan of imipath_pfaco ({len(arr)} replans, {arr[:, 0].mean():.1f} cells):")
    for col, label in ((1, "encode, cell by cell"), (2, "encode, one compiled pass"),
                       (3, "network (one batched call)")):  # fmt: skip
        print(f"  {label:<28} {arr[:, col].mean() * 1e3:.3f} ms mean")


def _replan_costs(ctx, prior, target) -> tuple[int, float, float, float]:  # type: ignore[no-untyped-def]
    """(cells, seconds: per-cell encode, compiled encode, network) of one replan's window prior."""
    from imipath.planners.aco.fusion import window_observations

    mask = ctx.reachable.copy()
    mask[target] = False
    cells = np.argwhere(mask)
    encoder = prior.encoder
    history = np.asarray(ctx.trajectory, dtype=np.int64)
    t0 = time.perf_counter()
    slow = np.empty((len(cells), 4, ctx.fov, ctx.fov), dtype=np.float32)
    for b, (i, j) in enumerate(cells):
        cell = ctx.to_map((int(i), int(j)))
        hist = history if cell == ctx.position else np.vstack([history, [cell]])
        encoder.encode(ctx.knowledge.window_at(cell), cell, ctx.start, ctx.goal, hist,
                       out=slow[b])  # fmt: skip
    t1 = time.perf_counter()
    fast = window_observations(ctx, encoder, cells)
    t2 = time.perf_counter()
    prior.probs(fast)
    t3 = time.perf_counter()
    assert np.array_equal(slow, fast), "the compiled encoder must match the encoder"
    return len(cells), t1 - t0, t2 - t1, t3 - t2


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", default="full", choices=sorted(BUDGETS))
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--prior", type=int, default=0, metavar="N")
    args = parser.parse_args()
    if args.prior:
        prior_cost(args.prior)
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
