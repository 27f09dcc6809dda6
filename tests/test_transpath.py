"""The TransPath baselines: CF/PPM targets against a scipy oracle, the search bounds, the status."""

from __future__ import annotations

import math

import numpy as np
import pytest
from oracle import oracle_distances, solvable_instance

from imipath.errors import ConfigError
from imipath.grid.paths import check_path
from imipath.planners import make_planner
from imipath.planners.engine.online import OnlinePlanner
from imipath.planners.engine.registry import planner_class
from imipath.planners.transpath import guided_search
from imipath.prior.guidance import PPM_CUTOFF, OracleGuidance, cf_target, octile_field, ppm_target
from imipath.search.astar import astar

SEEDS = range(40)


def _instance(seed: int, side: int = 9) -> tuple[np.ndarray, tuple[int, int], tuple[int, int]]:
    rng = np.random.default_rng(seed)
    return solvable_instance(rng, (side, side), float(rng.uniform(0.1, 0.4)))


@pytest.mark.parametrize("seed", SEEDS)
def test_cf_is_octile_over_the_exact_cost_to_go(seed: int) -> None:
    grid, _, goal = _instance(seed)
    hstar = oracle_distances(grid, goal, corner_cutting=False)
    cf = cf_target(grid, goal)
    assert cf.dtype == np.float32 and cf.shape == grid.shape
    for r, c in np.argwhere(np.isfinite(hstar) & (hstar > 0)):
        dr, dc = abs(r - goal[0]), abs(c - goal[1])
        octile = max(dr, dc) + (math.sqrt(2) - 1) * min(dr, dc)
        assert cf[r, c] == pytest.approx(octile / hstar[r, c], rel=1e-6)
    assert cf[goal] == 1.0 and (cf[~np.isfinite(hstar)] == 1.0).all()
    assert (cf > 0).all() and (cf <= 1.0 + 1e-6).all()


@pytest.mark.parametrize("seed", SEEDS)
def test_ppm_is_the_optimum_over_the_best_path_through_each_cell(seed: int) -> None:
    grid, start, goal = _instance(seed)
    from_start = oracle_distances(grid, start, corner_cutting=False)
    to_goal = oracle_distances(grid, goal, corner_cutting=False)
    best = from_start[goal]
    ppm = ppm_target(grid, start, goal)
    for r in range(grid.shape[0]):
        for c in range(grid.shape[1]):
            through = from_start[r, c] + to_goal[r, c]  # brute force: every cell as a waypoint
            want = best / through if np.isfinite(through) and through > 0 else 0.0
            want = 1.0 if through <= best + 1e-9 else (want if want >= PPM_CUTOFF else 0.0)
            assert ppm[r, c] == pytest.approx(want, abs=1e-6), (r, c)
    path = astar(grid, start, goal).path  # an optimal path lies wholly on PPM = 1
    assert all(ppm[cell] == 1.0 for cell in path)


def test_ppm_of_a_trivial_query_marks_the_goal_only() -> None:
    grid = np.zeros((4, 4), dtype=bool)
    ppm = ppm_target(grid, (1, 1), (1, 1))
    assert ppm[1, 1] == 1.0 and ppm.sum() == 1.0


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("w", [1.0, 1.2, 2.0])
def test_focal_search_stays_within_w_of_the_optimum_for_any_priority(seed: int, w: float) -> None:
    grid, start, goal = _instance(seed, 14)
    best = astar(grid, start, goal).length
    noise = np.random.default_rng(seed).random(grid.shape)  # an adversarial PPM: random
    for priority in (noise, ppm_target(grid, start, goal)):
        path, length, _ = guided_search(
            grid, start, goal, octile_field(grid.shape, goal), priority=priority, focal_w=w
        )
        assert path is not None
        check_path(grid, path, start, goal)
        assert length <= w * best + 1e-9


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("w", [1.0, 1.5, 3.0])
def test_planners_with_the_exact_maps_keep_their_bounds(seed: int, w: float) -> None:
    grid, start, goal = _instance(seed, 14)
    reference = astar(grid, start, goal)
    for name in ("wastar_cf", "fs_ppm"):
        res = make_planner(name, w=w, model="oracle").plan(grid, start, goal)
        assert res.solved
        check_path(grid, res.path, start, goal)
        assert res.length <= w * reference.length + 1e-9
    # the exact CF makes h_octile / cf = h* (up to float32 rounding): WA* at w = 1 is optimal
    # and expands no more than A* with the octile heuristic
    res = make_planner("wastar_cf", model="oracle").plan(grid, start, goal)
    assert res.length == pytest.approx(reference.length)
    assert len(res.path) - 1 <= res.explored <= reference.explored


def test_no_path_and_bad_options() -> None:
    grid = np.zeros((5, 5), dtype=bool)
    grid[2, :] = True
    for name in ("wastar_cf", "fs_ppm"):
        res = make_planner(name, model="oracle").plan(grid, (0, 0), (4, 4))
        assert not res.solved and res.path == ((0, 0),)
        with pytest.raises(ConfigError, match="w must be"):
            make_planner(name, w=0.5)
    with pytest.raises(ConfigError, match="needs a PPM model"):
        make_planner("fs_ppm", model=OracleGuidance("cf")).plan(grid, (0, 0), (1, 1))


def test_they_are_global_planners_that_read_the_whole_map() -> None:
    """Not no-peeking planners (spec §3): a wall far from the start changes their path."""
    grid = np.zeros((20, 20), dtype=bool)
    walled = grid.copy()
    walled[10, 1:] = True  # blocks the direct route, seen from nowhere near the start
    for name in ("wastar_cf", "fs_ppm"):
        cls = planner_class(name)
        assert getattr(cls, "full_map", False) and not issubclass(cls, OnlinePlanner)
        planner = make_planner(name, model="oracle")
        a = planner.plan(grid, (0, 10), (19, 10))
        b = planner.plan(walled, (0, 10), (19, 10))
        assert a.length < b.length and (10, 0) in b.path
