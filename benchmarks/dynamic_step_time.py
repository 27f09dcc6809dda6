"""Planning time per executed step of the dynamic planners on the ``dynamic`` suite.

Run from the repository root::

    python benchmarks/dynamic_step_time.py                 # space-time ImiPath, the shipped model
    python benchmarks/dynamic_step_time.py --planners dynamic_imipath_astar_local@model=uniform

Times every decision (``DynamicStep.time_s``: the observation, the network call on one ONNX
Runtime thread, the search, the recovery) over the 100 scenes and prints, per planner, the decisions
timed and the mean, median, 95th and 99th percentile and maximum in milliseconds, with the load
average (the machine is shared; the numbers move with it).
"""

from __future__ import annotations

import argparse
import os

import numpy as np

from imipath.evaluation.dynamic import load_dynamic_suite
from imipath.planners import make_planner
from imipath.planners.dynamic.episode import DynamicStep
from imipath.planners.dynamic.planners import DynamicOnlinePlanner
from imipath.planners.engine.base import warm_up


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--planners", default="dynamic_imipath_astar_local")
    parser.add_argument("--limit", type=int, default=None, help="first N scenes only")
    args = parser.parse_args()
    scenes = load_dynamic_suite()[: args.limit]
    print(
        "| planner | decisions | mean | p50 | p95 | p99 | max (ms) |\n|---|---|---|---|---|---|---|"
    )
    for spec in args.planners.split(","):
        planner = make_planner(spec)
        if not isinstance(planner, DynamicOnlinePlanner):
            raise SystemExit(f"{spec} is not a dynamic planner under the view")
        warm_up(planner)
        steps: list[DynamicStep] = []
        for i, scene in enumerate(scenes):
            planner.plan_scene(scene, rng=i, record=steps)
        ms = 1e3 * np.array([step.time_s for step in steps])
        p50, p95, p99 = np.percentile(ms, [50, 95, 99])
        print(
            f"| {spec} | {len(ms)} | {ms.mean():.3f} | {p50:.3f} | {p95:.3f} | {p99:.3f} | "
            f"{ms.max():.2f} |"
        )
    print(f"\nload average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
