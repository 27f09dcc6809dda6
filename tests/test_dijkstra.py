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
from imipath.search.dijkstra import distance_field, optimal_moves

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
