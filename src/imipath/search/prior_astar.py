"""The prior-guided A* engine of ImiPath_A* (spec §7): A* whose ``f`` adds a prior term per move.

``f'(n) = g(n) + weight * h(n) + term(a_n | state_m)``: ``m`` is the parent of ``n`` in the search
tree, ``a_n`` the move ``m -> n``, and ``term`` the fusion of the decision prior
(:mod:`imipath.prior.fusion`), read through the :class:`PriorTerms` hook (in practice the
:class:`~imipath.prior.cache.PriorCache` keyed on the observation at ``m``). The open list orders
entries as the compiled core of :mod:`imipath.search.astar` does (lower ``f``, then higher ``g``,
then first in, first out); closed cells are never reopened and the goal pop is not counted as an
expansion. The planners that run it are in :mod:`imipath.planners.imipath_astar`.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from imipath.grid.core import Cell
from imipath.grid.moves import DIAGONAL, MOVE_COST, MOVES, NUM_MOVES

_SQRT2_M1 = math.sqrt(2.0) - 1.0
_DR = [int(v) for v in MOVES[:, 0]]
_DC = [int(v) for v in MOVES[:, 1]]
_COST = [float(v) for v in MOVE_COST]
_DIAG = [bool(v) for v in DIAGONAL]

StateFn = Callable[[Cell, list[Cell]], np.ndarray]
"""``state(m, tree_path)`` -> the ``(4, W, W)`` observation at ``m``; ``tree_path`` runs from
the root to ``m`` inclusive, in the coordinates of the searched grid."""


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
        expansions: cells popped and expanded (the goal pop is not counted).
    """

    found: bool
    path: tuple[Cell, ...]
    expansions: int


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
    st = bytearray(b"\x01" * ((h + 2) * wp))  # 0 free and open, 1 blocked, 2 closed
    for r in range(h):
        base = (r + 1) * wp + 1
        st[base : base + w] = grid[r].astype(np.uint8).tobytes()
    # per move: (index, offset, cost, side offsets); a diagonal is refused when at least `need`
    # of its two orthogonal side cells are blocked (the corner rule of imipath.grid.core)
    steps = [
        (k, _DR[k] * wp + _DC[k], _COST[k], _DR[k] * wp, _DC[k], _DIAG[k]) for k in range(NUM_MOVES)
    ]
    need = 2 if corner_cutting else 1
    octile = heuristic == "octile"
    gr, gc = goal[0] + 1, goal[1] + 1
    root = (start[0] + 1) * wp + start[1] + 1
    target = gr * wp + gc if 0 <= goal[0] < h and 0 <= goal[1] < w else -1

    def on_border(node: int) -> bool:
        r, c = divmod(node, wp)
        return r in (1, h) or c in (1, w)

    inf = math.inf
    g: dict[int, float] = {root: 0.0}
    parent: dict[int, int] = {}

    def hval(node: int) -> float:
        dr = abs(node // wp - gr)
        dc = abs(node % wp - gc)
        if not octile:
            return weight * (dr + dc)
        if dr < dc:
            return weight * (dc + _SQRT2_M1 * dr)
        return weight * (dr + _SQRT2_M1 * dc)

    def tree(node: int) -> list[Cell]:
        cells = []
        while True:
            r = node // wp
            cells.append((r - 1, node - r * wp - 1))
            if node == root:
                break
            node = parent[node]
        cells.reverse()
        return cells

    heap: list[tuple[float, float, int, int]] = [(hval(root), -0.0, 0, root)]
    counter = 1
    expansions = 0
    while heap:
        _, _, _, node = heapq.heappop(heap)
        if st[node] == 2:
            continue
        st[node] = 2
        if node == target or (border_exit and on_border(node)):
            return PriorSearchResult(found=True, path=tuple(tree(node)), expansions=expansions)
        expansions += 1
        g_node = g[node]
        children = []
        for k, step, cost, side_r, side_c, diag in steps:
            nb = node + step
            if st[nb] or (diag and (st[node + side_r] == 1) + (st[node + side_c] == 1) >= need):
                continue
            g_new = g_node + cost
            if g_new < g.get(nb, inf):
                children.append((k, nb, g_new))
        if not children:
            continue
        path = tree(node)
        obs = state(path[-1], path)
        term = cache.get(obs)
        if term is None:
            batch = [obs]
            if lookahead > 1:
                batch += _open_states(heap, st, g, lookahead - 1, cache, tree, state)
            term = cache.evaluate(batch)[0]
        for k, nb, g_new in children:
            if accumulate is not None:  # the term joins the path cost: g' = g + sum of terms
                g_new += term[k] + accumulate
                if g_new >= g.get(nb, inf):
                    continue
                f_new = g_new + hval(nb)
            else:
                f_new = g_new + hval(nb) + term[k]
            g[nb] = g_new
            parent[nb] = node
            heapq.heappush(heap, (f_new, -g_new, counter, nb))
            counter += 1
    return PriorSearchResult(found=False, path=(), expansions=expansions)


def _open_states(
    heap: list[tuple[float, float, int, int]],
    st: bytearray,
    g: dict[int, float],
    count: int,
    cache: PriorTerms,
    tree: Callable[[int], list[Cell]],
    state: StateFn,
) -> list[np.ndarray]:
    """Observations of up to ``count`` best live open entries not in the cache yet."""
    out: list[np.ndarray] = []
    for _, neg_g, _, nb in heapq.nsmallest(4 * count, heap):
        if st[nb] == 2 or -neg_g != g[nb]:
            continue  # closed, or a stale entry
        path = tree(nb)
        obs = state(path[-1], path)
        if not cache.peek(obs):
            out.append(obs)
            if len(out) == count:
                break
    return out
