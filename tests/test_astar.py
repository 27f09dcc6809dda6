"""A* (the compiled core, the ``astar`` wrapper and A*_Global) against an independent Dijkstra.

The oracle (``tests/oracle.py``) builds its graph from its own move list and corner rule, not from
``imipath.grid``, and solves it with ``scipy.sparse.csgraph.dijkstra``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from oracle import oracle_distances, queries

from imipath.errors import ConfigError, MapError, QueryError
from imipath.grid.core import Cell
from imipath.grid.paths import check_path, path_length
from imipath.planners import Status, make_planner
from imipath.planners.astar import AStarGlobal
from imipath.search.astar import SearchResult, astar

_SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@_SETTINGS
@given(query=queries(), corner_cutting=st.booleans())
def test_octile_astar_is_optimal(
    query: tuple[np.ndarray, Cell, Cell], corner_cutting: bool
) -> None:
    grid, start, goal = query
    best = oracle_distances(grid, start, corner_cutting=corner_cutting)[goal]
    result = astar(grid, start, goal, corner_cutting=corner_cutting)
    assert result.found == math.isfinite(best)
    if result.found:
        assert result.length == pytest.approx(best, abs=1e-9)
        check_path(grid, result.path, start, goal, corner_cutting=corner_cutting)
        assert result.length == path_length(result.path)
        # Every cell of the path but the goal had to be expanded.
        assert result.explored >= len(result.path) - 1
    else:
        assert result.path == ()
        assert result.length == math.inf
    assert result == astar(grid, start, goal, corner_cutting=corner_cutting)


@_SETTINGS
@given(
    query=queries(),
    corner_cutting=st.booleans(),
    heuristic=st.sampled_from(["manhattan", "zero"]),
    weight=st.sampled_from([0.5, 1.0, 2.0, 5.0]),
)
def test_other_heuristics_find_valid_paths(
    query: tuple[np.ndarray, Cell, Cell], corner_cutting: bool, heuristic: str, weight: float
) -> None:
    grid, start, goal = query
    best = oracle_distances(grid, start, corner_cutting=corner_cutting)[goal]
    result = astar(
        grid, start, goal, heuristic=heuristic, weight=weight, corner_cutting=corner_cutting
    )
    assert result.found == math.isfinite(best)
    if result.found:
        check_path(grid, result.path, start, goal, corner_cutting=corner_cutting)
        assert result.length >= best - 1e-9
        assert result.length == pytest.approx(path_length(result.path), abs=1e-9)
        if heuristic == "zero":
            assert result.length == pytest.approx(best, abs=1e-9)


@_SETTINGS
@given(query=queries(), corner_cutting=st.booleans())
def test_astar_global_plan_matches_oracle(
    query: tuple[np.ndarray, Cell, Cell], corner_cutting: bool
) -> None:
    grid, start, goal = query
    best = oracle_distances(grid, start, corner_cutting=corner_cutting)[goal]
    planner = AStarGlobal(corner_cutting=corner_cutting)
    result = planner.plan(grid, start, goal)
    assert result.planner == "astar_global"
    assert result.replans == 0
    assert result.time_s > 0.0
    assert result.steps == len(result.path) - 1
    if math.isfinite(best):
        assert result.status is Status.SOLVED
        assert result.length == pytest.approx(best, abs=1e-9)
        check_path(grid, result.path, start, goal, corner_cutting=corner_cutting)
    else:
        assert result.status is Status.NO_PATH
        assert result.path == (start,)
        assert result.length == 0.0
    again = planner.plan(grid, start, goal, rng=np.random.default_rng(0))
    assert (again.status, again.path, again.length, again.explored) == (
        result.status,
        result.path,
        result.length,
        result.explored,
    )


CORRIDOR = """
#########
#.......#
#######.#
#.......#
#########
"""


def _parse(text: str) -> np.ndarray:
    return np.array([[ch == "#" for ch in line] for line in text.split()], dtype=bool)


def test_hand_made_corridor() -> None:
    grid = _parse(CORRIDOR)
    start, goal = (1, 1), (3, 1)
    result = astar(grid, start, goal)
    expected = [(1, c) for c in range(1, 8)] + [(2, 7)] + [(3, c) for c in range(7, 0, -1)]
    assert result.path == tuple(expected)
    assert result.length == 14.0
    # A corridor leaves no choice: every cell of it but the goal is expanded once.
    assert result.explored == 14
    # Cutting the two corners at the bend saves 2 * (2 - sqrt 2).
    cut = astar(grid, start, goal, corner_cutting=True)
    assert cut.length == pytest.approx(10 + 2 * math.sqrt(2.0))
    assert (2, 7) in cut.path and (1, 7) not in cut.path and (3, 7) not in cut.path


def test_straight_line_expands_only_the_path() -> None:
    grid = np.zeros((3, 5), dtype=bool)
    result = astar(grid, (1, 0), (1, 4))
    assert result.path == ((1, 0), (1, 1), (1, 2), (1, 3), (1, 4))
    assert result.explored == 4


def test_start_equals_goal_and_unreachable_goal() -> None:
    grid = _parse(CORRIDOR)
    same = astar(grid, (1, 3), (1, 3))
    assert same == SearchResult(found=True, path=((1, 3),), length=0.0, explored=0)
    walled = grid.copy()
    walled[2, 7] = True
    none = astar(walled, (1, 1), (3, 1))
    assert not none.found and none.path == () and none.length == math.inf
    assert none.explored == 7  # the seven free cells of the top corridor
    plan = AStarGlobal().plan(walled, (1, 1), (3, 1))
    assert plan.status is Status.NO_PATH and plan.steps == 0 and plan.explored == 7


def test_inputs_are_normalised() -> None:
    ints = _parse(CORRIDOR).astype(np.int64)
    result = astar(ints, (np.int64(1), np.int64(1)), [3, 1])  # type: ignore[arg-type]
    assert result.found and result.length == 14.0
    assert all(type(v) is int for cell in result.path for v in cell)
    transposed = np.asfortranarray(_parse(CORRIDOR))
    assert astar(transposed, (1, 1), (3, 1)).length == 14.0


@pytest.mark.parametrize(
    ("kwargs", "error"),
    [
        ({"start": (0, 0)}, QueryError),
        ({"start": (9, 1)}, QueryError),
        ({"goal": (1, -1)}, QueryError),
        ({"goal": (1.5, 1)}, QueryError),
        ({"heuristic": "euclid"}, ConfigError),
        ({"weight": -1.0}, ConfigError),
        ({"weight": math.nan}, ConfigError),
        ({"grid": np.zeros((2, 2, 2), dtype=bool)}, MapError),
        ({"grid": np.full((3, 3), 2)}, MapError),
    ],
)
def test_bad_input_raises_typed_errors(kwargs: dict[str, object], error: type) -> None:
    args: dict[str, object] = {"grid": _parse(CORRIDOR), "start": (1, 1), "goal": (3, 1)}
    args.update(kwargs)
    with pytest.raises(error):
        astar(**args)  # type: ignore[arg-type]


def test_planner_is_a_frozen_registered_config() -> None:
    planner = make_planner("astar_global", corner_cutting=True)
    assert isinstance(planner, AStarGlobal)
    assert planner.corner_cutting is True
    assert planner.name == "astar_global@corner_cutting=true"
    with pytest.raises(dataclasses.FrozenInstanceError):
        planner.corner_cutting = False  # type: ignore[misc]
    with pytest.raises(ConfigError):
        AStarGlobal(corner_cutting="yes")  # type: ignore[arg-type]
    with pytest.raises(QueryError):
        planner.plan(_parse(CORRIDOR), (0, 0), (1, 1))
