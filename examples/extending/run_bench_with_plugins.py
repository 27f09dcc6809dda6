"""Register the example planner and prior at run time, then benchmark them on the small suite.

Usage: ``python examples/extending/run_bench_with_plugins.py OUT_DIR``.
"""

import sys

from direction_prior import GoalDirectionPrior
from greedy_planner import GreedyLocal

from imipath.evaluation.builders import load_suite
from imipath.evaluation.report import Summary
from imipath.evaluation.runner import run_bench
from imipath.planners import register
from imipath.prior import PRIORS

PLANNERS = [
    "astar_local",
    "greedy_local",  # weight 5 (the default)
    "greedy_local@weight=1",  # an option through the spec
    "imipath_astar_local@model=goal_direction",  # ImiPath_A*_Local guided by the new prior
    "imipath_astar_local@model=goal_direction_sharp",
]


def main(out: str, limit: int = 3) -> Summary:
    """Run PLANNERS on the first ``limit`` instances of ``small``; files go to ``out``."""
    register("greedy_local", GreedyLocal, description="weighted A* inside the window")
    PRIORS.register("goal_direction", GoalDirectionPrior, description="phi toward the goal cue")
    PRIORS.register("goal_direction_sharp", GoalDirectionPrior, kappa=8.0)  # an alias
    suite = load_suite("small").head(limit)
    return run_bench(suite, PLANNERS, out, reference="astar_local")


if __name__ == "__main__":
    print(main(sys.argv[1]).to_markdown(), end="")
