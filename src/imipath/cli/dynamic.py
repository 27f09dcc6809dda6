"""Dynamic scenes on the command line: ``plan --scene``, ``bench --suite dynamic`` and
``reproduce --tables dynamic`` (called by those subcommands; nothing heavy at import)."""

from __future__ import annotations

import argparse
import json
import sys

from imipath.cli.options import frame_progress, planner_options


def _dynamic_options(args: argparse.Namespace) -> dict[str, object]:
    """The command line's planner options that dynamic planners take (the scene sets the
    corner rule)."""
    opts = planner_options(args)
    del opts["corner_cutting"]
    return opts


def run_scene_plan(args: argparse.Namespace) -> int:
    """``imipath plan --scene F``: one episode in a scene file (exit 0 solved, 3 not, 2 bad)."""
    from imipath.cli.exit_codes import EXIT_NOT_SOLVED, EXIT_OK
    from imipath.grid.scene import read_scene
    from imipath.planners import make_planner
    from imipath.planners.base import warm_up
    from imipath.planners.dynamic.planners import scene_planner_spec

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
            f"collisions {info.get('collisions', 0)}  expansions {result.expansions}  "
            f"time {result.time_s * 1e3:.3f} ms"
        )
        if args.animate:
            print(f"wrote {args.animate}")
    return EXIT_OK if result.solved else EXIT_NOT_SOLVED


def run_bench_dynamic(args: argparse.Namespace) -> int:
    """``imipath bench --suite dynamic``: the planners on the stored dynamic suite."""
    from imipath.cli.exit_codes import EXIT_OK
    from imipath.evaluation.dynamic import (
        load_dynamic_suite,
        run_dynamic,
        summarize_dynamic,
        summary_markdown,
        write_rows,
    )

    planners = [p.strip() for p in args.planners.split(",") if p.strip()]
    scenes = load_dynamic_suite()[: args.limit]
    rows = run_dynamic(scenes, planners, args.out, restart=args.restart)
    summary = summarize_dynamic(rows, reference=args.reference or "dynamic_oracle")
    write_rows(args.out, "summary", summary)
    print(summary_markdown(summary), end="")
    return EXIT_OK


def run_reproduce_dynamic(args: argparse.Namespace) -> int:
    """``imipath reproduce --tables dynamic``: Table 4 next to the paper's, and the suite."""
    from imipath.cli.exit_codes import EXIT_OK
    from imipath.evaluation.dynamic import reproduce_dynamic

    def announce(row: dict[str, object]) -> None:
        if not args.no_progress:
            print(f"{row['planner']} on {row['scene']}: {row['status']}", file=sys.stderr)

    page = reproduce_dynamic(args.out, limit=10 if args.quick else None, on_row=announce)
    print(f"wrote {page}")
    return EXIT_OK
