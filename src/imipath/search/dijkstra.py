"""Exact cost-to-go fields (Dijkstra from the goal) and the optimal moves they imply (spec §6).

Every move is reversible at the same cost (a diagonal's corner test looks at the same two cells
in both directions), so the cost from the goal equals the cost to the goal. The field feeds the
soft imitation targets: the uniform distribution over all moves that keep a path optimal.

The search is the compiled best-first core of :mod:`imipath.search.astar` run with a zero
heuristic and no goal, so it closes every reachable cell with its exact cost.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from imipath.errors import MapError
from imipath.grid.core import Cell, diagonal_need, free_cell, validate_grid
from imipath.grid.moves import DIAGONAL, MOVE_COST, MOVES
from imipath.search.astar import HEURISTICS, pad_grid, search_core

_DR = np.ascontiguousarray(MOVES[:, 0])
_DC = np.ascontiguousarray(MOVES[:, 1])
_COST = np.ascontiguousarray(MOVE_COST)
_DIAG = np.ascontiguousarray(DIAGONAL)
_ZERO = HEURISTICS["zero"]


def distance_field(
    grid: np.ndarray, goal: Cell, *, corner_cutting: bool = False, connectivity: int = 8
) -> np.ndarray:
    """Exact cost-to-go to ``goal`` from every cell.

    Args:
        grid: ``(H, W)`` bool, True = blocked.
        goal: ``(row, col)`` of a free cell.
        corner_cutting: the corner rule (see :mod:`imipath.grid.core`).
        connectivity: 8 (default) or 4.

    Returns:
        ``(H, W)`` float64: the length of a shortest path from each cell to ``goal`` (1 straight,
        sqrt(2) diagonal); 0 at the goal, ``inf`` on blocked cells and cells that cannot reach it.

    Raises:
        MapError: invalid grid.
        QueryError: goal out of bounds or blocked.
    """
    arr = validate_grid(grid)
    goal = free_cell(arr, goal, "goal")
    height, width = arr.shape
    wp = width + 2
    blocked = pad_grid(arr)
    g = np.full(blocked.shape[0], np.inf)
    parent = np.empty(blocked.shape[0], dtype=np.int8)
    source = (goal[0] + 1) * wp + goal[1] + 1
    need = diagonal_need(corner_cutting, connectivity)
    search_core(blocked, wp, source, -1, _ZERO, 0.0, need, g, parent)
    return g.reshape(height + 2, wp)[1:-1, 1:-1].copy()


@njit(cache=True)
def _optimal_moves_core(
    grid: np.ndarray,
    field: np.ndarray,
    row: int,
    col: int,
    corner_cutting: bool,
    tol: float,
) -> np.ndarray:
    height, width = grid.shape
    out = np.zeros(8, dtype=np.bool_)
    here = field[row, col]
    if not np.isfinite(here):
        return out
    slack = tol * max(1.0, here)
    for k in range(8):
        nr = row + _DR[k]
        nc = col + _DC[k]
        if nr < 0 or nr >= height or nc < 0 or nc >= width or grid[nr, nc]:
            continue
        if _DIAG[k]:
            side_a = grid[nr, col]
            side_b = grid[row, nc]
            if (side_a and side_b) if corner_cutting else (side_a or side_b):
                continue
        there = field[nr, nc]
        if np.isfinite(there) and abs(_COST[k] + there - here) <= slack:
            out[k] = True
    return out


def optimal_moves(
    grid: np.ndarray,
    field: np.ndarray,
    cell: Cell,
    *,
    corner_cutting: bool = False,
    tol: float = 1e-9,
) -> np.ndarray:
    """The moves from ``cell`` that keep a shortest path to the field's goal.

    Move ``k`` qualifies when it is legal under the corner rule and
    ``MOVE_COST[k] + field[next] == field[cell]`` within ``tol * max(1, field[cell])`` (relative
    for long distances, where summation order leaves rounding of order 1e-13 per step).

    Args:
        grid: ``(H, W)`` bool, True = blocked.
        field: ``(H, W)`` float64 from :func:`distance_field` on the same grid and corner rule.
        cell: ``(row, col)`` of a free cell.
        corner_cutting: the corner rule the field was computed with.
        tol: the tolerance, ``>= 0``.

    Returns:
        ``(8,)`` bool in move order; all False at the goal and on cells that cannot reach it.

    Raises:
        MapError: invalid grid, or ``field`` of another shape.
        QueryError: cell out of bounds or blocked.
    """
    arr = validate_grid(grid)
    values = np.asarray(field, dtype=np.float64)
    if values.shape != arr.shape:
        raise MapError(
            f"field has shape {values.shape} but the grid has shape {arr.shape}; "
            "compute the field on this grid with distance_field"
        )
    cell = free_cell(arr, cell, "cell")
    return _optimal_moves_core(arr, values, cell[0], cell[1], bool(corner_cutting), float(tol))


__all__ = ["distance_field", "optimal_moves"]
