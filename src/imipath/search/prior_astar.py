"""The prior-guided A* engine of ImiPath_A* (spec §7): A* whose ``f`` adds a prior term per move.

``f'(n) = g(n) + weight * h(n) + term(a_n | state_m)``: ``m`` is the parent of ``n`` in the search
tree, ``a_n`` the move ``m -> n``, and ``term`` the fusion of the decision prior
(:mod:`imipath.prior.fusion`), read through the :class:`PriorTerms` hook (in practice the
:class:`~imipath.prior.cache.PriorCache` keyed on the observation at ``m``). The search is the
compiled core of :mod:`imipath.search.astar` run with its hook: the same heap and order (lower
``f``, then higher ``g``, then first in, first out); closed cells are never reopened and the goal
pop is not counted as an expansion. The planners that run it are in
:mod:`imipath.planners.imipath_astar`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from imipath.grid.core import Cell, diagonal_need
from imipath.grid.moves import NUM_MOVES
from imipath.search.astar import (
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
    h, w = grid.shape
    wp = w + 2
    blocked = pad_grid(np.ascontiguousarray(grid, dtype=np.bool_))
    gr, gc = goal[0] + 1, goal[1] + 1
    root = (start[0] + 1) * wp + start[1] + 1
    target = gr * wp + gc if 0 <= goal[0] < h and 0 <= goal[1] < w else -1
    need = diagonal_need(corner_cutting)
    ints = np.array(
        [wp, h, w, target, gr, gc, HEURISTICS[heuristic], need, border_exit, 1], dtype=np.int64
    )
    floats = np.array([weight, math.nan if accumulate is None else accumulate])
    g = np.full(blocked.shape[0], math.inf)
    parent = np.empty(blocked.shape[0], dtype=np.int8)
    st, heap, run = start_search(blocked, root, ints, floats, g)
    kids = np.empty((NUM_MOVES, 3), dtype=np.float64)
    term = np.zeros(NUM_MOVES, dtype=np.float64)

    def tree(node: int) -> list[Cell]:
        return [(r, c) for r, c in trace(parent, wp, root, node).tolist()]

    def observe(node: int) -> np.ndarray:
        if isinstance(state, CellState):  # no tree path to trace
            return state((node // wp - 1, node % wp - 1), [])
        path = tree(node)
        return state(path[-1], path)

    while True:
        heap, status = best_first(st, g, parent, heap, run, kids, term, ints, floats)
        if status != NEEDS_TERM:
            break
        obs = observe(int(run[3]))
        row = cache.get(obs)
        if row is None:
            batch = [obs]
            if lookahead > 1:
                live = _best_open(heap[: run[0]], st, g, lookahead - 1)
                batch += _new_states(live, lookahead - 1, cache, observe)
            row = cache.evaluate(batch)[0]
        term[:] = row
    found = status == FOUND
    path = tree(int(run[3])) if found else []
    return PriorSearchResult(found=found, path=tuple(path), explored=int(run[2]))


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
