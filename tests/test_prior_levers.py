"""The levers of the prior inside A*_Local: the prior in the recovery's search, the window-exit
local goal, and the oracle-prior bound of benchmarks/oracle_prior.py."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from oracle import solvable_instance

from imipath.grid.paths import check_path
from imipath.planners import make_planner
from imipath.planners.engine.recovery import SeenRecovery, astar_belief
from imipath.planners.engine.result import Status
from imipath.planners.imipath_astar import ImiPathAStarLocal, ImiPathAStarLocalPlanner

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from oracle_prior import oracle_plan  # noqa: E402
from recovery_validation import generated  # noqa: E402


def test_the_default_keeps_the_prior_free_recovery_and_the_paper_local_goal() -> None:
    ours = make_planner("imipath_astar_local", model="uniform")
    assert isinstance(ours, ImiPathAStarLocal)
    assert ours.recovery_prior is False and ours.local_goal == "paper"
    local = ours.make_local()
    base = make_planner("astar_local").make_local()
    assert isinstance(local, ImiPathAStarLocalPlanner)
    assert isinstance(local.recovery, SeenRecovery) and isinstance(base.recovery, SeenRecovery)  # type: ignore[attr-defined]
    assert local.recovery.search is astar_belief and base.recovery.search is astar_belief  # type: ignore[attr-defined]
    plugged = make_planner("imipath_astar_local@recovery_prior=true", model="uniform").make_local()
    assert plugged.recovery.search is not astar_belief  # type: ignore[attr-defined]


@pytest.mark.parametrize("seed", range(2))
def test_prior_in_the_recovery_with_a_uniform_prior_is_astar_local(seed: int) -> None:
    """Uniform phi, rho = 1: the prior-guided recovery search orders nodes as the compiled A*."""
    rng = np.random.default_rng(100 + seed)
    base = make_planner("astar_local")
    ours = make_planner("imipath_astar_local@rho=1@recovery_prior=true", model="uniform")
    recovered = 0
    for _ in range(25):
        grid, start, goal = solvable_instance(rng, (int(rng.integers(15, 30)),) * 2, 0.3)
        rb, ro = base.plan(grid, start, goal), ours.plan(grid, start, goal)
        assert ro.path == rb.path and ro.explored == rb.explored and ro.status == rb.status
        recovered += rb.steps > 0 and len(set(rb.path)) < len(rb.path)
    assert recovered > 0  # some episodes revisit cells, i.e. the recovery ran


def test_the_exit_local_goal_reaches_the_goal() -> None:
    """The window-exit target with the paper's g_local as fallback keeps 100% SR."""
    planner = make_planner("imipath_astar_local@rho=1@local_goal=exit", model="uniform")
    rng = np.random.default_rng(7)
    for _ in range(30):
        grid, start, goal = solvable_instance(rng, (int(rng.integers(12, 32)),) * 2, 0.35)
        res = planner.plan(grid, start, goal)
        assert res.status == Status.SOLVED
        check_path(grid, res.path, start, goal)


def test_the_oracle_prior_beats_the_baseline_on_validation_maps() -> None:
    """The bound is real: with phi from the true cost-to-go and the exit local goal the same
    search is shorter and explores less than A*_Local on fixed validation maps (never a suite)."""
    instances = list(generated(30, 30))
    base = make_planner("astar_local")
    spec = make_planner("imipath_astar_local@local_goal=exit", model="uniform")
    assert isinstance(spec, ImiPathAStarLocal)
    b = [base.plan(g, s, t) for g, s, t in instances]
    o = [oracle_plan(spec, g, s, t) for g, s, t in instances]
    assert all(r.status == Status.SOLVED for r in b + o)
    assert sum(r.length for r in o) < 0.97 * sum(r.length for r in b)
    assert sum(r.explored for r in o) < sum(r.explored for r in b)


def test_with_the_oracle_the_accumulated_exit_rule_walks_optimal_paths() -> None:
    """Under accumulate + exit + prior in the recovery an exact prior gives A*_Global's lengths:
    the rule leaves nothing on the table, the prior's quality is the limit."""
    instances = list(generated(30, 20))
    spec = make_planner(
        "imipath_astar_local@accumulate=true@local_goal=exit@recovery_prior=true", model="uniform"
    )
    assert isinstance(spec, ImiPathAStarLocal)
    ours = [oracle_plan(spec, g, s, t) for g, s, t in instances]
    best = [make_planner("astar_global").plan(g, s, t) for g, s, t in instances]
    assert all(r.status == Status.SOLVED for r in ours)
    assert sum(r.length for r in ours) <= 1.01 * sum(r.length for r in best)
    literal = make_planner("imipath_astar_local", model="uniform")
    assert isinstance(literal, ImiPathAStarLocal)
    paper = [oracle_plan(literal, g, s, t) for g, s, t in instances]
    assert sum(r.length for r in paper) > 1.03 * sum(r.length for r in best)  # the paper's f'


def test_accumulate_with_a_uniform_prior_still_reaches_the_goal() -> None:
    planner = make_planner("imipath_astar_local@accumulate=true@local_goal=exit", model="uniform")
    rng = np.random.default_rng(11)
    for _ in range(20):
        grid, start, goal = solvable_instance(rng, (int(rng.integers(12, 30)),) * 2, 0.3)
        res = planner.plan(grid, start, goal)
        assert res.status == Status.SOLVED
        check_path(grid, res.path, start, goal)
