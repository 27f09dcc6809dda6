"""drive a simulated robot through a top-down image, one window at a time

Threshold a top-down image (Otsu, or --threshold), cut it into cells of --cell-mm, and run the
closed loop: a simulated robot senses the --fov-mm window at its cell, the navigator picks the move,
the robot executes it (with --slip) and is re-localised from the image. Writes the composite of the
local windows along the path (the paper's Fig. 7a) with --out. Exit 0 when the goal is reached, 3
when not, 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

import numpy as np

from imipath.cli.options import (
    PATH,
    SEED,
    add_online_options,
    add_progress_option,
    frame_progress,
    int_in,
    parse_cell,
    planner_options,
)

_IMAGE_OPTIONS = ("width_mm", "cell_mm", "threshold", "invert", "free_fraction")
"""The options passed on to :func:`~imipath.grid.image.image_to_grid` under their own names."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``imipath navigate``; its help and description are the module docstring."""
    p.add_argument("--image", required=True, metavar="PHOTO.png", help="top-down grey/RGB image")
    p.add_argument(
        "--width-mm",
        type=float,
        default=76.0,
        help="physical width the image covers, mm (default 76, the paper's arena)",
    )
    p.add_argument("--cell-mm", type=float, required=True, metavar="C", help="cell side, mm")
    p.add_argument(
        "--fov-mm",
        type=float,
        default=11.0,
        help="side of the robot's field of view, mm (default 11; an odd number of cells; "
        "--fov gives it in cells instead)",
    )
    p.add_argument(
        "--threshold",
        type=int,
        default=None,
        help="grey level 1..255 from which a pixel is free (default: Otsu's)",
    )
    p.add_argument("--invert", action="store_true", help="dark pixels are free (dark channels)")
    p.add_argument(
        "--free-fraction",
        type=float,
        default=0.5,
        help="share of free pixels that makes a cell free (default 0.5)",
    )
    p.add_argument("--start", type=parse_cell, required=True, metavar="R,C", help="start cell")
    p.add_argument("--goal", type=parse_cell, required=True, metavar="R,C", help="goal cell")
    p.add_argument(
        "--pixels",
        action="store_true",
        help="--start and --goal are image pixels (row,col), not cells",
    )
    p.add_argument(
        "--planner",
        default="imipath_astar_local",
        metavar="SPEC",
        help="online planner spec (default imipath_astar_local)",
    )
    add_online_options(p)
    p.add_argument(
        "--slip",
        type=float,
        default=0.0,
        metavar="P",
        help="probability that a move turns 45 degrees (default 0)",
    )
    p.add_argument("--seed", type=SEED, default=0, help="seed of the slip and of the planner")
    p.add_argument(
        "--windows", type=int_in(0, 100), default=8, help="windows drawn in the figure (8)"
    )
    p.add_argument(
        "--out",
        type=PATH,
        metavar="FIGURE.png",
        help="write the composite figure (Fig. 7; .png, .pdf, .svg or .jpg, by the suffix)",
    )
    p.add_argument("--animate", type=PATH, metavar="RUN.gif", help="write the episode's animation")
    add_progress_option(p, " of --animate")
    p.add_argument("--json", action="store_true", help="print the run's summary as JSON")
    p.set_defaults(fov=None, corner_cutting=False)


def run(args: argparse.Namespace) -> int:
    """Run ``imipath navigate`` on the parsed ``args``; return the exit code."""
    from imipath.cli.exit_codes import EXIT_NOT_SOLVED, EXIT_OK
    from imipath.errors import ConfigError
    from imipath.grid.core import validate_query
    from imipath.grid.image import fov_cells, image_to_grid, read_grey
    from imipath.observe.window import check_fov
    from imipath.planners.engine.navigator import Navigator, SimulatedRobot, drive

    if args.windows < 1:
        raise ConfigError(f"--windows must be at least 1, got {args.windows}")
    grey = read_grey(args.image)
    img = image_to_grid(grey, **{name: getattr(args, name) for name in _IMAGE_OPTIONS})
    fov = fov_cells(args.fov_mm, args.cell_mm) if args.fov is None else check_fov(args.fov)
    start, goal = args.start, args.goal
    if args.pixels:
        start, goal = img.cell_of_pixel(start), img.cell_of_pixel(goal)
    start, goal = validate_query(img.grid, start, goal)
    options = {**planner_options(args), "fov": fov}
    if args.out:
        from imipath.viz.plot import figure_format

        figure_format(args.out)
    nav = Navigator(args.planner, img.grid.shape, record=bool(args.animate), **options)
    if args.animate:
        from imipath.viz.animate import check_animation

        check_animation(nav.planner, args.animate)
    robot = SimulatedRobot(
        img.grid, start, fov=fov, slip=args.slip, rng=np.random.default_rng([args.seed, 1])
    )
    result = drive(nav, robot, goal, rng=np.random.default_rng(args.seed))
    summary = _summary(args, img, fov, start, goal, result, robot.slips)
    if args.out:
        from imipath.viz.closed_loop import plot_window_composite

        plot_window_composite(
            img.grid,
            nav.history,
            result.path,
            start,
            goal,
            args.out,
            windows=args.windows,
            image=grey,
            cell_px=img.cell_px,
            title=f"{result.planner}: {result.status.value}, {result.steps} moves, "
            f"{img.grid.shape[0]}x{img.grid.shape[1]} cells of {args.cell_mm:g} mm",
        )
    if args.animate:
        from imipath.viz.animate import animate_episode, planner_prior
        from imipath.viz.closed_loop import phi_along

        prior, label = planner_prior(nav.planner)
        phis = phi_along(nav.history, prior, start, goal)
        animate_episode(
            nav.history,
            start,
            goal,
            args.animate,
            phis=phis,
            phi_label=label,
            title=f"{result.planner}: {result.status.value}",
            progress=frame_progress(args),
        )
    if args.json:
        print(json.dumps(summary))
    else:
        print(
            f"{result.planner}: {result.status.value}  {result.steps} moves  length "
            f"{result.length:.2f} cells ({result.length * args.cell_mm:.1f} mm)  slips "
            f"{robot.slips}  grid {img.grid.shape[0]}x{img.grid.shape[1]}, fov {fov}, "
            f"threshold {img.threshold}{' (Otsu)' if img.otsu else ''}"
        )
        for path in (args.out, args.animate):
            if path:
                print(f"wrote {path}")
    return EXIT_OK if result.solved else EXIT_NOT_SOLVED


def _summary(
    args: argparse.Namespace,
    img: Any,
    fov: int,
    start: tuple[int, int],
    goal: tuple[int, int],
    result: Any,
    slips: int,
) -> dict[str, Any]:
    """The JSON summary of one run."""
    return {
        "status": result.status.value,
        "planner": result.planner,
        "start": list(start),
        "goal": list(goal),
        "steps": result.steps,
        "decisions": result.replans,
        "length_cells": result.length,
        "length_mm": result.length * args.cell_mm,
        "explored": result.explored,
        "slips": slips,
        "slip": args.slip,
        "seed": args.seed,
        "grid": list(img.grid.shape),
        "cell_mm": args.cell_mm,
        "cell_px": img.cell_px,
        "fov": fov,
        "threshold": img.threshold,
        "otsu": img.otsu,
        "path": [list(c) for c in result.path],
        "figure": args.out,
        "animation": args.animate,
    }
