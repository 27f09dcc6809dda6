"""Exact cost-to-go fields (Dijkstra from the goal) and the optimal moves they imply (spec §6).

Every move is reversible at the same cost (a diagonal's corner test looks at the same two cells
in both directions), so the cost from the goal equals the cost to the goal. The field feeds the
soft imitation targets: the uniform distribution over all moves that keep a path optimal.

The search is the compiled best-first core of :mod:`imipath.search.astar` run with a zero
heuristic and no goal, so it closes every reachable cell with its exact cost.
:class:`GrowingDistance` keeps such a field over a map that only gains blocked cells (an agent's
seen map), repairing it where the new walls cut a shortest path instead of searching again.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from imipath.errors import MapError
from imipath.grid.core import Cell, diagonal_need, free_cell, validate_grid
from imipath.grid.moves import DIAGONAL, MOVE_COST, MOVES
from imipath.search.astar import HEURISTICS, _pop, _push, pad_grid, search_core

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


class GrowingDistance:
    """The exact cost-to-go field of a map that only gains blocked cells, kept up to date.

    :meth:`update` takes the new map: where cells only became blocked, the cells whose shortest
    path to the goal used them (or a diagonal beside them) are reset and searched again from
    the cells around them that kept theirs; the others keep their value. Any other change (a
    cell freed, a new goal) searches the whole map again. Values equal :func:`distance_field`'s
    up to the rounding of summing equal-length paths in another order (about 1e-13, tested).

    Args:
        grid: ``(H, W)`` bool, True = blocked.
        goal: ``(row, col)`` of a free cell.
        corner_cutting: the corner rule.

    Attributes:
        field: ``(H, W)`` float64, the current field (a read-only view).
        repaired: cells searched again by repairs so far (``H * W`` per whole search).

    Raises:
        MapError: invalid grid.
        QueryError: goal out of bounds or blocked.
    """

    def __init__(self, grid: np.ndarray, goal: Cell, *, corner_cutting: bool = False) -> None:
        self.corner_cutting = bool(corner_cutting)
        self.repaired = 0
        self._search(grid, goal)

    def _search(self, grid: np.ndarray, goal: Cell) -> None:
        arr = validate_grid(grid)
        self.goal = free_cell(arr, goal, "goal")
        h, w = arr.shape
        self._wp = w + 2
        self._blocked = pad_grid(arr)
        self._g = np.full(self._blocked.shape[0], np.inf)
        self._parent = np.zeros(self._blocked.shape[0], dtype=np.int8)
        self._off = (_DR * self._wp + _DC).astype(np.int64)
        source = (self.goal[0] + 1) * self._wp + self.goal[1] + 1
        need = diagonal_need(self.corner_cutting)
        search_core(self._blocked, self._wp, source, -1, _ZERO, 0.0, need, self._g, self._parent)
        self._mark = np.zeros(self._blocked.shape[0], dtype=np.bool_)
        self.repaired += h * w

    @property
    def field(self) -> np.ndarray:
        """``(H, W)`` float64 cost-to-go (``inf`` on blocked and cut-off cells), read-only."""
        h = self._blocked.shape[0] // self._wp - 2
        view = self._g.reshape(h + 2, self._wp)[1:-1, 1:-1]
        view.flags.writeable = False
        return view

    def update(self, grid: np.ndarray, goal: Cell | None = None) -> np.ndarray:
        """Take in the new map (and goal) and return :attr:`field`.

        Raises:
            MapError: invalid grid.
            QueryError: goal out of bounds or blocked.
        """
        arr = validate_grid(grid)
        h, w = arr.shape
        old = self._blocked.reshape(-1, self._wp)[1:-1, 1:-1]
        same_goal = goal is None or tuple(goal) == self.goal
        if old.shape != arr.shape or not same_goal or (old & ~arr).any() or arr[self.goal]:
            self._search(arr, self.goal if goal is None else goal)
            return self.field
        new = np.flatnonzero((arr & ~old).ravel())
        if new.size:
            cells = (new // w + 1) * self._wp + new % w + 1
            self._blocked[cells] = True
            self.repaired += _repair(
                self._blocked, self._g, self._parent, self._mark, cells, self._wp,
                diagonal_need(self.corner_cutting), self._off,
            )  # fmt: skip
        return self.field


@njit(cache=True, inline="always")
def _passes(blocked: np.ndarray, p: int, k: int, wp: int, need: int) -> bool:
    """Whether move ``k`` from the padded cell ``p`` passes the corner rule ``need``."""
    if not _DIAG[k]:
        return True
    return int(blocked[p + _DR[k] * wp]) + int(blocked[p + _DC[k]]) < need


@njit(cache=True)
def _repair(
    blocked: np.ndarray,
    g: np.ndarray,
    parent: np.ndarray,
    mark: np.ndarray,
    cells: np.ndarray,
    wp: int,
    need: int,
    off: np.ndarray,
) -> int:
    """Repair ``g``/``parent`` (padded flat layout) after ``cells`` became blocked (``blocked``
    already says so): reset every cell whose tree path used a new wall, then Dijkstra into them
    from the kept cells around them. Returns the cells reset."""
    stack = np.empty(blocked.shape[0], dtype=np.int64)
    size = 0
    for x in cells:  # the roots: the new walls and the cells whose tree edge they break
        for dr in range(-1, 2):
            for dc in range(-1, 2):
                u = x + dr * wp + dc
                if mark[u] or g[u] == np.inf or g[u] == 0.0:
                    continue
                k = parent[u]
                p = u - off[k]
                if blocked[u] or blocked[p] or not _passes(blocked, p, k, wp, need):
                    mark[u] = True
                    stack[size] = u
                    size += 1
    i = 0
    while i < size:  # their descendants in the tree
        a = stack[i]
        i += 1
        for k in range(8):
            v = a + off[k]
            if not mark[v] and parent[v] == k and g[v] != np.inf and g[v] != 0.0:
                mark[v] = True
                stack[size] = v
                size += 1
    for j in range(size):
        g[stack[j]] = np.inf
    heap = np.empty((16 * size + 1, 4), dtype=np.float64)  # 8 sources, 8 pushes a reset cell
    hs = 0
    counter = 0.0
    for j in range(size):  # the sources: the kept cells next to a reset one, at their cost
        for k in range(8):
            p = stack[j] - off[k]
            if not mark[p] and not blocked[p] and g[p] != np.inf:
                _push(heap, hs, g[p], g[p], counter, p)
                hs += 1
                counter += 1.0
    while hs > 0:  # Dijkstra into the reset cells; ``mark`` is cleared as each one is final
        gv = heap[0, 1]
        a = _pop(heap, hs)
        hs -= 1
        if gv > g[a]:
            continue
        mark[a] = False
        for k in range(8):
            v = a + off[k]
            if mark[v] and not blocked[v] and _passes(blocked, a, k, wp, need):
                cand = g[a] + _COST[k]
                if cand < g[v]:
                    g[v] = cand
                    parent[v] = k
                    _push(heap, hs, cand, cand, counter, v)
                    hs += 1
                    counter += 1.0
    for j in range(size):
        mark[stack[j]] = False
    return size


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


__all__ = ["GrowingDistance", "distance_field", "optimal_moves"]
