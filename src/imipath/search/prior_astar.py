"""The prior-guided A* engine of ImiPath_A* (spec §7): A* whose ``f`` adds a prior term per move.

``f'(n) = g(n) + weight * h(n) + term(a_n | state_m)``: ``m`` is the parent of ``n`` in the search
tree, ``a_n`` the move ``m -> n``, and ``term`` the fusion of the decision prior
(:mod:`imipath.prior.fusion`). The search is the compiled core of :mod:`imipath.search.astar`
run with one of its two hooks: the same heap and order (lower ``f``, then higher ``g``, then
first in, first out); closed cells are never reopened and the goal pop is not counted as an
expansion.

- :func:`prior_astar`: the term of the state at ``m``, read through the :class:`PriorTerms`
  hook (in practice the :class:`~imipath.prior.cache.PriorCache` keyed on the observation at
  ``m``), one stop of the compiled loop per expanded node: the paper's rule, whose state holds
  the tree path (:mod:`imipath.planners.imipath_astar`).
- :func:`cell_astar`: the term depends on the map cell ``m`` only (a dense prior such as the
  plus planners' field), read by the compiled loop from the arrays of a :class:`CellTerms`; it
  stops only to have a block of rows filled, never per node
  (:mod:`imipath.planners.imipath_plus`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numpy as np

from imipath.grid.core import Cell, diagonal_need
from imipath.grid.moves import NUM_MOVES
from imipath.search.astar import (
    BY_CELL,
    BY_NODE,
    FOUND,
    HEURISTICS,
    NEEDS_TERM,
    best_first,
    pad_grid,
    start_search,
    trace,
)

StateFn = Callable[[Cell, list[Cell]], np.ndarray]
"""``state(m, tree_path)`` -> the ``(4, W, W)`` observation at ``m``; ``tree_path`` runs from
the root to ``m`` inclusive, in the coordinates of the searched grid."""


class CellState:
    """``state_m`` as the cell ``m`` itself, ``(2,)`` int64, shifted by ``origin`` (the map
    cell of the searched grid's ``(0, 0)``): what a prior that reads phi by cell needs. It
    reads no tree path, so the search builds it without tracing one.

    Args:
        origin: the map cell ``(row, col)`` of the searched grid's cell ``(0, 0)``.
    """

    def __init__(self, origin: Cell) -> None:
        self.origin = origin

    def __call__(self, cell: Cell, path: list[Cell]) -> np.ndarray:
        del path
        return np.array([cell[0] + self.origin[0], cell[1] + self.origin[1]], dtype=np.int64)


class PriorTerms(Protocol):
    """The search's hook for the prior term: per-move rows ``(8,)`` of an observation's term."""

    def get(self, obs: np.ndarray) -> tuple[float, ...] | None:
        """The stored row of ``obs`` ``(4, W, W)``, or ``None`` when it must be evaluated."""
        ...

    def peek(self, obs: np.ndarray) -> bool:
        """Whether ``obs`` is stored (a look-ahead asks before batching it)."""
        ...

    def evaluate(self, batch: Sequence[np.ndarray]) -> list[tuple[float, ...]]:
        """The rows of ``batch``, in one prior call."""
        ...


class CellTerms(Protocol):
    """The hook of :func:`cell_astar`: per-move rows by map cell, as arrays the compiled search
    reads, filled a block at a time on demand."""

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """``(rows, ready)`` of now, C-contiguous: ``(H, W, 8)`` float64, the terms per move of
        every map cell; ``(H, W)`` bool, where they are filled."""
        ...

    def fill(self, cell: Cell) -> None:
        """Fill the rows of the block holding the map cell ``cell`` (and ``ready`` there)."""
        ...


@dataclass(frozen=True, kw_only=True, slots=True)
class PriorSearchResult:
    """One prior-guided search.

    Attributes:
        found: the goal was reached.
        path: cells from start to goal inclusive, coordinates of the searched grid; empty when
            not found.
        explored: cells popped and expanded (the goal pop is not counted).
    """

    found: bool
    path: tuple[Cell, ...]
    explored: int


class _Rule(NamedTuple):
    """The options the two searches share (see :func:`prior_astar`)."""

    heuristic: str
    weight: float
    corner_cutting: bool
    border_exit: bool
    accumulate: float | None


class _Search:
    """One search's arrays for :func:`best_first` (padded flat grid, see
    :mod:`imipath.search.astar`), from ``start`` to ``goal`` in the grid's coordinates; by cell
    (``hook``), ``origin`` is the map cell of the grid's ``(0, 0)`` on a map ``map_width`` wide."""

    def __init__(
        self,
        grid: np.ndarray,
        start: Cell,
        goal: Cell,
        rule: _Rule,
        hook: int,
        origin: Cell = (0, 0),
        map_width: int = 0,
    ) -> None:
        heuristic, weight, corner_cutting, border_exit, accumulate = rule
        h, w = grid.shape
        self.wp = wp = w + 2
        blocked = pad_grid(np.ascontiguousarray(grid, dtype=np.bool_))
        gr, gc = goal[0] + 1, goal[1] + 1
        self.root = (start[0] + 1) * wp + start[1] + 1
        target = gr * wp + gc if 0 <= goal[0] < h and 0 <= goal[1] < w else -1
        code = HEURISTICS[heuristic]
        need = diagonal_need(corner_cutting)
        self.ints = np.array(
            [wp, h, w, target, gr, gc, code, need, border_exit, hook, *origin, map_width],
            dtype=np.int64,
        )
        self.floats = np.array([weight, math.nan if accumulate is None else accumulate])
        self.g = np.full(blocked.shape[0], math.inf)
        self.parent = np.empty(blocked.shape[0], dtype=np.int8)
        self.state, self.heap, self.run = start_search(
            blocked, self.root, self.ints, self.floats, self.g
        )
        self.kids = np.empty((NUM_MOVES, 3), dtype=np.float64)

    def resume(self, terms: np.ndarray, ready: np.ndarray) -> int:
        """Run the compiled loop to its next stop; the status (:data:`NEEDS_TERM`...)."""
        self.heap, status = best_first(
            self.state,
            self.g,
            self.parent,
            self.heap,
            self.run,
            self.kids,
            terms,
            ready,
            self.ints,
            self.floats,
        )
        return int(status)

    def tree(self, node: int) -> list[Cell]:
        """The tree path from the root to ``node``, grid coordinates."""
        return [(r, c) for r, c in trace(self.parent, self.wp, self.root, node).tolist()]

    def result(self, status: int) -> PriorSearchResult:
        found = status == FOUND
        path = self.tree(int(self.run[3])) if found else []
        return PriorSearchResult(found=found, path=tuple(path), explored=int(self.run[2]))


