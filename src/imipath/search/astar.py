"""The compiled A* search core, shared by A*_Global, the window searches, the Dijkstra field and
the prior-guided search of ImiPath_A*.

The core is one numba-compiled best-first search over a flat copy of the grid padded with a
blocked border (so neighbour tests need no bounds checks). It keeps its state in arrays, no
dicts: ``g`` cost from the start, a state byte (free / blocked / closed), the move that reached
each cell, and a binary heap of its own, one ``(cap, 4)`` float64 array whose rows are the entries
``(f, g, counter, cell)`` (a comparison reads one cache line). A cell whose ``g`` improves is
pushed again; the older entry turns stale and is skipped (not counted) when popped.

Ordering of the open list, fixed and deterministic: lower ``f = g + weight * h`` first, then
higher ``g`` (deeper nodes first, the usual grid tie-break), then first-in-first-out by an
insertion counter given to every push.

Counting: ``explored`` is the number of cells popped and expanded (their neighbours generated).
Popping the goal ends the search and is not counted, so a query with ``start == goal`` has zero
expansions. Closed cells are never reopened; with the octile heuristic and ``weight = 1`` (the
default) this is optimal, with Manhattan or ``weight > 1`` the path may be longer than optimal.

The same core serves the Dijkstra cost-to-go field (:mod:`imipath.search.dijkstra`,
with a zero heuristic and no goal) and small window searches, so per-call overhead is kept
low: the wrapper :func:`astar` skips re-validation when it is handed a C-contiguous bool array.
It takes a prior term per move in one of two ways (:mod:`imipath.search.prior_astar`): by node
(:data:`BY_NODE`: it stops after each expansion that generates children, so the caller can add
the term of that node's state to their ``f``), or by cell (:data:`BY_CELL`: it reads the rows of
a dense ``(H * W, 8)`` array of map cells itself, and stops only at a cell whose row is not
filled yet, so the caller can fill a block of rows at once). Without a hook the term is 0 and the
loop never stops.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from imipath.errors import ConfigError
from imipath.grid.core import Cell, diagonal_need, validate_grid, validate_query
from imipath.grid.moves import DIAGONAL, MOVE_COST, MOVES

HEURISTICS: dict[str, int] = {"octile": 0, "manhattan": 1, "zero": 2}
"""Heuristic names accepted by :func:`astar`, mapped to the core's integer codes."""

_DR = np.ascontiguousarray(MOVES[:, 0])
_DC = np.ascontiguousarray(MOVES[:, 1])
_COST = np.ascontiguousarray(MOVE_COST)
_DIAG = np.ascontiguousarray(DIAGONAL)
_SQRT2_M1 = math.sqrt(2.0) - 1.0


@dataclass(frozen=True, kw_only=True, slots=True)
class SearchResult:
    """The outcome of one A* search.

    Attributes:
        found: True when the goal was reached.
        path: cells ``(row, col)`` from start to goal inclusive; empty when not found.
        length: sum of step costs along ``path`` (1 straight, sqrt(2) diagonal); ``inf`` when not
            found.
        explored: cells popped and expanded (the goal pop is not counted).
    """

    found: bool
    path: tuple[Cell, ...]
    length: float
    explored: int


@njit(cache=True, inline="always")
def _heuristic(r: int, c: int, gr: int, gc: int, kind: int, weight: float) -> float:
    if kind == 2:
        return 0.0
    dr = abs(r - gr)
    dc = abs(c - gc)
    if kind == 1:
        return weight * (dr + dc)
    if dr < dc:
        return weight * (dc + _SQRT2_M1 * dr)
    return weight * (dr + _SQRT2_M1 * dc)


@njit(cache=True, inline="always")
def _before(fa: float, ga: float, ca: float, fb: float, gb: float, cb: float) -> bool:
    """Heap order: lower f, then higher g, then earlier insertion."""
    return (fa < fb) | ((fa == fb) & ((ga > gb) | ((ga == gb) & (ca < cb))))


@njit(cache=True)
def pad_grid(grid: np.ndarray) -> np.ndarray:
    """Flat copy of ``grid`` ``(H, W)`` with a one-cell blocked border: ``((H + 2) * (W + 2),)``."""
    height, width = grid.shape
    wp = width + 2
    out = np.ones((height + 2) * wp, dtype=np.bool_)
    for r in range(height):
        base = (r + 1) * wp + 1
        for c in range(width):
            out[base + c] = grid[r, c]
    return out


