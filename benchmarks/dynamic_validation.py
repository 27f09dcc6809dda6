"""The dynamic planners on validation scenes drawn like the ``dynamic`` suite (never the suite).

Run from the repository root::

    python benchmarks/dynamic_validation.py --out out/val          # seed 2000, 100 scenes
    python benchmarks/dynamic_validation.py --out out/val2 --seed 2001 --n 200 \\
        --planners dynamic_imipath_astar_local,dynamic_imipath_astar_local@lookahead=0

Scene ``i`` draws from child ``i`` of ``SeedSequence(seed)`` with the suite's configuration
(:data:`~imipath.evaluation.dynamic.SUITE_CONFIG`) until the oracle solves it, as the suite does
with its held-out seed. The oracle runs too (the APL reference). Prints the summary table (SR,
collisions, waits, APL marked against the oracle) and the scenes each planner failed.
"""

from __future__ import annotations

import argparse
import os

from imipath.data.dynamic import solvable_scenes
from imipath.evaluation.dynamic import SUITE_CONFIG, suite_of_scenes
from imipath.evaluation.experiments import DYNAMIC_ORACLE
from imipath.evaluation.runner import read_instances, run_bench


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--planners", default="dynamic_imipath_astar_local")
    parser.add_argument("--seed", type=int, default=2000, help="validation seed (not the suite's)")
    parser.add_argument("--n", type=int, default=100, help="scenes")
    parser.add_argument("--out", required=True, help="output folder (resumable)")
    args = parser.parse_args()
    scenes = [scene for scene, _ in solvable_scenes(SUITE_CONFIG, args.seed, args.n)]
    suite = suite_of_scenes(f"validation_{args.seed}", scenes)
    planners = [*args.planners.split(","), DYNAMIC_ORACLE]
    summary = run_bench(suite, planners, args.out, reference=DYNAMIC_ORACLE)
    print(f"seed {args.seed}, {len(scenes)} scenes\n\n{summary.to_markdown()}")
    rows = read_instances(f"{args.out}/instances.csv")
    for spec in planners:
        failed = [
            f"{r.instance:03d}:{r.status}" for r in rows if r.planner == spec and not r.solved
        ]
        if failed:
            print(f"{spec} failed: {' '.join(failed)}")
    print(f"\nload average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