def prior_astar(
    grid: np.ndarray,
    start: Cell,
    goal: Cell,
    *,
    state: StateFn,
    cache: PriorTerms,
    heuristic: str,
    weight: float,
    corner_cutting: bool = False,
    lookahead: int = 1,
    border_exit: bool = False,
    accumulate: float | None = None,
) -> PriorSearchResult:
    """A* whose ``f`` adds the cached prior row of the parent's state (see the module docstring).

    Args:
        grid: ``(H, W)`` bool, True = blocked (a window or the full map).
        start: root cell, free.
        goal: target cell, free.
        state: builds the observation at an expanded cell from its tree path.
        cache: prior memo whose rows are the fusion terms per move.
        heuristic: ``"manhattan"`` or ``"octile"``.
        weight: factor on the heuristic (``rho``).
        corner_cutting: the corner rule of :mod:`imipath.grid.core`.
        lookahead: on a cache miss, evaluate up to ``lookahead - 1`` of the best open entries in
            the same prior call.
        border_exit: the search also ends at the first popped cell on the grid's border; ``goal``
            may then lie outside the grid (the heuristic is measured to it all the same).
        accumulate: ``None`` (the paper: the term shifts the node's own ``f`` only) or the
            constant that makes the cached (shifted) rows non-negative: each move's term is then
            added to the path cost, so a node carries the sum of the terms along its tree path
            (``g'(n) = g(n) + sum of terms``, ``f' = g' + rho * h``; beyond the paper).

    Returns:
        A :class:`PriorSearchResult`.
    """
    rule = _Rule(heuristic, weight, corner_cutting, border_exit, accumulate)
    search = _Search(grid, start, goal, rule, BY_NODE)
    wp = search.wp
    terms = np.zeros((1, NUM_MOVES), dtype=np.float64)
    ready = np.zeros(1, dtype=np.bool_)

    def observe(node: int) -> np.ndarray:
        if isinstance(state, CellState):  # no tree path to trace
            return state((node // wp - 1, node % wp - 1), [])
        path = search.tree(node)
        return state(path[-1], path)

    while (status := search.resume(terms, ready)) == NEEDS_TERM:
        obs = observe(int(search.run[3]))
        row = cache.get(obs)
        if row is None:
            batch = [obs]
            if lookahead > 1:
                open_list = search.heap[: search.run[0]]
                live = _best_open(open_list, search.state, search.g, lookahead - 1)
                batch += _new_states(live, lookahead - 1, cache, observe)
            row = cache.evaluate(batch)[0]
        terms[0] = row
    return search.result(status)


def cell_astar(
    grid: np.ndarray,
    start: Cell,
    goal: Cell,
    *,
    terms: CellTerms,
    origin: Cell,
    heuristic: str,
    weight: float,
    corner_cutting: bool = False,
    border_exit: bool = False,
    accumulate: float | None = None,
) -> PriorSearchResult:
    """A* whose ``f`` adds the row of the parent's map cell in ``terms`` (module docstring): the
    compiled loop reads the rows itself and stops only where a block of them is missing.

    Args:
        grid: ``(H, W)`` bool, True = blocked (a window or the full map).
        start, goal: as for :func:`prior_astar`, grid coordinates.
        terms: the rows by map cell.
        origin: the map cell of the grid's ``(0, 0)``.
        heuristic, weight, corner_cutting, border_exit, accumulate: as for :func:`prior_astar`.

    Returns:
        A :class:`PriorSearchResult`.
    """
    rows, ready = terms.arrays()
    rule = _Rule(heuristic, weight, corner_cutting, border_exit, accumulate)
    search = _Search(grid, start, goal, rule, BY_CELL, origin, rows.shape[1])
    flat_rows, flat_ready = rows.reshape(-1, NUM_MOVES), ready.reshape(-1)  # views
    wp = search.wp
    while (status := search.resume(flat_rows, flat_ready)) == NEEDS_TERM:
        node = int(search.run[3])
        terms.fill((node // wp - 1 + origin[0], node % wp - 1 + origin[1]))
    return search.result(status)


def _best_open(open_list: np.ndarray, st: np.ndarray, g: np.ndarray, count: int) -> list[int]:
    """The live cells among the ``4 * count`` first entries of the open list ``(n, 4)``."""
    first = np.lexsort((open_list[:, 2], -open_list[:, 1], open_list[:, 0]))[: 4 * count]
    return [
        int(open_list[i, 3])
        for i in first
        if st[int(open_list[i, 3])] != 2 and open_list[i, 1] == g[int(open_list[i, 3])]
    ]


def _new_states(
    cells: list[int],
    count: int,
    cache: PriorTerms,
    observe: Callable[[int], np.ndarray],
) -> list[np.ndarray]:
    """Observations at up to ``count`` of ``cells``, in order, not in the cache yet."""
    out: list[np.ndarray] = []
    for nb in cells:
        obs = observe(nb)
        if not cache.peek(obs):
            out.append(obs)
            if len(out) == count:
                break
    return out
