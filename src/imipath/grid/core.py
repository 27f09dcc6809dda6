"""Occupancy grids: validation, cells, and the move rules.

A map is a numpy ``bool`` array of shape ``(H, W)``, ``True`` = blocked, indexed ``[row, col]``
with row 0 at the top. Outside the map counts as blocked.

Corner cutting: with ``corner_cutting=False`` (the default, the MovingAI rule) a diagonal move is
allowed only when both orthogonal neighbours it passes are free. With ``corner_cutting=True`` a
diagonal move needs at least one of them free: the agent may clip one corner but never squeezes
between two diagonally touching obstacles.

Connectivity: ``connectivity=8`` (the default) allows all eight moves of
:data:`~imipath.grid.moves.MOVES` under the corner rule; ``connectivity=4`` (POGEMA's world)
forbids the diagonals and keeps the four straight moves, with the same move indices, so every
model and file that stores the 8-move order stays valid. Corner cutting has no effect at 4.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from imipath.errors import ConfigError, MapError, QueryError
from imipath.grid.moves import DIAGONAL, MOVES, NUM_MOVES

Cell = tuple[int, int]
"""A grid cell ``(row, col)``."""


def validate_grid(grid: object) -> np.ndarray:
    """Check and normalise an occupancy grid.

    Args:
        grid: array-like of shape ``(H, W)``; bool (True = blocked) or 0/1 integers (1 = blocked).

    Returns:
        A C-contiguous ``bool`` array ``(H, W)`` (the input itself when it already is one).

    Raises:
        MapError: wrong number of dimensions, an empty side, non-binary values, or NaNs.
    """
    arr = np.asarray(grid)
    if arr.ndim != 2:
        raise MapError(f"a map must be a 2-D array (H, W), got shape {arr.shape}")
    if arr.shape[0] == 0 or arr.shape[1] == 0:
        raise MapError(f"a map must have at least one row and one column, got shape {arr.shape}")
    if arr.dtype != np.bool_:
        if arr.dtype.kind not in "biuf":
            raise MapError(f"a map must hold booleans or 0/1 numbers, got dtype {arr.dtype}")
        if not np.isin(arr, (0, 1)).all():
            raise MapError("a numeric map must hold only 0 (free) and 1 (blocked)")
        arr = arr.astype(np.bool_)
    return np.ascontiguousarray(arr)


def in_bounds(grid: np.ndarray, cell: Cell) -> bool:
    """True when ``cell`` lies inside the map."""
    return 0 <= cell[0] < grid.shape[0] and 0 <= cell[1] < grid.shape[1]


def is_free(grid: np.ndarray, cell: Cell) -> bool:
    """True when ``cell`` is inside the map and not blocked."""
    return in_bounds(grid, cell) and not grid[cell[0], cell[1]]


CONNECTIVITIES: tuple[int, ...] = (4, 8)
"""The move sets a world may use: 4 (straight moves only) or 8 (the default)."""


def check_connectivity(value: object) -> int:
    """``value`` as a connectivity, checked.

    Raises:
        ConfigError: when it is not 4 or 8.
    """
    if isinstance(value, bool) or value not in CONNECTIVITIES:
        raise ConfigError(f"connectivity must be 4 or 8, got {value!r}")
    return int(value)


def diagonal_need(corner_cutting: bool, connectivity: int = 8) -> int:
    """Blocked orthogonal sides that refuse a diagonal move: 0 refuses every diagonal
    (``connectivity=4``), 1 is the MovingAI rule, 2 allows cutting one corner.

    This is the ``need`` code of the compiled searches (a diagonal is skipped when its blocked
    sides are ``>= need``)."""
    if check_connectivity(connectivity) == 4:
        return 0
    return 2 if corner_cutting else 1


def grid_heuristic(connectivity: int = 8) -> str:
    """The exact distance on an empty grid of this connectivity, as a heuristic name of
    :func:`imipath.search.astar.astar`: ``"octile"`` at 8, ``"manhattan"`` at 4."""
    return "manhattan" if check_connectivity(connectivity) == 4 else "octile"


def move_allowed(
    grid: np.ndarray, cell: Cell, k: int, *, corner_cutting: bool = False, connectivity: int = 8
) -> bool:
    """Whether move ``k`` (index into :data:`~imipath.grid.moves.MOVES`) is legal from ``cell``."""
    dr, dc = int(MOVES[k, 0]), int(MOVES[k, 1])
    r, c = cell
    if not is_free(grid, (r + dr, c + dc)):
        return False
    if not DIAGONAL[k]:
        return True
    if connectivity == 4:
        return False
    side_a = is_free(grid, (r + dr, c))
    side_b = is_free(grid, (r, c + dc))
    return (side_a or side_b) if corner_cutting else (side_a and side_b)


def legal_moves(
    grid: np.ndarray, cell: Cell, *, corner_cutting: bool = False, connectivity: int = 8
) -> np.ndarray:
    """Mask of the legal moves from ``cell``, shape ``(8,)`` bool, in move order."""
    return np.array(
        [
            move_allowed(grid, cell, k, corner_cutting=corner_cutting, connectivity=connectivity)
            for k in range(NUM_MOVES)
        ]
    )


def neighbors(
    grid: np.ndarray, cell: Cell, *, corner_cutting: bool = False, connectivity: int = 8
) -> Iterator[int]:
    """Indices of the legal moves from ``cell``, in move order."""
    for k in range(NUM_MOVES):
        if move_allowed(grid, cell, k, corner_cutting=corner_cutting, connectivity=connectivity):
            yield k


def as_cell(value: object, name: str = "cell") -> Cell:
    """Turn a pair of integers into a ``(row, col)`` tuple.

    Raises:
        QueryError: when ``value`` is not two integers.
    """
    try:
        row, col = tuple(value)  # type: ignore[arg-type,var-annotated]
        cell = (int(row), int(col))
        if (
            cell != (row, col)
            or isinstance(row, bool | np.bool_)
            or isinstance(col, bool | np.bool_)
        ):
            raise ValueError
    except (TypeError, ValueError, OverflowError):
        raise QueryError(f"{name} must be two integers (row, col), got {value!r}") from None
    return cell


def free_cell(grid: np.ndarray, value: object, name: str = "cell") -> Cell:
    """Check that ``value`` is a free cell inside ``grid``.

    Args:
        grid: ``(H, W)`` bool map, True = blocked.
        value: a ``(row, col)`` pair.
        name: how the message names the cell (``"start"``, ``"goal"``).

    Returns:
        The cell as a ``(row, col)`` tuple of ints.

    Raises:
        QueryError: when ``value`` is not two integers, lies outside the map or is blocked.
    """
    cell = as_cell(value, name)
    if not in_bounds(grid, cell):
        h, w = grid.shape
        raise QueryError(
            f"{name} {cell} is outside the {h}x{w} map (rows 0..{h - 1}, cols 0..{w - 1})"
        )
    if grid[cell]:
        raise QueryError(f"{name} {cell} is a blocked cell")
    return cell


def validate_query(grid: np.ndarray, start: object, goal: object) -> tuple[Cell, Cell]:
    """Check that start and goal are free cells inside the map.

    Returns:
        ``(start, goal)`` as ``(row, col)`` tuples.

    Raises:
        QueryError: naming which of the two is out of bounds or blocked.
    """
    return free_cell(grid, start, "start"), free_cell(grid, goal, "goal")


__all__ = [
    "CONNECTIVITIES",
    "Cell",
    "as_cell",
    "check_connectivity",
    "diagonal_need",
    "free_cell",
    "grid_heuristic",
    "in_bounds",
    "is_free",
    "legal_moves",
    "move_allowed",
    "neighbors",
    "validate_grid",
    "validate_query",
]
