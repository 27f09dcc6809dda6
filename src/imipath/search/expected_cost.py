"""Expected-cost search over the agent's seen map (ImiPath+, beyond the paper).

The agent knows some cells (seen free, seen blocked) and holds a blocked probability ``p`` for
every cell, ``(H, W)`` float (0 on seen free, 1 on seen blocked; an occupancy prior's output
elsewhere). Entering cell ``n`` by a move of length ``d`` (1 straight, sqrt(2) diagonal) costs

    ``d * c(n)``, ``c(n) = 1 + lam * r(p(n))``,

with ``r`` a risk function of :data:`RISKS` (``r(0) = 0``; plus a tie-break of
:data:`UNKNOWN_TIE` on unknown cells), and ``c = inf`` on seen-blocked
cells and on cells with ``p >= 1``. A diagonal move is refused when a side cell it passes is
impassable (``c = inf``), the corner rule of :mod:`imipath.grid.core` read on that belief.

:func:`cell_costs` builds the dense ``c`` array in one vectorised call; :func:`expected_astar`
runs one compiled A* (octile heuristic: admissible and consistent, since ``c >= 1``) from the
agent to the goal over it, with no callback into Python. Its ends:

- ``p = 0`` at every unknown cell: unknown = free, the freespace assumption; the search is the
  optimistic plan of A*_Local's ``seen`` recovery (and of D* Lite).
- ``p`` = the true map: unknown blocked cells are impassable and unknown free cells cost what
  seen free ones do, so the plan is a shortest path on the true map.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from imipath.errors import ConfigError
from imipath.grid.core import Cell, diagonal_need
from imipath.grid.moves import DIAGONAL, MOVE_COST, MOVES
from imipath.search.astar import _pop, _push, _with_room, trace

RISKS: tuple[str, ...] = ("odds", "log")
"""Risk functions ``r(p)``: ``"odds"`` = ``p / (1 - p)``, ``"log"`` = ``-log(1 - p)``; both
capped at :data:`RISK_CAP`."""

RISK_CAP = 1e4
"""Largest ``r(p)`` below ``p = 1`` (``p >= 1`` is impassable)."""

UNKNOWN_TIE = 1e-6
"""Added to ``c`` on every unknown cell: between routes of equal expected cost the search takes
the one over seen cells. Far below the gap between two distinct path lengths of maps of a few
hundred cells a side (``|a + b sqrt(2)|``, ``a, b`` integers, is at least ~``1e-3`` there), so it
never makes a longer route win; it only breaks ties. Measured on the validation instances, the
freespace planner (``p = 0``) is 1.006x A*_Local's length without it, 1.0015x with it."""

_DR = np.ascontiguousarray(MOVES[:, 0])
_DC = np.ascontiguousarray(MOVES[:, 1])
_COST = np.ascontiguousarray(MOVE_COST)
_DIAG = np.ascontiguousarray(DIAGONAL)
_SQRT2_M1 = math.sqrt(2.0) - 1.0


def risk(p: np.ndarray, kind: str = "odds") -> np.ndarray:
    """``r(p)`` of :data:`RISKS`, float64 like ``p``, in ``[0, RISK_CAP]`` (``inf`` at ``p >= 1``).

    Raises:
        ConfigError: an unknown ``kind``.
    """
    q = np.clip(np.asarray(p, dtype=np.float64), 0.0, 1.0)
    with np.errstate(divide="ignore"):
        if kind == "odds":
            out = q / (1.0 - q)
        elif kind == "log":
            out = -np.log1p(-q)
        else:
            raise ConfigError(f"risk must be one of {', '.join(RISKS)}; got {kind!r}")
    out = np.minimum(out, RISK_CAP)
    out[q >= 1.0] = np.inf
    return out


def cell_costs(
    known: np.ndarray,
    blocked: np.ndarray,
    p: np.ndarray | None,
    *,
    lam: float = 1.0,
    kind: str = "odds",
    tie: float = UNKNOWN_TIE,
) -> np.ndarray:
    """The per-cell cost factor ``c`` (module docstring), ``(H, W)`` float64.

    Args:
        known: ``(H, W)`` bool, cells seen.
        blocked: ``(H, W)`` bool, cells seen blocked (read where ``known``).
        p: ``(H, W)`` blocked probability of the unknown cells (other cells are ignored);
            ``None`` = 0 everywhere (the freespace assumption).
        lam: weight of the risk, ``>= 0``.
        kind: one of :data:`RISKS`.
        tie: added on the unknown cells (:data:`UNKNOWN_TIE`).
    """
    seen_blocked = known & blocked
    if p is None or lam == 0.0:
        c = np.ones(known.shape, dtype=np.float64)
    else:
        c = 1.0 + lam * risk(p, kind)
        c[known] = 1.0
    c[~known] += tie
    c[seen_blocked] = np.inf
    return c