FOUND, EXHAUSTED, NEEDS_TERM = 0, 1, 2
"""What :func:`best_first` returns: the target popped, the open list empty, or (with a hook) an
expanded node whose children wait for their prior term."""

NO_HOOK, BY_NODE, BY_CELL = 0, 1, 2
"""How :func:`best_first` reads the prior term (``ints[9]``): not at all (0), row 0 of ``terms``
filled by the caller at every expanded node, or the row of the node's map cell in ``terms`` (the
caller fills the rows that ``ready`` says are missing)."""

INT_FIELDS = 13
"""Length of the ``ints`` array of :func:`best_first`."""

RUN_FIELDS = 5
"""Length of the ``run`` array of :func:`best_first`: open-list size, insertion counter,
explored, the last node popped (the target, or the node waiting for its term), and how many of
its children wait in ``kids``."""


@njit(cache=True, inline="always")
def _put(heap: np.ndarray, i: int, f: float, g: float, counter: float, node: float) -> None:
    """Write entry ``(f, g, counter, node)`` into row ``i`` of the heap."""
    heap[i, 0] = f
    heap[i, 1] = g
    heap[i, 2] = counter
    heap[i, 3] = node


@njit(cache=True, inline="always")
def _pop(heap: np.ndarray, size: int) -> int:
    """Remove the first entry of the ``size``-entry heap and return its cell (``size - 1`` left)."""
    node = int(heap[0, 3])
    size -= 1
    if size > 0:
        lf = heap[size, 0]
        lg = heap[size, 1]
        lc = heap[size, 2]
        ln = heap[size, 3]
        i = 0
        while True:
            child = 2 * i + 1
            if child >= size:
                break
            right = child + 1
            if right < size and _before(
                heap[right, 0],
                heap[right, 1],
                heap[right, 2],
                heap[child, 0],
                heap[child, 1],
                heap[child, 2],
            ):
                child = right
            if not _before(heap[child, 0], heap[child, 1], heap[child, 2], lf, lg, lc):
                break
            _put(heap, i, heap[child, 0], heap[child, 1], heap[child, 2], heap[child, 3])
            i = child
        _put(heap, i, lf, lg, lc, ln)
    return node


@njit(cache=True, inline="always")
def _with_room(heap: np.ndarray, size: int) -> np.ndarray:
    """``heap``, or a copy of its ``size`` entries twice as long when they fill it."""
    if size < heap.shape[0]:
        return heap
    grown = np.empty((2 * size, 4), dtype=np.float64)
    grown[:size] = heap[:size]
    return grown


@njit(cache=True, inline="always")
def _push(heap: np.ndarray, size: int, f: float, g: float, counter: float, node: int) -> None:
    """Add ``(f, g, counter, node)`` to the ``size``-entry heap (which has room for it)."""
    i = size
    while i > 0:
        up = (i - 1) >> 1
        if not _before(f, g, counter, heap[up, 0], heap[up, 1], heap[up, 2]):
            break
        _put(heap, i, heap[up, 0], heap[up, 1], heap[up, 2], heap[up, 3])
        i = up
    _put(heap, i, f, g, counter, node)


