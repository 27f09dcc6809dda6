"""A*_Local under the W x W view."""

from __future__ import annotations

import numpy as np
import pytest
from oracle import ascii_map, solvable_instance

from imipath.errors import ConfigError
from imipath.grid.paths import check_path
from imipath.planners import make_planner
from imipath.planners.astar_local import AStarLocal
from imipath.planners.engine.result import Status


def test_registered_and_configurable() -> None:
    planner = make_planner("astar_local", fov=5, memory="seen", max_steps=10)
    assert isinstance(planner, AStarLocal)
    assert planner.name == "astar_local@fov=5@memory=seen@max_steps=10"
    assert (planner.fov, planner.memory, planner.max_steps) == (5, "seen", 10)
    with pytest.raises(ConfigError, match="fov"):
        make_planner("astar_local", fov=6)
    with pytest.raises(ConfigError, match="memory"):
        make_planner("astar_local", memory="everything")
    with pytest.raises(ConfigError):
        make_planner("astar_local", max_steps=-2)


def test_straight_line_on_an_empty_map() -> None:
    grid = np.zeros((30, 30), dtype=bool)
    res = make_planner("astar_local").plan(grid, (15, 0), (15, 29))
    assert res.status is Status.SOLVED
    assert res.steps == 29 and res.length == pytest.approx(29.0)
    assert res.replans == 29 and res.explored > 0
    assert res.info["fov"] == 11 and res.info["options"]["memory"] == "none"


def test_goes_around_a_wall_whose_end_it_sees() -> None:
    grid = np.zeros((25, 25), dtype=bool)
    grid[9:16, 12] = True
    res = AStarLocal().plan(grid, (12, 2), (12, 22))
    assert res.status is Status.SOLVED
    check_path(grid, res.path, (12, 2), (12, 22))
    assert res.length > 20.0


def test_a_wall_wider_than_the_view_stalls_the_paper_rule_but_not_the_escapes() -> None:
    grid = np.zeros((25, 25), dtype=bool)
    grid[3:22, 12] = True
    res = AStarLocal(escape="none").plan(grid, (12, 2), (12, 22))
    # the agent is the reachable window cell closest to P'_g: g_local is its own cell
    assert res.status is Status.STALLED and res.path[-1] == (12, 11)
    for escape in ("unvisited", "seen"):
        esc = AStarLocal(escape=escape).plan(grid, (12, 2), (12, 22))
        assert esc.status is Status.SOLVED
        check_path(grid, esc.path, (12, 2), (12, 22))
    assert AStarLocal().escape == "seen"  # the default
    with pytest.raises(ConfigError, match="escape"):
        AStarLocal(escape="random")


def test_enclosed_start_is_no_path() -> None:
    grid = ascii_map(
        """
        .........
        .###.....
        .#.#.....
        .###.....
        .........
        """
    )
    res = AStarLocal(fov=3).plan(grid, (2, 2), (4, 8))
    assert res.status is Status.NO_PATH and res.path == ((2, 2),)


def test_tiny_budget_is_max_steps() -> None:
    grid = np.zeros((20, 20), dtype=bool)
    res = AStarLocal(max_steps=3).plan(grid, (0, 0), (19, 19))
    assert res.status is Status.MAX_STEPS and res.steps == 3


def test_with_w_at_least_the_map_size_astar_local_reaches_the_goal() -> None:
    rng = np.random.default_rng(7)
    for _ in range(25):
        shape = (int(rng.integers(5, 20)), int(rng.integers(5, 20)))
        grid, start, goal = solvable_instance(rng, shape, density=float(rng.uniform(0.0, 0.4)))
        planner = AStarLocal(fov=2 * max(shape) + 1)
        res = planner.plan(grid, start, goal)
        assert res.status is Status.SOLVED, (shape, start, goal)
        check_path(grid, res.path, start, goal)


def test_every_executed_path_is_legal_and_runs_are_deterministic() -> None:
    rng = np.random.default_rng(11)
    statuses = set()
    for _ in range(15):
        grid, start, goal = solvable_instance(rng, (30, 30), density=0.25)
        for cut in (False, True):
            planner = AStarLocal(corner_cutting=cut)
            res = planner.plan(grid, start, goal)
            check_path(grid, res.path, start, None, corner_cutting=cut)
            if res.solved:
                assert res.path[-1] == goal
            statuses.add(res.status)
            again = planner.plan(grid, start, goal)
            assert again.path == res.path and again.explored == res.explored
    assert Status.SOLVED in statuses
    assert Status.COLLISION not in statuses


def test_memory_mode_does_not_change_its_moves() -> None:
    rng = np.random.default_rng(5)
    grid, start, goal = solvable_instance(rng, (30, 30), density=0.2)
    a = AStarLocal(memory="none").plan(grid, start, goal)
    b = AStarLocal(memory="seen").plan(grid, start, goal)
    assert a.path == b.path and a.explored == b.explored
