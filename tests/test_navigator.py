"""The step-wise navigator: the same episodes as ``plan()``, and typed errors on bad input."""

from __future__ import annotations

import numpy as np
import pytest
from oracle import solvable_instance

from imipath.errors import ConfigError, MapError, PathError, QueryError
from imipath.grid.moves import MOVES
from imipath.planners import available_planners, make_planner, planner_class, planner_options
from imipath.planners.engine.navigator import Navigator, SimulatedRobot, drive
from imipath.planners.engine.online import OnlinePlanner
from imipath.planners.engine.result import Status

MAX_STEPS = 40
"""Move budget per episode here (keeps the full ant-colony budgets short)."""


def _instance(seed: int, side: int = 16) -> tuple[np.ndarray, tuple[int, int], tuple[int, int]]:
    """A ``side x side`` map with 25% obstacles and a start/goal pair in one component."""
    return solvable_instance(np.random.default_rng(seed), (side, side), 0.25, min_cells=20)


def _online_specs() -> list[tuple[str, str | None]]:
    """Every online planner, learned ones with the shipped model and with the uniform prior."""
    out: list[tuple[str, str | None]] = []
    for name in available_planners():
        cls = planner_class(name)
        if not (isinstance(cls, type) and issubclass(cls, OnlinePlanner)):
            continue  # global planners see the whole map
        opts = planner_options(name) or {}
        learned = "model" in opts and opts.get("fusion", "f3") != "none"
        out += [(name, "default"), (name, "uniform")] if learned else [(name, None)]
    return out


@pytest.mark.parametrize(("name", "model"), _online_specs())
def test_navigator_equals_plan(name: str, model: str | None) -> None:
    planner = make_planner(name, model=model, max_steps=MAX_STEPS)
    assert isinstance(planner, OnlinePlanner)
    nav = Navigator(planner, (1, 1))
    for seed in range(2):
        grid, start, goal = _instance(seed)
        expected = planner.plan(grid, start, goal, rng=np.random.default_rng(seed))
        robot = SimulatedRobot(grid, start, fov=planner.fov)
        got = drive(nav, robot, goal, rng=np.random.default_rng(seed))
        assert got.status == expected.status
        assert got.path == expected.path
        assert got.explored == expected.explored
        assert got.replans == expected.replans
        assert got.planner == expected.planner


@pytest.mark.parametrize("name", ["astar_local@connectivity=4", "dstar_lite@connectivity=4"])
def test_navigator_keeps_the_connectivity(name: str) -> None:
    """At ``connectivity=4`` the navigator moves straight only, as ``plan()`` does."""
    planner = make_planner(name, max_steps=MAX_STEPS)
    assert isinstance(planner, OnlinePlanner)
    for seed in range(3):
        grid, start, goal = _instance(seed)
        expected = planner.plan(grid, start, goal)
        got = drive(Navigator(planner, grid.shape), SimulatedRobot(grid, start, fov=11), goal)
        assert (got.status, got.path, got.explored) == (
            expected.status,
            expected.path,
            expected.explored,
        )
        assert all(
            abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1
            for a, b in zip(got.path, got.path[1:], strict=False)
        )


def test_every_online_planner_is_covered() -> None:
    names = {n for n, _ in _online_specs()}
    assert {"astar_local", "dstar_lite", "stapnet", "imipath_astar_local", "pfaco"} <= names
    assert "astar_global" not in names


def test_spec_with_options_and_goal_reached() -> None:
    grid = np.zeros((9, 9), dtype=bool)
    nav = Navigator("astar_local@escape=none", grid.shape, fov=5)
    result = drive(nav, SimulatedRobot(grid, (0, 0), fov=5), (8, 8))
    assert result.status is Status.SOLVED
    assert result.path[-1] == (8, 8)
    assert result.planner == "astar_local@escape=none@fov=5"
    assert [s.position for s in nav.history] == list(result.path[:-1])


def test_unknown_cells_read_free_or_blocked() -> None:
    window = np.zeros((5, 5), dtype=np.int8)
    window[1, 2] = -1  # the cell north of the agent is unknown
    free = Navigator("astar_local", (9, 9), fov=5)
    free.reset((4, 4), (0, 4))
    assert free.step((4, 4), window) == 0  # N, through the unknown cell
    blocked = Navigator("astar_local", (9, 9), fov=5, unknown="blocked")
    blocked.reset((4, 4), (0, 4))
    assert blocked.step((4, 4), window) in (2, 6)  # around it (no corner cutting: E or W)


def test_bad_inputs_are_typed_errors() -> None:
    nav = Navigator("astar_local", (9, 9), fov=5)
    with pytest.raises(ConfigError, match="reset"):
        nav.step((4, 4), np.zeros((5, 5), dtype=bool))
    with pytest.raises(QueryError, match="outside"):
        nav.reset((9, 0), (0, 0))
    nav.reset((4, 4), (0, 0))
    with pytest.raises(MapError, match=r"shape \(5, 5\)"):
        nav.step((4, 4), np.zeros((7, 7), dtype=bool))
    with pytest.raises(MapError, match="values"):
        nav.step((4, 4), np.full((5, 5), 2))
    with pytest.raises(QueryError, match="position"):
        nav.step((4, 12), np.zeros((5, 5), dtype=bool))
    with pytest.raises(ConfigError, match="online"):
        Navigator("astar_global", (9, 9))
    with pytest.raises(ConfigError, match="shape"):
        Navigator("astar_local", (0, 9))
    grid = np.zeros((5, 5), dtype=bool)
    grid[1, 2] = True
    robot = SimulatedRobot(grid, (2, 2), fov=3)
    with pytest.raises(PathError, match="blocked"):
        robot.execute(0)  # N into the wall
    with pytest.raises(PathError, match="index"):
        robot.execute(8)
    with pytest.raises(ConfigError, match="slip"):
        SimulatedRobot(grid, (2, 2), fov=3, slip=1.5)


def test_episode_over_and_result_while_running() -> None:
    nav = Navigator("astar_local", (5, 5), fov=3)
    nav.reset((0, 0), (0, 1))
    with pytest.raises(ConfigError, match="running"):
        nav.result()
    window = np.ones((3, 3), dtype=bool)
    window[1, 1:] = True
    window[1, 1] = False
    window[1, 2] = False
    assert nav.step((0, 0), window) == 2  # E
    assert nav.step((0, 1), window) is None
    assert nav.status is Status.SOLVED
    with pytest.raises(ConfigError, match="over"):
        nav.step((0, 1), window)


def test_slip_is_reproducible_and_moves_only_to_free_cells() -> None:
    grid, start, goal = _instance(3, side=24)
    runs = []
    for _ in range(2):
        robot = SimulatedRobot(grid, start, fov=11, slip=0.3, rng=np.random.default_rng(7))
        res = drive(Navigator("astar_local", grid.shape), robot, goal)
        runs.append((res.path, robot.slips))
    assert runs[0] == runs[1]
    path, slips = runs[0]
    assert slips > 0
    assert all(not grid[c] for c in path)
    steps = {(b[0] - a[0], b[1] - a[1]) for a, b in zip(path, path[1:], strict=False)}
    assert steps <= set(map(tuple, MOVES.tolist()))
    no_slip = drive(Navigator("astar_local", grid.shape), SimulatedRobot(grid, start, fov=11), goal)
    assert path != no_slip.path