@njit(cache=True)
def best_first(
    state: np.ndarray,
    g: np.ndarray,
    parent: np.ndarray,
    heap: np.ndarray,
    run: np.ndarray,
    kids: np.ndarray,
    terms: np.ndarray,
    ready: np.ndarray,
    ints: np.ndarray,
    floats: np.ndarray,
) -> tuple[np.ndarray, int]:
    """The best-first loop on a padded flat grid, resumable at the hook for a prior term.

    Cells are flat indices into the padded grid (``(row + 1) * wp + col + 1``), whose border is
    blocked, so no bounds checks are needed. A child ``n`` of ``m`` by move ``k`` enters the open
    list with ``f = g(n) + weight * h(n) + term[k]``, ``term`` the row of ``m`` in ``terms`` (0
    without a hook); with ``accumulate`` (not NaN) the term joins the path cost instead:
    ``g'(n) = g(m) + cost + term[k] + accumulate``, ``f = g'(n) + weight * h(n)``. With a hook,
    an expanded node that generates a child and has no term yet returns :data:`NEEDS_TERM` with
    its children in ``kids``; the caller fills its row and calls again to push them and go on.
    By node (:data:`BY_NODE`) that is every such node, its row ``terms[0]``; by cell
    (:data:`BY_CELL`) its row is ``terms[mr * mw + mc]`` at its map cell ``(mr, mc)``, missing
    where ``ready`` is False.

    Args:
        state: ``(N,)`` uint8, 0 = free and not closed, 1 = blocked, 2 = closed (updated).
        g: ``(N,)`` float64, ``inf`` where not reached; the cost from the start (updated).
        parent: ``(N,)`` int8; the move that reached each reached cell but the start (updated).
        heap: ``(cap, 4)`` float64 rows ``(f, g, counter, cell)``; may be replaced by a bigger one,
            so pass the returned heap to the next call.
        run: ``(RUN_FIELDS,)`` int64 counters (see :data:`RUN_FIELDS`), updated.
        kids: ``(8, 3)`` float64 rows ``(move, cell, g)`` of the children waiting for a term.
        terms: ``(M, 8)`` float64 prior term per move: one row (no hook, by node) or one per map
            cell (by cell, ``M = mh * mw``).
        ready: ``(M,)`` bool, by cell: the rows of ``terms`` filled (read only).
        ints: int64 ``(wp, H, W, target, goal row, goal col, heuristic code, need, border_exit,
            hook, origin row, origin col, mw)`` (:data:`INT_FIELDS`): padded width, grid shape,
            the target cell (``-1``: none), the goal in padded coordinates (it may lie off the
            grid), :data:`HEURISTICS` code, blocked sides that refuse a diagonal
            (:func:`~imipath.grid.core.diagonal_need`: 0 at 4-connectivity, 1, or 2 with corner
            cutting), end at a border cell, the hook (:data:`BY_NODE`...), and by cell the map
            cell of the grid's ``(0, 0)`` and the map's width.
        floats: float64 ``(weight, accumulate)``; ``accumulate`` NaN for the paper's rule.

    Returns:
        ``(heap, status)``, status one of :data:`FOUND`, :data:`EXHAUSTED`, :data:`NEEDS_TERM`.
    """
    wp, h, w, target, gr, gc, kind, need, border_exit, hook = (
        ints[0], ints[1], ints[2], ints[3], ints[4], ints[5], ints[6], ints[7], ints[8], ints[9]
    )  # fmt: skip
    origin_r, origin_c, mw = ints[10] - 1, ints[11] - 1, ints[12]  # map cell of padded (0, 0)
    weight, accumulate = floats[0], floats[1]
    off = np.empty(8, dtype=np.int64)
    for k in range(8):
        off[k] = _DR[k] * wp + _DC[k]
    size, counter, explored = run[0], float(run[1]), run[2]
    waiting = run[4]  # children of the node the hook stopped at, to enter with its term
    status = EXHAUSTED
    node = run[3]
    row = 0  # the waiting node's row of terms
    if hook == BY_CELL and waiting > 0:
        r = node // wp
        row = (r + origin_r) * mw + node - r * wp + origin_c
    while True:
        term = terms[row]
        for i in range(waiting):
            k = int(kids[i, 0])
            nb = int(kids[i, 1])
            g_new = kids[i, 2]
            r = nb // wp
            hv = _heuristic(r, nb - r * wp, gr, gc, kind, weight)
            if accumulate == accumulate:  # not NaN: the term joins the path cost
                g_new += term[k] + accumulate
                if g_new >= g[nb]:
                    continue
                f_new = g_new + hv
            else:
                f_new = g_new + hv + term[k]
            g[nb] = g_new
            parent[nb] = k
            heap = _with_room(heap, size)
            _push(heap, size, f_new, g_new, counter, nb)
            size += 1
            counter += 1.0
        waiting = 0
        if size == 0:
            break
        node = _pop(heap, size)
        size -= 1
        if state[node] == 2:
            continue  # a stale entry: the cell was reached more cheaply and expanded before
        state[node] = 2
        r = node // wp
        c = node - r * wp
        if node == target or (border_exit and (r == 1 or r == h or c == 1 or c == w)):
            status = FOUND
            break
        explored += 1
        g_node = g[node]
        for k in range(8):
            nb = node + off[k]
            if state[nb] != 0:
                continue
            if _DIAG[k]:
                # int(): numpy adds two bools as a logical or (uncompiled, NUMBA_DISABLE_JIT=1)
                sides = int(state[node + _DR[k] * wp] == 1) + int(state[node + _DC[k]] == 1)
                if sides >= need:
                    continue
            g_new = g_node + _COST[k]
            if g_new >= g[nb]:
                continue
            kids[waiting, 0] = k
            kids[waiting, 1] = nb
            kids[waiting, 2] = g_new
            waiting += 1
        if waiting > 0 and hook == BY_CELL:
            row = (r + origin_r) * mw + c + origin_c
            if not ready[row]:
                status = NEEDS_TERM
                break
        elif waiting > 0 and hook == BY_NODE:
            status = NEEDS_TERM
            break
    run[0], run[1], run[2], run[3], run[4] = size, int(counter), explored, node, waiting
    return heap, status


