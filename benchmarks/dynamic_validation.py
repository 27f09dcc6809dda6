"""The dynamic planners on validation scenes drawn like the ``dynamic`` suite (never the suite).

Run from the repository root::

    python benchmarks/dynamic_validation.py                       # seed 2000, 100 scenes
    python benchmarks/dynamic_validation.py --seed 2001 --n 200 \\
        --planners dynamic_imipath_astar_local,dynamic_imipath_astar_local@lookahead=0

Scene ``i`` draws from child ``i`` of ``SeedSequence(seed)`` with the suite's configuration
(:data:`~imipath.evaluation.dynamic.SUITE_CONFIG`) until the oracle solves it, as the suite does
with its held-out seed. The oracle runs too (the APL reference). Prints the summary table (SR,
collisions, APL paired with the oracle, time per step) and the scenes each planner failed.
"""

from __future__ import annotations

import argparse
import os

from imipath.data.dynamic import solvable_scenes
from imipath.evaluation.dynamic import (
    ORACLE,
    SUITE_CONFIG,
    run_dynamic,
    summarize_dynamic,
    summary_markdown,
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--planners", default="dynamic_imipath_astar_local")
    parser.add_argument("--seed", type=int, default=2000, help="validation seed (not the suite's)")
    parser.add_argument("--n", type=int, default=100, help="scenes")
    parser.add_argument("--out", default=None, help="folder for instances.jsonl (resumable)")
    args = parser.parse_args()
    scenes = [scene for scene, _ in solvable_scenes(SUITE_CONFIG, args.seed, args.n)]
    planners = [*args.planners.split(","), ORACLE]
    rows = run_dynamic(scenes, planners, args.out)
    print(summary_markdown(summarize_dynamic(rows), f"seed {args.seed}, {len(scenes)} scenes"))
    for spec in planners:
        failed = [
            f"{r['index']:03d}:{r['status']}"
            for r in rows
            if r["planner"] == spec and not r["solved"]
        ]
        if failed:
            print(f"{spec} failed: {' '.join(failed)}")
    print(f"\nload average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
