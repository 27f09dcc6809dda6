"""The Dijkstra cost-to-go field and the optimal moves against an independent scipy oracle."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from oracle import OFFSETS, oracle_distances, queries

from imipath.errors import MapError, QueryError
from imipath.grid.core import Cell
from imipath.search.dijkstra import GrowingDistance, distance_field, optimal_moves

_SETTINGS = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@_SETTINGS
@given(query=queries(), corner_cutting=st.booleans())
def test_field_matches_scipy(query: tuple[np.ndarray, Cell, Cell], corner_cutting: bool) -> None:
    grid, _, goal = query
    field = distance_field(grid, goal, corner_cutting=corner_cutting)
    expected = oracle_distances(grid, goal, corner_cutting=corner_cutting)
    assert field.shape == grid.shape and field.dtype == np.float64
    assert np.array_equal(np.isinf(field), np.isinf(expected))
    finite = np.isfinite(expected)
    np.testing.assert_allclose(field[finite], expected[finite], rtol=0, atol=1e-9)
    assert field[goal] == 0.0
    assert np.isinf(field[grid]).all()


@_SETTINGS
@given(query=queries(), corner_cutting=st.booleans())
def test_optimal_moves_descend_the_field(
    query: tuple[np.ndarray, Cell, Cell], corner_cutting: bool
) -> None:
    grid, start, goal = query
    field = distance_field(grid, goal, corner_cutting=corner_cutting)
    for r, c in np.argwhere(~grid):
        cell = (int(r), int(c))
        mask = optimal_moves(grid, field, cell, corner_cutting=corner_cutting)
        assert mask.shape == (8,) and mask.dtype == np.bool_
        if cell == goal or not math.isfinite(field[cell]):
            assert not mask.any()
            continue
        assert mask.any()
        for k in np.flatnonzero(mask):
            dr, dc = OFFSETS[k]
            step = math.sqrt(2.0) if dr and dc else 1.0
            nxt = (cell[0] + dr, cell[1] + dc)
            assert not grid[nxt]
            if dr and dc and not corner_cutting:
                assert not grid[cell[0] + dr, cell[1]] and not grid[cell[0], cell[1] + dc]
            assert field[cell] - field[nxt] == pytest.approx(step, abs=1e-9)
    # Greedy descent along optimal moves reaches the goal at exactly the field's cost.
    if math.isfinite(field[start]):
        cell, walked = start, 0.0
        while cell != goal:
            k = int(
                np.flatnonzero(optimal_moves(grid, field, cell, corner_cutting=corner_cutting))[0]
            )
            dr, dc = OFFSETS[k]
            walked += math.sqrt(2.0) if dr and dc else 1.0
            cell = (cell[0] + dr, cell[1] + dc)
        assert walked == pytest.approx(field[start], abs=1e-9)


def test_known_field() -> None:
    grid = np.array(
        [
            [0, 0, 0],
            [1, 1, 0],
            [0, 0, 0],
        ],
        dtype=bool,
    )
    field = distance_field(grid, (0, 0))
    s = math.sqrt(2.0)
    expected = np.array(
        [
            [0.0, 1.0, 2.0],
            [math.inf, math.inf, 3.0],
            [6.0, 5.0, 4.0],
        ]
    )
    # No corner cutting: the diagonals around (1, 1) are closed, so the way down is along the rim.
    assert np.array_equal(field, expected)
    cut = distance_field(grid, (0, 0), corner_cutting=True)
    assert cut[2, 1] == pytest.approx(1.0 + 2 * s)
    assert optimal_moves(grid, field, (2, 2)).tolist() == [True] + [False] * 7


def test_errors() -> None:
    grid = np.zeros((3, 3), dtype=bool)
    grid[1, 1] = True
    with pytest.raises(QueryError, match="goal"):
        distance_field(grid, (1, 1))
    with pytest.raises(QueryError, match="outside"):
        distance_field(grid, (3, 0))
    field = distance_field(grid, (0, 0))
    with pytest.raises(MapError, match="shape"):
        optimal_moves(grid, field[:2], (0, 1))
    with pytest.raises(QueryError, match="cell"):
        optimal_moves(grid, field, (1, 1))


@pytest.mark.parametrize("corner_cutting", [False, True])
@pytest.mark.parametrize("seed", range(6))
def test_growing_distance_follows_a_map_that_gains_walls(seed: int, corner_cutting: bool) -> None:
    """After every batch of new walls the repaired field is the fresh search's (to 1e-9)."""
    rng = np.random.default_rng(seed)
    h, w = (int(v) for v in rng.integers(5, 40, size=2))
    grid = rng.random((h, w)) < 0.15
    goal = (int(rng.integers(h)), int(rng.integers(w)))
    grid[goal] = False
    kept = GrowingDistance(grid, goal, corner_cutting=corner_cutting)
    for _ in range(15):
        grid = grid | (rng.random((h, w)) < 0.03)
        grid[goal] = False
        got = kept.update(grid)
        want = distance_field(grid, goal, corner_cutting=corner_cutting)
        np.testing.assert_array_equal(np.isfinite(got), np.isfinite(want))
        finite = np.isfinite(want)
        np.testing.assert_allclose(got[finite], want[finite], rtol=0, atol=1e-9)


def test_growing_distance_repairs_only_behind_the_new_wall() -> None:
    grid = np.zeros((200, 200), dtype=bool)
    kept = GrowingDistance(grid, (190, 190))
    before = kept.repaired
    grid[100, 95:105] = True  # a short wall across the diagonal to the goal
    got = kept.update(grid)
    np.testing.assert_allclose(got, distance_field(grid, (190, 190)), atol=1e-9)
    assert 0 < kept.repaired - before < 0.25 * grid.size
    repaired = kept.repaired
    kept.update(grid)  # nothing new: nothing searched
    assert kept.repaired == repaired


def test_growing_distance_searches_again_when_a_wall_goes_or_the_goal_moves() -> None:
    grid = np.zeros((30, 30), dtype=bool)
    grid[10, 5:25] = True
    kept = GrowingDistance(grid, (29, 29))
    freed = grid.copy()
    freed[10, 15] = False
    np.testing.assert_allclose(kept.update(freed), distance_field(freed, (29, 29)), atol=1e-9)
    np.testing.assert_allclose(kept.update(freed, (0, 0)), distance_field(freed, (0, 0)), atol=1e-9)
    walled = freed.copy()
    walled[0, 0] = True
    with pytest.raises(QueryError):
        kept.update(walled)