@njit(cache=True)
def start_search(
    blocked: np.ndarray, start: int, ints: np.ndarray, floats: np.ndarray, g: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fresh search state rooted at ``start`` for :func:`best_first`: ``(state, heap, run)``.

    ``blocked`` comes from :func:`pad_grid`; ``g`` (like it, float64, all ``inf``) gets
    ``g[start] = 0``; ``ints`` and ``floats`` are those of :func:`best_first`.
    """
    wp, gr, gc, kind = ints[0], ints[4], ints[5], ints[6]
    state = blocked.astype(np.uint8)
    heap = np.empty((64, 4), dtype=np.float64)
    sr = start // wp
    g[start] = 0.0
    _put(heap, 0, _heuristic(sr, start - sr * wp, gr, gc, kind, floats[0]), 0.0, 0.0, start)
    run = np.zeros(RUN_FIELDS, dtype=np.int64)
    run[0] = 1
    run[1] = 1
    return state, heap, run


@njit(cache=True)
def search_core(
    blocked: np.ndarray,
    wp: int,
    start: int,
    goal: int,
    kind: int,
    weight: float,
    need: int,
    g: np.ndarray,
    parent: np.ndarray,
) -> tuple[bool, int]:
    """Best-first search without a prior term; fills ``g`` and ``parent`` in place.

    Args:
        blocked: ``((H + 2) * (W + 2),)`` bool from :func:`pad_grid`, True = blocked.
        wp: padded width ``W + 2``.
        start: padded index of the start cell.
        goal: padded index of the goal cell, or ``-1`` to search until the open list is empty.
        kind: heuristic code from :data:`HEURISTICS`.
        weight: factor on the heuristic.
        need: the move rule, :func:`~imipath.grid.core.diagonal_need` of the corner rule and the
            connectivity.
        g: like ``blocked``, float64, must hold ``inf`` everywhere; receives the cost from the start
            of every cell reached (exact for closed cells when the heuristic is consistent).
        parent: like ``blocked``, int8; receives, for every reached cell but the start, the index
            of the move that reached it.

    Returns:
        ``(found, explored)``.
    """
    gr = goal // wp if goal >= 0 else 0
    gc = goal - gr * wp if goal >= 0 else 0
    h = blocked.shape[0] // wp - 2
    ints = np.array([wp, h, wp - 2, goal, gr, gc, kind, need, 0, NO_HOOK, 0, 0, 0], np.int64)
    floats = np.array([weight, np.nan])
    state, heap, run = start_search(blocked, start, ints, floats, g)
    kids = np.empty((8, 3), dtype=np.float64)
    terms = np.zeros((1, 8), dtype=np.float64)
    ready = np.zeros(1, dtype=np.bool_)
    heap, status = best_first(state, g, parent, heap, run, kids, terms, ready, ints, floats)
    return status == FOUND, run[2]


@njit(cache=True)
def trace(parent: np.ndarray, wp: int, start: int, node: int) -> np.ndarray:
    """The cells ``(L, 2)`` int64 ``(row, col)`` from ``start`` to ``node`` along ``parent``."""
    steps = 0
    cur = node
    while cur != start:
        k = parent[cur]
        cur -= _DR[k] * wp + _DC[k]
        steps += 1
    path = np.empty((steps + 1, 2), dtype=np.int64)
    cur = node
    for i in range(steps, -1, -1):
        row = cur // wp
        path[i, 0] = row - 1
        path[i, 1] = cur - row * wp - 1
        if i > 0:
            k = parent[cur]
            cur -= _DR[k] * wp + _DC[k]
    return path


@njit(cache=True)
def astar_core(
    grid: np.ndarray,
    start_row: int,
    start_col: int,
    goal_row: int,
    goal_col: int,
    kind: int,
    weight: float,
    need: int,
) -> tuple[bool, np.ndarray, float, int]:
    """A* on a 2-D bool grid; returns ``(found, path (L, 2) int64, length, explored)``.

    ``need`` is the move rule (:func:`~imipath.grid.core.diagonal_need`)."""
    wp = grid.shape[1] + 2
    blocked = pad_grid(grid)
    n = blocked.shape[0]
    g = np.full(n, np.inf)
    parent = np.empty(n, dtype=np.int8)
    start = (start_row + 1) * wp + start_col + 1
    goal = (goal_row + 1) * wp + goal_col + 1
    found, explored = search_core(blocked, wp, start, goal, kind, weight, need, g, parent)
    if not found:
        return False, np.empty((0, 2), dtype=np.int64), np.inf, explored
    path = trace(parent, wp, start, goal)
    length = 0.0
    for i in range(1, path.shape[0]):
        length += _COST[parent[(path[i, 0] + 1) * wp + path[i, 1] + 1]]
    return True, path, length, explored


def _checked_grid(grid: object) -> np.ndarray:
    if (
        isinstance(grid, np.ndarray)
        and grid.dtype == np.bool_
        and grid.ndim == 2
        and grid.flags.c_contiguous
        and grid.size > 0
    ):
        return grid
    return validate_grid(grid)


def _is_free_cell(grid: np.ndarray, value: object) -> bool:
    """Fast check for the common case: a tuple of two ints naming a free in-bounds cell."""
    if not (isinstance(value, tuple) and len(value) == 2):
        return False
    r, c = value
    return (
        type(r) is int
        and type(c) is int
        and 0 <= r < grid.shape[0]
        and 0 <= c < grid.shape[1]
        and not grid[r, c]
    )


def _checked_query(grid: np.ndarray, start: object, goal: object) -> tuple[Cell, Cell]:
    if _is_free_cell(grid, start) and _is_free_cell(grid, goal):
        return start, goal  # type: ignore[return-value]
    return validate_query(grid, start, goal)


def astar(
    grid: np.ndarray,
    start: Cell,
    goal: Cell,
    *,
    heuristic: str = "octile",
    weight: float = 1.0,
    corner_cutting: bool = False,
    connectivity: int = 8,
) -> SearchResult:
    """A* from ``start`` to ``goal`` on an 8- (default) or 4-connected grid.

    Args:
        grid: ``(H, W)`` bool, True = blocked (0/1 arrays are accepted and converted).
        start: ``(row, col)`` of a free cell.
        goal: ``(row, col)`` of a free cell.
        heuristic: ``"octile"`` (admissible and consistent: optimal paths), ``"manhattan"``
            (the paper's local heuristic; not admissible with diagonal moves, exact on an empty
            4-connected grid) or ``"zero"`` (Dijkstra).
        weight: factor on the heuristic, ``>= 0``; 1 keeps octile A* optimal.
        corner_cutting: the corner rule (see :mod:`imipath.grid.core`); default no cutting.
        connectivity: 8 (default) or 4 (straight moves only).

    Returns:
        A :class:`SearchResult`; ``found`` is False when the goal is unreachable.

    Raises:
        MapError: the grid is not a valid occupancy grid.
        QueryError: start or goal is out of bounds or blocked.
        ConfigError: unknown heuristic, a negative / non-finite weight, or a connectivity other
            than 4 or 8.
    """
    kind = HEURISTICS.get(heuristic)
    if kind is None:
        raise ConfigError(
            f"unknown heuristic {heuristic!r}; choose one of: {', '.join(sorted(HEURISTICS))}"
        )
    if not (weight >= 0.0 and math.isfinite(weight)):
        raise ConfigError(f"weight must be a finite number >= 0, got {weight!r}")
    need = diagonal_need(bool(corner_cutting), connectivity)
    arr = _checked_grid(grid)
    (sr, sc), (gr, gc) = _checked_query(arr, start, goal)
    found, path, length, explored = astar_core(arr, sr, sc, gr, gc, kind, float(weight), need)
    return SearchResult(
        found=found,
        path=tuple(map(tuple, path.tolist())),
        length=length,
        explored=explored,
    )


__all__ = [
    "BY_CELL",
    "BY_NODE",
    "EXHAUSTED",
    "FOUND",
    "HEURISTICS",
    "INT_FIELDS",
    "NEEDS_TERM",
    "NO_HOOK",
    "SearchResult",
    "astar",
    "astar_core",
    "best_first",
    "pad_grid",
    "search_core",
    "start_search",
    "trace",
]
