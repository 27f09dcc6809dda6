"""Replanning A* on the seen map: optimal with full knowledge, complete under the view, the same
optimistic policy as D* Lite."""

from __future__ import annotations

import math

import numpy as np
import pytest
from oracle import solvable_instance

from imipath.errors import ConfigError
from imipath.grid.paths import check_path
from imipath.planners import Status, make_planner
from imipath.planners.astar import AStarGlobal
from imipath.planners.astar_replan import AStarReplan


@pytest.mark.parametrize("seed", range(6))
def test_full_view_walks_the_optimum(seed: int) -> None:
    grid, start, goal = solvable_instance(np.random.default_rng(seed), (20, 20), 0.3, min_cells=10)
    result = AStarReplan(fov=41).plan(grid, start, goal)
    assert result.status is Status.SOLVED
    check_path(grid, result.path, start, goal)
    assert result.length == pytest.approx(AStarGlobal().plan(grid, start, goal).length)
    assert result.explored > 0


@pytest.mark.parametrize("seed", range(8))
def test_partial_view_reaches_the_goal(seed: int) -> None:
    grid, start, goal = solvable_instance(np.random.default_rng(seed), (30, 30), 0.3, min_cells=20)
    result = AStarReplan().plan(grid, start, goal)
    assert result.status is Status.SOLVED
    check_path(grid, result.path, start, goal)
    assert result.length >= AStarGlobal().plan(grid, start, goal).length - 1e-9


def test_walled_off_goal_is_no_path() -> None:
    grid = np.zeros((12, 20), dtype=bool)
    grid[4:9, 13:18] = True
    grid[5:8, 14:17] = False
    result = AStarReplan().plan(grid, (0, 0), (6, 15))
    assert result.status is Status.NO_PATH
    check_path(grid, result.path, (0, 0))


def test_the_optimistic_policy_matches_dstar_lite_on_average() -> None:
    """D* Lite and replanning A* follow shortest paths on the same belief; they differ only in
    ties, so their mean lengths agree closely."""
    rng = np.random.default_rng(7)
    ours, dstar = [], []
    for _ in range(30):
        grid, start, goal = solvable_instance(rng, (30, 30), 0.3, min_cells=20)
        ours.append(AStarReplan().plan(grid, start, goal).length)
        dstar.append(make_planner("dstar_lite").plan(grid, start, goal).length)
    assert not any(math.isinf(x) for x in ours + dstar)
    assert np.mean(ours) == pytest.approx(np.mean(dstar), rel=0.03)


def test_memory_must_be_seen() -> None:
    with pytest.raises(ConfigError, match="memory='seen'"):
        AStarReplan(memory="none")
    assert make_planner("astar_replan", fov=7) == AStarReplan(fov=7)
