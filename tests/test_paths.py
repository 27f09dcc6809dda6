"""The shared path checker and path length (imipath.grid.paths) on hand-worked maps, and against a
brute-force legality rule written out here (every step one of the 8 offsets, free cells, the
corner rule), so a checker that accepts a bad path or refuses a good one fails."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from oracle import OFFSETS, ascii_map

from imipath.errors import PathError
from imipath.grid.paths import check_path, path_length

GRID = ascii_map(
    """
    ....
    .#..
    ....
    """
)


def _legal(grid: np.ndarray, path: list[tuple[int, int]], corner_cutting: bool) -> bool:
    """The brute-force rule: in bounds, free, single 8-moves, corner rule on diagonals."""
    h, w = grid.shape

    def free(r: int, c: int) -> bool:
        return 0 <= r < h and 0 <= c < w and not grid[r, c]

    if not path or not all(free(r, c) for r, c in path):
        return False
    for (r0, c0), (r1, c1) in itertools.pairwise(path):
        dr, dc = r1 - r0, c1 - c0
        if (dr, dc) not in OFFSETS:
            return False
        if dr and dc:
            sides = [free(r0 + dr, c0), free(r0, c0 + dc)]
            if not (any(sides) if corner_cutting else all(sides)):
                return False
    return True


def _reason(grid: np.ndarray, path: object, **kw: object) -> str | None:
    try:
        check_path(grid, path, **kw)  # type: ignore[arg-type]
    except PathError as err:
        return str(err)
    return None


def test_path_length_counts_one_per_straight_step_and_sqrt2_per_diagonal() -> None:
    assert path_length([(0, 0)]) == 0.0
    assert path_length([]) == 0.0
    assert path_length([(0, 0), (0, 1), (1, 2), (2, 2)]) == pytest.approx(2.0 + math.sqrt(2.0))
    assert path_length(np.array([[2, 2], [1, 1], [0, 0]])) == pytest.approx(2 * math.sqrt(2.0))
    # every one of the 8 moves, from the middle of a 3x3 block
    for dr, dc in OFFSETS:
        expected = math.sqrt(2.0) if dr and dc else 1.0
        assert path_length([(1, 1), (1 + dr, 1 + dc)]) == pytest.approx(expected)


def test_path_length_refuses_a_jump_or_a_standstill() -> None:
    with pytest.raises(PathError, match=r"cells \(0, 0\) and \(0, 2\) are not neighbours"):
        path_length([(0, 0), (0, 1), (0, 0), (0, 2)])
    with pytest.raises(PathError, match="not neighbours"):
        path_length([(3, 3), (3, 3)])


def test_a_legal_walk_passes_with_its_endpoints() -> None:
    path = [(0, 0), (0, 1), (0, 2), (1, 3), (2, 2), (2, 1)]
    assert check_path(GRID, path, (0, 0), (2, 1)) is None
    assert check_path(GRID, np.array(path), np.array([0, 0]), np.array([2, 1])) is None
    assert check_path(GRID, [(2, 3)]) is None  # a single free cell, no endpoints


def test_each_violation_is_named_with_its_index() -> None:
    assert _reason(GRID, []) == "the path is empty"
    assert _reason(GRID, [(0, 0), (0, 1)], start=(0, 1)) == (
        "the path starts at (0, 0), not at the start (0, 1)"
    )
    assert _reason(GRID, [(0, 0), (0, 1), (0, 2)], goal=(0, 0)) == (
        "the path ends at (0, 2), not at the goal (0, 0)"
    )
    assert _reason(GRID, [(0, 0), (-1, 0)]) == "path[1] = (-1, 0) is outside the (3, 4) map"
    assert _reason(GRID, [(2, 3), (3, 3)]) == "path[1] = (3, 3) is outside the (3, 4) map"
    assert _reason(GRID, [(0, 3), (0, 4)]) == "path[1] = (0, 4) is outside the (3, 4) map"
    assert _reason(GRID, [(0, 1), (1, 1)]) == "path[1] = (1, 1) is a blocked cell"
    assert _reason(GRID, [(0, 2), (0, 2)]) == "path[0] = (0, 2) -> (0, 2) is not a single move"
    assert _reason(GRID, [(0, 0), (0, 1), (0, 3)]) == (
        "path[1] = (0, 1) -> (0, 3) is not a single move"
    )
    assert _reason(GRID, [(0, 3), (0, 2), (1, 2), (2, 1)]) == (
        "path[2] = (1, 2) -> (2, 1) cuts a corner"
    )


def test_the_endpoints_are_checked_at_both_ends() -> None:
    path = [(0, 0), (0, 1), (0, 2)]
    assert _reason(GRID, path, start=(0, 0), goal=(0, 2)) is None
    assert _reason(GRID, path, start=(0, 2)) is not None  # the goal, not the start
    assert _reason(GRID, path, goal=(0, 0)) is not None  # the start, not the goal
    assert _reason(GRID, path, start=(0, 0), goal=(0, 1)) is not None  # a middle cell


def test_corner_cutting_allows_one_blocked_side_but_not_two() -> None:
    one = [(0, 2), (1, 2), (2, 1)]  # passes (1, 1) blocked and (2, 2) free
    assert _reason(GRID, one) is not None
    assert _reason(GRID, one, corner_cutting=True) is None
    squeeze = ascii_map(
        """
        .#
        #.
        """
    )
    assert _reason(squeeze, [(0, 0), (1, 1)], corner_cutting=True) == (
        "path[0] = (0, 0) -> (1, 1) cuts a corner"
    )


@pytest.mark.parametrize("corner_cutting", [False, True])
def test_the_checker_agrees_with_brute_force_on_every_short_walk(corner_cutting: bool) -> None:
    """All walks of 1 to 3 cells on a 3x3 map with two blocked cells (cells from one cell
    beyond the border too): the checker raises exactly when the brute-force rule says no."""
    grid = ascii_map(
        """
        .#.
        ...
        #..
        """
    )
    cells = [(r, c) for r in range(-1, 4) for c in range(-1, 4)]
    walks = [[a] for a in cells] + [
        [a, b] for a in cells for b in cells if abs(a[0] - b[0]) <= 2 and abs(a[1] - b[1]) <= 2
    ]
    walks += [[(1, 1), b, c] for b in cells for c in cells if max(abs(b[0] - c[0]), 1) <= 1]
    legal = 0
    for walk in walks:
        expected = _legal(grid, walk, corner_cutting)
        legal += expected
        assert (_reason(grid, walk, corner_cutting=corner_cutting) is None) == expected, walk
    assert legal > 20  # the sample holds legal walks, not only refusals
