"""Path length and the shared path checker every planner's tests use."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from imipath.errors import PathError
from imipath.grid.core import Cell, in_bounds, move_allowed
from imipath.grid.moves import MOVE_COST, move_index


def path_length(path: Sequence[Cell] | np.ndarray) -> float:
    """Sum of step costs (1 straight, sqrt(2) diagonal) along a path of cells.

    Raises:
        PathError: when two consecutive cells are not 8-neighbours.
    """
    total = 0.0
    for a, b in zip(path[:-1], path[1:], strict=True):
        try:
            total += float(MOVE_COST[move_index(int(b[0]) - int(a[0]), int(b[1]) - int(a[1]))])
        except ValueError:
            raise PathError(f"cells {tuple(a)} and {tuple(b)} are not neighbours") from None
    return total


def check_path(
    grid: np.ndarray,
    path: Sequence[Cell] | np.ndarray,
    start: Cell | None = None,
    goal: Cell | None = None,
    *,
    corner_cutting: bool = False,
    connectivity: int = 8,
) -> None:
    """Check that ``path`` is a legal walk on ``grid``.

    A legal walk is non-empty, starts at ``start`` and ends at ``goal`` (when given), stays in
    bounds, never enters a blocked cell, and every step is one of the 8 moves allowed by the
    corner rule (one of the 4 straight moves at ``connectivity=4``).

    Raises:
        PathError: describing the first violation (with its index along the path).
    """
    if len(path) == 0:
        raise PathError("the path is empty")
    cells = [(int(p[0]), int(p[1])) for p in path]
    if start is not None and cells[0] != tuple(start):
        raise PathError(f"the path starts at {cells[0]}, not at the start {tuple(start)}")
    if goal is not None and cells[-1] != tuple(goal):
        raise PathError(f"the path ends at {cells[-1]}, not at the goal {tuple(goal)}")
    for i, cell in enumerate(cells):
        if not in_bounds(grid, cell):
            raise PathError(f"path[{i}] = {cell} is outside the {grid.shape} map")
        if grid[cell]:
            raise PathError(f"path[{i}] = {cell} is a blocked cell")
    for i, (a, b) in enumerate(zip(cells[:-1], cells[1:], strict=True)):
        try:
            k = move_index(b[0] - a[0], b[1] - a[1])
        except ValueError:
            raise PathError(f"path[{i}] = {a} -> {b} is not a single move") from None
        if not move_allowed(grid, a, k, corner_cutting=corner_cutting, connectivity=connectivity):
            what = "is diagonal at connectivity=4" if connectivity == 4 else "cuts a corner"
            raise PathError(f"path[{i}] = {a} -> {b} {what}")
