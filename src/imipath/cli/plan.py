"""plan one query on a map

Plan from --start to --goal on --map. Exit 0 when solved, 3 when not, 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from imipath.cli.options import (
    PATH,
    add_map_options,
    add_planner_options,
    add_progress_option,
    frame_progress,
    load_map_arg,
    parse_cell,
    planner_options,
    step_progress,
)
from imipath.grid.core import validate_query
from imipath.planners import make_planner, options_help
from imipath.planners.engine.base import warm_up
from imipath.planners.engine.registry import planner_listing


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``imipath plan``; its help and description are the module docstring."""
    add_map_options(p, required=False)
    p.add_argument("--start", type=parse_cell, metavar="R,C", help="start cell (row,col)")
    p.add_argument("--goal", type=parse_cell, metavar="R,C", help="goal cell (row,col)")
    add_planner_options(p, default="astar_global")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.add_argument(
        "--plot",
        type=PATH,
        metavar="OUT.png",
        help="draw the map and the path (.png, .pdf, .svg or .jpg, by the suffix)",
    )
    p.add_argument(
        "--animate",
        type=PATH,
        metavar="RUN.gif",
        help="animate an online planner's episode (.gif; .mp4 when ffmpeg is installed)",
    )
    add_progress_option(p, " of --animate and of an episode on a map of 128x128 cells or more")
    p.add_argument(
        "--list-planners",
        action="store_true",
        help="list the planners, grouped, with one line each, and exit",
    )
    p.add_argument(
        "--list-options",
        action="store_true",
        help="list the options of --planner (type, default, range, help) and exit; set them "
        "in the spec, NAME@key=value",
    )
    p.add_argument("--scene", metavar="F.json", help="plan in a dynamic scene file instead")


def _planner_list() -> str:
    """The planners by group, one line each, then how to see one planner's options."""
    groups = planner_listing()
    width = max(len(name) for _, rows in groups for name, _ in rows)
    lines: list[str] = []
    for heading, rows in groups:
        lines += ["", f"{heading}:"] if lines else [f"{heading}:"]
        lines += [f"  {name:<{width}}  {text}".rstrip() for name, text in rows]
    lines += ["", "Options of one planner: imipath plan --planner NAME --list-options"]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Run ``imipath plan`` on the parsed ``args``; return the exit code."""
    from imipath.cli.exit_codes import (
        EXIT_BAD_INPUT,
        EXIT_NOT_SOLVED,
        EXIT_OK,
        describe_os_error,
    )
    from imipath.errors import QueryError
    from imipath.extras import require_extra

    if args.list_planners:
        print(_planner_list())
        return EXIT_OK
    if args.list_options:
        print(options_help(args.planner))
        return EXIT_OK
    if args.scene:
        return _run_scene(args)
    if args.map is None or args.start is None or args.goal is None:
        raise QueryError("plan needs --map PATH, --start R,C and --goal R,C")
    if args.plot:
        require_extra("viz")  # before planning, not after
        from imipath.viz.plot import figure_format

        figure_format(args.plot)
    grid = load_map_arg(args)
    start, goal = validate_query(grid, args.start, args.goal)
    planner = make_planner(args.planner, **planner_options(args))
    warm_up(planner)
    if args.animate:
        from imipath.viz.animate import animate_plan

        rng = np.random.default_rng(args.seed)
        result = animate_plan(
            planner, grid, start, goal, args.animate, rng=rng, progress=frame_progress(args)
        )
    else:
        with step_progress(args, grid, goal):
            result = planner.plan(grid, start, goal, rng=np.random.default_rng(args.seed))
    if args.json:
        print(json.dumps(result.to_dict()))
    else:
        print(
            f"{result.planner}: {result.status.value}  length {result.length:.4f}  "
            f"steps {result.steps}  explored {result.explored}  "
            f"replans {result.replans}  time {result.time_s * 1e3:.3f} ms"
        )
    if args.plot:
        from imipath.viz.plot import plot_results

        try:
            plot_results(grid, start, goal, [result], args.plot, fov=getattr(planner, "fov", None))
        except OSError as exc:  # the result above stands; the plot alone failed
            sys.stdout.flush()
            print(
                f"imipath: error: the plot failed: {describe_os_error(exc, args.plot)}",
                file=sys.stderr,
            )
            return EXIT_BAD_INPUT
    if not args.json:
        for path in (args.plot, args.animate):
            if path:
                print(f"wrote {path}")
    return EXIT_OK if result.solved else EXIT_NOT_SOLVED


def _dynamic_options(args: argparse.Namespace) -> dict[str, object]:
    """The command line's planner options that dynamic planners take (the scene sets the
    corner rule)."""
    opts = planner_options(args)
    del opts["corner_cutting"], opts["connectivity"]
    return opts


def _run_scene(args: argparse.Namespace) -> int:
    """``imipath plan --scene F``: one episode in a scene file (exit 0 solved, 3 not, 2 bad)."""
    from imipath.cli.exit_codes import EXIT_NOT_SOLVED, EXIT_OK
    from imipath.grid.scene import read_scene
    from imipath.planners import make_planner
    from imipath.planners.dynamic.planners import scene_planner_spec
    from imipath.planners.engine.base import warm_up

    scene = read_scene(args.scene)
    planner = make_planner(scene_planner_spec(args.planner), **_dynamic_options(args))
    warm_up(planner)
    if args.animate:
        from imipath.viz.dynamic import animate_scene

        result = animate_scene(
            planner, scene, args.animate, rng=args.seed, progress=frame_progress(args)
        )
    else:
        result = planner.plan_scene(scene, rng=args.seed)  # type: ignore[attr-defined]
    if args.json:
        print(json.dumps(result.to_dict()))
    else:
        info = result.info
        print(
            f"{result.planner}: {result.status.value}  length {result.length:.4f}  "
            f"steps {result.steps}  waits {info.get('waits', 0)}  "
            f"collisions {info.get('collisions', 0)}  explored {result.explored}  "
            f"time {result.time_s * 1e3:.3f} ms"
        )
        if args.animate:
            print(f"wrote {args.animate}")
    return EXIT_OK if result.solved else EXIT_NOT_SOLVED