@njit(cache=True, inline="always")
def _octile(r: int, c: int, gr: int, gc: int) -> float:
    dr = abs(r - gr)
    dc = abs(c - gc)
    if dr < dc:
        return dc + _SQRT2_M1 * dr
    return dr + _SQRT2_M1 * dc


@njit(cache=True)
def expected_astar_core(
    cost: np.ndarray, start: int, goal: int, need: int
) -> tuple[bool, np.ndarray, float, int]:
    """A* over a cost field: ``(found, path (L, 2) int64, cost, explored)``.

    Args:
        cost: ``(H, W)`` float64 cell factors ``c`` (``inf`` = impassable).
        start: flat index ``row * W + col`` of the start.
        goal: flat index of the goal.
        need: the move rule, :func:`~imipath.grid.core.diagonal_need` (0: 4-connected; a
            diagonal past two impassable sides is always refused). The octile heuristic stays
            admissible at 4-connectivity.
    """
    h, w = cost.shape
    wp = w + 2
    n = (h + 2) * wp
    c = np.full(n, np.inf)
    for r in range(h):
        for col in range(w):
            c[(r + 1) * wp + col + 1] = cost[r, col]
    off = np.empty(8, dtype=np.int64)
    for k in range(8):
        off[k] = _DR[k] * wp + _DC[k]
    s = (start // w + 1) * wp + start % w + 1
    t = (goal // w + 1) * wp + goal % w + 1
    tr, tc = t // wp, t % wp
    g = np.full(n, np.inf)
    closed = np.zeros(n, dtype=np.bool_)
    parent = np.empty(n, dtype=np.int8)
    heap = np.empty((256, 4), dtype=np.float64)
    size = 1
    counter = 1.0
    g[s] = 0.0
    heap[0, 0] = _octile(s // wp, s % wp, tr, tc)
    heap[0, 1] = 0.0
    heap[0, 2] = 0.0
    heap[0, 3] = s
    explored = 0
    while size > 0:
        node = _pop(heap, size)
        size -= 1
        if closed[node]:
            continue
        closed[node] = True
        if node == t:
            path = trace(parent, wp, s, t)
            return True, path, g[t], explored
        explored += 1
        for k in range(8):
            nb = node + off[k]
            if closed[nb] or c[nb] == np.inf:
                continue
            if _DIAG[k]:
                sides = int(c[node + _DR[k] * wp] == np.inf) + int(c[node + _DC[k]] == np.inf)
                if sides >= need:
                    continue
            g_new = g[node] + _COST[k] * c[nb]
            if g_new >= g[nb]:
                continue
            g[nb] = g_new
            parent[nb] = k
            heap = _with_room(heap, size)
            nr = nb // wp
            _push(heap, size, g_new + _octile(nr, nb - nr * wp, tr, tc), g_new, counter, nb)
            size += 1
            counter += 1.0
    return False, np.empty((0, 2), dtype=np.int64), np.inf, explored


def expected_astar(
    cost: np.ndarray,
    start: Cell,
    goal: Cell,
    *,
    corner_cutting: bool = False,
    connectivity: int = 8,
) -> tuple[tuple[Cell, ...], float, int]:
    """The least expected-cost path from ``start`` to ``goal`` over ``cost`` (:func:`cell_costs`).

    Returns:
        ``(path, cost, explored)``: map cells from ``start`` to ``goal`` inclusive (empty when
        every route is impassable), its summed ``d * c``, and the cells expanded.
    """
    arr = np.ascontiguousarray(cost, dtype=np.float64)
    w = arr.shape[1]
    found, path, total, explored = expected_astar_core(
        arr,
        start[0] * w + start[1],
        goal[0] * w + goal[1],
        diagonal_need(corner_cutting, connectivity),
    )
    if not found:
        return (), math.inf, int(explored)
    return tuple(map(tuple, path.tolist())), float(total), int(explored)


__all__ = [
    "RISKS",
    "RISK_CAP",
    "UNKNOWN_TIE",
    "cell_costs",
    "expected_astar",
    "expected_astar_core",
    "risk",
]
