"""The Dijkstra cost-to-go field and the optimal moves against an independent scipy oracle."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from imipath.errors import MapError, QueryError
from imipath.grid.core import Cell
from imipath.planners.dijkstra import distance_field, optimal_moves

# Move order N NE E SE S SW W NW, written out here for the oracle.
_OFFSETS = [(-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1)]


def _free(grid: np.ndarray, r: int, c: int) -> bool:
    return 0 <= r < grid.shape[0] and 0 <= c < grid.shape[1] and not grid[r, c]


def oracle_distances(grid: np.ndarray, source: Cell, *, corner_cutting: bool) -> np.ndarray:
    """Shortest path cost between ``source`` and every cell, ``(H, W)``, inf = unreachable."""
    h, w = grid.shape
    rows, cols, cost = [], [], []
    for r, c in np.argwhere(~grid):
        for dr, dc in _OFFSETS:
            if not _free(grid, r + dr, c + dc):
                continue
            if dr and dc:
                sides = (_free(grid, r + dr, c), _free(grid, r, c + dc))
                if not (any(sides) if corner_cutting else all(sides)):
                    continue
            rows.append(r * w + c)
            cols.append((r + dr) * w + c + dc)
            cost.append(math.sqrt(2.0) if dr and dc else 1.0)
    graph = coo_matrix((cost, (rows, cols)), shape=(h * w, h * w)).tocsr()
    return np.asarray(dijkstra(graph, indices=source[0] * w + source[1])).reshape(h, w)


@st.composite
def queries(draw: st.DrawFn) -> tuple[np.ndarray, Cell, Cell]:
    """A random map up to 20x20 (density 0..0.5) with two free cells."""
    h = draw(st.integers(1, 20))
    w = draw(st.integers(1, 20))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    grid = rng.random((h, w)) < draw(st.floats(0.0, 0.5))
    grid[0, 0] = False
    free = np.argwhere(~grid)
    a = free[draw(st.integers(0, len(free) - 1))]
    b = free[draw(st.integers(0, len(free) - 1))]
    return grid, (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))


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
            dr, dc = _OFFSETS[k]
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
            dr, dc = _OFFSETS[k]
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
