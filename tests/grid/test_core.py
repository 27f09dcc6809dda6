"""Query checks of imipath.grid.core: free cells inside the map."""

from __future__ import annotations

import numpy as np
import pytest

from imipath.errors import QueryError
from imipath.grid.core import free_cell, validate_query

GRID = np.array([[False, True, False], [False, False, False]])


def test_free_cell_returns_int_pairs() -> None:
    cell = free_cell(GRID, (np.int64(1), 2), "goal")
    assert cell == (1, 2) and all(type(v) is int for v in cell)


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ((0, 1), "start \\(0, 1\\) is a blocked cell"),
        ((2, 0), "outside the 2x3 map \\(rows 0..1, cols 0..2\\)"),
        ((0, -1), "outside"),
        ("ab", "two integers"),
        ((0.5, 1), "two integers"),
    ],
)
def test_free_cell_rejects(value: object, message: str) -> None:
    with pytest.raises(QueryError, match=message):
        free_cell(GRID, value, "start")


def test_validate_query_names_the_bad_cell() -> None:
    assert validate_query(GRID, (0, 0), (1, 2)) == ((0, 0), (1, 2))
    with pytest.raises(QueryError, match="^goal"):
        validate_query(GRID, (0, 0), (0, 1))
    with pytest.raises(QueryError, match="^start"):
        validate_query(GRID, (5, 5), (0, 1))
