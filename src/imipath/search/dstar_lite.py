"""D* Lite, compiled: the incremental search of :mod:`imipath.planners.dstar_lite`.

S. Koenig and M. Likhachev, "D* Lite", Proc. AAAI-02, pp. 476-483, 2002. This is the paper's
optimised version (its Figure 4): the search runs backwards from the goal, ``g`` and ``rhs``
hold the cost-to-goal estimates, ``U`` is the priority queue keyed by ``calculate_key``, and
``km`` lifts the keys already in ``U`` when the agent has moved, so the queue is never re-sorted.

The graph is a belief map (True = blocked; unknown cells count as free). Edges follow the grid
move rules (:func:`imipath.grid.core.move_allowed`): entering cell ``v`` by move ``k`` costs
``MOVE_COST[k] * cell_cost[v]`` (1 straight and sqrt(2) diagonal when ``cell_cost`` is all ones,
the default), no corner cutting by default; at ``connectivity=4`` every diagonal edge is absent
(infinite). ``cell_cost`` is the dense per-cell cost the A* core
reads too, so expected costs and priors plug in; it must be >= 1 so that the octile heuristic
stays consistent (octile is also consistent on a 4-connected grid, only less tight there).

When the belief or the cost of a cell ``x`` changes, the edges whose cost changes are every edge
into or out of ``x`` and, without corner cutting, the diagonal edges that pass beside ``x``; all of
them start at a cell of the 3x3 block around ``x``, so only those cells' edges are re-read.

State lives in flat arrays over the map padded by one blocked cell on each side (one index
addition per neighbour, no bounds checks); ``U`` is a binary heap of ``(k1, k2, s)`` rows with
lazy deletion, the live key of each vertex kept in ``key1``/``key2``/``queued``. Pops follow the
total order of ``(k1, k2, s)``, so the sequence of expansions does not depend on the heap's
layout: the result is the same as with Python's ``heapq`` on the same tuples.

Expansions are the vertices popped from ``U`` and processed (made consistent or
underconsistent-reset) in :meth:`DStarLiteSearch.compute_shortest_path`; pops that only lift a
stale key and lazily deleted entries are not counted.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from imipath.errors import ConfigError
from imipath.grid.core import Cell, diagonal_need
from imipath.grid.moves import DIAGONAL, MOVE_COST, MOVES, NUM_MOVES

__all__ = ["KEY_TOLERANCE", "DStarLiteSearch"]

INF = math.inf
_SQRT2_M1 = math.sqrt(2.0) - 1.0
_COST = np.ascontiguousarray(MOVE_COST, dtype=np.float64)
_DIAG = np.ascontiguousarray(DIAGONAL)
_NO_COST = np.ones((1, 1))
_NONE_PENDING = np.empty(0, dtype=np.int64)
_OPPOSITE = np.array(
    [int(np.flatnonzero((-MOVES[k] == MOVES).all(axis=1))[0]) for k in range(NUM_MOVES)]
)
"""``_OPPOSITE[k]``: the move back along move ``k`` (``c(s, u)`` is ``cost[s, _OPPOSITE[k]]``
for ``s = u + move k``)."""

KEY_TOLERANCE = 1e-7
"""Slack for comparing the k1 of two keys.

With unit cell costs every cost, heuristic value and ``km`` is a sum ``a + b * sqrt(2)`` with
integers ``a`` and ``b``. Two different such sums differ by ``|a - b * sqrt(2)| >=
1 / (|a| + |b| * sqrt(2))`` (because ``a**2 - 2 * b**2`` is a non-zero integer), i.e. by more than
``4e-5`` while the coefficients stay below ``10**4``, whereas float rounding leaves two equal sums
at most about ``1e-10`` apart on maps of a few hundred cells a side. Comparing k1 with this slack
is therefore exact, and it matters: the vertices of an optimal path tie in k1 with ``s_start`` and
must be expanded even when rounding puts their k1 a hair above it.
"""


@njit(cache=True, inline="always")
def _h(a: int, b: int, wp: int) -> float:
    """Octile distance between padded vertices ``a`` and ``b``."""
    dr = abs(a // wp - b // wp)
    dc = abs(a % wp - b % wp)
    return _SQRT2_M1 * dr + dc if dr < dc else _SQRT2_M1 * dc + dr


@njit(cache=True, inline="always")
def _key_le(a0: float, a1: float, a2: float, b0: float, b1: float, b2: float) -> bool:
    """Whether heap key ``(a0, a1, a2)`` comes at or before ``(b0, b1, b2)`` (lexicographic)."""
    return a0 < b0 or (a0 == b0 and (a1 < b1 or (a1 == b1 and a2 <= b2)))


@njit(cache=True, inline="always")
def _rows_le(heap: np.ndarray, a: int, b: int) -> bool:
    """Whether heap row ``a`` comes at or before row ``b``."""
    return _key_le(heap[a, 0], heap[a, 1], heap[a, 2], heap[b, 0], heap[b, 1], heap[b, 2])


@njit(cache=True, inline="always")
def _copy_row(heap: np.ndarray, dst: int, src: int) -> None:
    """Copy the key of heap row ``src`` into row ``dst``."""
    heap[dst, 0], heap[dst, 1], heap[dst, 2] = heap[src, 0], heap[src, 1], heap[src, 2]


@njit(cache=True)
def _best_rhs(u: int, cost: np.ndarray, g: np.ndarray, off: np.ndarray) -> float:
    """``min over successors s' of c(u, s') + g(s')``."""
    best = INF
    for k in range(off.shape[0]):
        c = cost[u, k]
        if c != INF:
            v = c + g[u + off[k]]
            if v < best:
                best = v
    return best


TIES = ("order", "goal")
"""How the next move is chosen among moves of equal ``c(u, s') + g(s')``: ``"order"`` the first
in :data:`~imipath.grid.moves.MOVES` order (the default), ``"goal"`` the one whose cell lies
nearest the goal in straight-line distance (within :data:`TIE_TOLERANCE`)."""

TIE_TOLERANCE = 1e-9
"""Relative tolerance under which two values of ``c + g`` are equal (``tie="goal"`` only)."""


@njit(cache=True)
def _best_move(u: int, cost: np.ndarray, g: np.ndarray, off: np.ndarray, goal: int, wp: int) -> int:
    """The move minimising ``c(u, s') + g(s')``; -1 if none. Ties: the first in move order when
    ``goal < 0``, else the successor nearest the vertex ``goal`` (Euclidean, flat layout of row
    width ``wp``)."""
    best, best_k, best_d = INF, -1, INF
    for k in range(off.shape[0]):
        c = cost[u, k]
        if c == INF:
            continue
        s = u + off[k]
        v = c + g[s]
        if goal < 0:
            if v < best:
                best, best_k = v, k
            continue
        dr, dc = s // wp - goal // wp, s % wp - goal % wp
        d = float(dr * dr + dc * dc)
        tol = TIE_TOLERANCE * max(1.0, abs(best)) if best != INF else 0.0
        if v < best - tol or (v <= best + tol and d < best_d):
            best, best_k, best_d = min(best, v), k, d
    return best_k


@njit(cache=True)
def _compute_shortest_path(
    g: np.ndarray, rhs: np.ndarray, cost: np.ndarray, off: np.ndarray, key1: np.ndarray,
    key2: np.ndarray, queued: np.ndarray, heap: np.ndarray, size: np.ndarray,
    pending: np.ndarray, s_start: int, s_goal: int, km: float, wp: int, tol: float,
) -> tuple[int, np.ndarray]:  # fmt: skip
    """The paper's ComputeShortestPath, after ``UpdateVertex`` of the ``pending`` vertices;
    returns ``(expanded, heap)``.

    Written as one loop with the heap's one push and one pop inline: a call per vertex into a
    helper that takes the state arrays costs more than the vertex (numba keeps the arrays'
    reference counts at every such call)."""
    n_off = off.shape[0]
    todo = np.empty(max(pending.shape[0], n_off + 1), dtype=np.int64)
    todo[: pending.shape[0]] = pending
    n_todo = pending.shape[0]
    expanded = 0
    while True:
        for i in range(n_todo):  # UpdateVertex: queue u with a fresh key iff inconsistent
            u = todo[i]
            if g[u] == rhs[u]:
                queued[u] = False
                continue
            m = g[u] if g[u] < rhs[u] else rhs[u]
            k1 = m + _h(s_start, u, wp) + km
            if queued[u] and key1[u] == k1 and key2[u] == m:
                continue  # its live entry is already in U (a copy would pop the same way)
            key1[u], key2[u], queued[u] = k1, m, True
            n = size[0]
            if n == heap.shape[0]:
                bigger = np.empty((2 * n, 3))
                bigger[:n] = heap
                heap = bigger
            j = n
            while j > 0:  # sift up
                parent = (j - 1) // 2
                if _key_le(heap[parent, 0], heap[parent, 1], heap[parent, 2], k1, m, u):
                    break
                _copy_row(heap, j, parent)
                j = parent
            heap[j, 0], heap[j, 1], heap[j, 2] = k1, m, u
            size[0] = n + 1
        n_todo = 0
        u = -1
        while size[0] > 0:  # the live minimum of U (stale entries are dropped)
            k1, m, top = heap[0, 0], heap[0, 1], int(heap[0, 2])
            live = queued[top] and key1[top] == k1 and key2[top] == m
            if live:
                m_start = g[s_start] if g[s_start] < rhs[s_start] else rhs[s_start]
                # "U.TopKey() < CalculateKey(s_start)", ties in k1 counted as less (KEY_TOLERANCE).
                if k1 > m_start + km + tol and not rhs[s_start] > g[s_start]:
                    break
            n = size[0] - 1  # pop: move the last row down from the root
            size[0] = n
            x0, x1, x2 = heap[n, 0], heap[n, 1], heap[n, 2]
            j = 0
            while True:
                c = 2 * j + 1
                if c >= n:
                    break
                if c + 1 < n and not _rows_le(heap, c, c + 1):
                    c += 1
                if _key_le(x0, x1, x2, heap[c, 0], heap[c, 1], heap[c, 2]):
                    break
                _copy_row(heap, j, c)
                j = c
            heap[j, 0], heap[j, 1], heap[j, 2] = x0, x1, x2
            if live:
                u = top
                break
        if u < 0:
            break
        queued[u] = False
        m = g[u] if g[u] < rhs[u] else rhs[u]
        if m + _h(s_start, u, wp) + km > k1 + tol:  # k_old < k_new: stale after a move, lift it
            todo[0] = u
            n_todo = 1
            continue
        expanded += 1
        # The predecessors s of u are its neighbours with an edge s -> u, of cost c(s, u).
        if g[u] > rhs[u]:  # overconsistent: settle g(u) and relax the predecessors
            g[u] = rhs[u]
            g_u = g[u]
            for k in range(n_off):
                s = u + off[k]
                c = cost[s, _OPPOSITE[k]]
                if c != INF:
                    if s != s_goal and c + g_u < rhs[s]:
                        rhs[s] = c + g_u
                    todo[n_todo] = s
                    n_todo += 1
        else:  # underconsistent: reset g(u); repair the vertices that leaned on it
            g_old = g[u]
            g[u] = INF
            for k in range(n_off):
                s = u + off[k]
                c = cost[s, _OPPOSITE[k]]
                if c != INF:
                    if s != s_goal and rhs[s] == c + g_old:  # rhs(s) = min c(s, s') + g(s')
                        best = INF
                        for k2 in range(n_off):
                            if cost[s, k2] != INF and cost[s, k2] + g[s + off[k2]] < best:
                                best = cost[s, k2] + g[s + off[k2]]
                        rhs[s] = best
                    todo[n_todo] = s
                    n_todo += 1
            todo[n_todo] = u  # the "{u}" of Pred(u) + {u}; rhs(u) is unchanged
            n_todo += 1
    return expanded, heap


@njit(cache=True)
def _row_costs(
    cost: np.ndarray, u: int, blocked: np.ndarray, weight: np.ndarray, off: np.ndarray,
    side_a: np.ndarray, side_b: np.ndarray, need: int,
) -> None:  # fmt: skip
    """Write ``cost[u, k] = c(u, u + move k)`` for every move (inf = not allowed on the belief).

    A diagonal is refused when ``need`` or more of its sides are blocked
    (:func:`~imipath.grid.core.diagonal_need`; 0 refuses all). One call per vertex: a call per
    edge costs more than the edge."""
    for k in range(off.shape[0]):
        v = u + off[k]
        out = INF
        if not (blocked[u] or blocked[v]):
            sides = int(blocked[u + side_a[k]]) + int(blocked[u + side_b[k]])
            if not _DIAG[k] or sides < need:
                out = _COST[k] * weight[v]
        cost[u, k] = out


@njit(cache=True)
def _fill_costs(
    cost: np.ndarray, blocked: np.ndarray, weight: np.ndarray, off: np.ndarray,
    side_a: np.ndarray, side_b: np.ndarray, need: int, h: int, w: int,
) -> None:  # fmt: skip
    """Every interior vertex's out-edge costs (the padding keeps its inf rows)."""
    wp = w + 2
    for r in range(1, h + 1):
        for c in range(1, w + 1):
            _row_costs(cost, r * wp + c, blocked, weight, off, side_a, side_b, need)


@njit(cache=True)
def _changed_cells(
    blocked: np.ndarray, weight: np.ndarray, belief: np.ndarray, cell_cost: np.ndarray,
    use_cost: bool, wp: int, r0: int, r1: int, c0: int, c1: int,
) -> np.ndarray:  # fmt: skip
    """Map cells of rows ``r0:r1``, columns ``c0:c1`` whose belief (or, with ``use_cost``, cost)
    differs from the search's, row-major, as padded indices; the search's copies are updated on
    the way."""
    out = np.empty((r1 - r0) * (c1 - c0), dtype=np.int64)
    n = 0
    for r in range(r0, r1):
        for c in range(c0, c1):
            s = (r + 1) * wp + c + 1
            if blocked[s] != belief[r, c] or (use_cost and weight[s] != cell_cost[r, c]):
                blocked[s] = belief[r, c]
                if use_cost:
                    weight[s] = cell_cost[r, c]
                out[n] = s
                n += 1
    return out[:n]


@njit(cache=True)
def _repair(
    changed: np.ndarray, cost: np.ndarray, blocked: np.ndarray, weight: np.ndarray,
    off: np.ndarray, side_a: np.ndarray, side_b: np.ndarray, need: int,
    g: np.ndarray, rhs: np.ndarray, s_goal: int, h: int, w: int, mark: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """Re-read the out-edges of the 3x3 blocks around ``changed`` and repair ``rhs`` of every
    vertex whose out-edges changed (the paper's main loop); returns those vertices, whose
    ``UpdateVertex`` the next :func:`_compute_shortest_path` runs first. ``mark`` is an
    all-False scratch array over the vertices, all False again on return."""
    wp = w + 2
    area = np.empty(9 * changed.shape[0], dtype=np.int64)
    n = 0
    for s in changed:
        r0, c0 = s // wp - 1, s % wp - 1
        for r in range(max(r0 - 1, 0), min(r0 + 1, h - 1) + 1):
            for c in range(max(c0 - 1, 0), min(c0 + 1, w - 1) + 1):
                v = (r + 1) * wp + c + 1
                if not mark[v]:
                    mark[v] = True
                    area[n] = v
                    n += 1
    area = np.sort(area[:n])
    mark[area] = False
    old = np.empty(off.shape[0])
    dirty = np.empty(n, dtype=np.int64)
    n_dirty = 0
    for u in area:
        old[:] = cost[u]
        _row_costs(cost, u, blocked, weight, off, side_a, side_b, need)
        new = cost[u]
        differs = False
        for k in range(off.shape[0]):
            differs = differs or old[k] != new[k]
        if not differs:
            continue
        if u != s_goal:
            # The paper repairs rhs(u) edge by edge; u's costs are all updated already, so one
            # exact recomputation covers every edge once any raised edge was u's best.
            raised = False
            for k in range(off.shape[0]):
                if old[k] < new[k] and rhs[u] == old[k] + g[u + off[k]]:
                    raised = True
            if raised:
                rhs[u] = _best_rhs(u, cost, g, off)
            else:
                for k in range(off.shape[0]):
                    if old[k] > new[k]:
                        v = new[k] + g[u + off[k]]
                        if v < rhs[u]:
                            rhs[u] = v
        dirty[n_dirty] = u
        n_dirty += 1
    return dirty[:n_dirty]


class DStarLiteSearch:
    """The incremental search state of one episode.

    Args:
        belief: ``(H, W)`` bool, True = blocked as far as the agent knows (unknown = free).
        start: the agent's cell ``(row, col)``; must be free in ``belief``.
        goal: the goal cell ``(row, col)``; must be free in ``belief``.
        corner_cutting: the grid's corner rule (see :mod:`imipath.grid.core`).
        connectivity: 8 (default) or 4 (no diagonal edges).
        cell_cost: ``(H, W)`` float, the cost factor of entering each cell (finite, >= 1);
            ``None`` = all ones (the grid's own step costs).
        tie: how :meth:`next_move` breaks ties, one of :data:`TIES`.

    Attributes:
        g: ``((H + 2) * (W + 2),)`` float64, the cost-to-goal estimates (padded flat layout).
        rhs: same shape, the one-step lookahead values ``min_s' c(s, s') + g(s')``.
        km: the key modifier (sum of the heuristic distances moved between replans).
        s_start: the agent's vertex; ``s_last``: the vertex at the last edge-cost change.
        explored: vertices expanded so far, over all calls.

    Raises:
        ConfigError: when ``cell_cost`` has the wrong shape or a value below 1 or not finite, or
            ``tie`` is not one of :data:`TIES`.
    """

    def __init__(
        self,
        belief: np.ndarray,
        start: Cell,
        goal: Cell,
        *,
        corner_cutting: bool = False,
        connectivity: int = 8,
        cell_cost: np.ndarray | None = None,
        tie: str = "order",
    ) -> None:
        if tie not in TIES:
            raise ConfigError(f"tie must be one of {', '.join(TIES)}, got {tie!r}")
        h, w = belief.shape
        self.shape = (int(h), int(w))
        self.corner_cutting = bool(corner_cutting)
        self._need = diagonal_need(self.corner_cutting, connectivity)
        self._wp = wp = w + 2
        n = (h + 2) * wp
        padded = np.ones((h + 2, wp), dtype=np.bool_)
        padded[1:-1, 1:-1] = belief
        self._blocked = padded.reshape(-1)
        self._weight = np.ones(n)
        self._weight.reshape(h + 2, wp)[1:-1, 1:-1] = self._check_cost(cell_cost)
        self._off = (MOVES[:, 0] * wp + MOVES[:, 1]).astype(np.int64)
        self._side_a = np.where(DIAGONAL, MOVES[:, 0] * wp, 0).astype(np.int64)
        self._side_b = np.where(DIAGONAL, MOVES[:, 1], 0).astype(np.int64)
        self._cost = np.full((n, NUM_MOVES), INF)
        _fill_costs(self._cost, self._blocked, self._weight, *self._edges(), h, w)
        self.g = np.full(n, INF)
        self.rhs = np.full(n, INF)
        self._key1 = np.zeros(n)
        self._key2 = np.zeros(n)
        self._queued = np.zeros(n, dtype=np.bool_)
        self._mark = np.zeros(n, dtype=np.bool_)
        self._heap = np.empty((1024, 3))
        self._size = np.zeros(1, dtype=np.int64)
        self.km = 0.0
        self.s_start = self._index(start)
        self.s_last = self.s_start
        self.s_goal = self._index(goal)
        self._tie_goal = self.s_goal if tie == "goal" else -1
        self.explored = 0
        self.rhs[self.s_goal] = 0.0
        self._pending = np.array([self.s_goal], dtype=np.int64)  # UpdateVertex still to run

    def _check_cost(self, cell_cost: np.ndarray | None) -> np.ndarray:
        if cell_cost is None:
            return np.ones(self.shape)
        cost = np.asarray(cell_cost, dtype=np.float64)
        if cost.shape != self.shape:
            raise ConfigError(f"cell_cost must have shape {self.shape}, got {cost.shape}")
        if not (np.isfinite(cost).all() and (cost >= 1.0).all()):
            raise ConfigError("cell_cost must be finite and >= 1 (the octile heuristic's bound)")
        return cost

    def _edges(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
        return self._off, self._side_a, self._side_b, self._need

    def _index(self, cell: Cell) -> int:
        return (int(cell[0]) + 1) * self._wp + int(cell[1]) + 1

    def _cell(self, s: int) -> Cell:
        return s // self._wp - 1, s % self._wp - 1

    def compute_shortest_path(self) -> int:
        """Expand until ``s_start`` is consistent and no queued key is below its key.

        Returns:
            The number of vertices expanded by this call.
        """
        expanded, self._heap = _compute_shortest_path(
            self.g, self.rhs, self._cost, self._off, self._key1, self._key2, self._queued,
            self._heap, self._size, self._pending, self.s_start, self.s_goal, self.km, self._wp,
            KEY_TOLERANCE,
        )  # fmt: skip
        self._pending = _NONE_PENDING
        self.explored += int(expanded)
        return int(expanded)

    def move_to(self, cell: Cell) -> None:
        """Set ``s_start`` to the agent's new cell (keys are corrected lazily through ``km``)."""
        self.s_start = self._index(cell)

    def update_belief(
        self,
        belief: np.ndarray,
        cell_cost: np.ndarray | None = None,
        *,
        region: tuple[int, int, int, int] | None = None,
    ) -> list[Cell]:
        """Take in a new belief map (and cell costs) and update every vertex whose out-edges
        changed.

        Follows the paper's main loop: ``km += h(s_last, s_start)``, ``s_last = s_start``, then
        for each changed directed edge ``(u, v)`` the ``rhs(u)`` repair and ``update_vertex(u)``.
        Call :meth:`compute_shortest_path` afterwards.

        Args:
            belief: ``(H, W)`` bool, the agent's current belief (True = blocked).
            cell_cost: ``(H, W)`` float, the new cell costs; ``None`` keeps the current ones.
            region: ``(row0, row1, col0, col1)``, half-open map bounds of the only cells that
                may have changed since the last call (e.g. the current window); ``None`` = the
                whole map. Cells outside it are not read.

        Returns:
            The map cells whose belief or cost changed (row-major); empty when nothing changed.
        """
        h, w = self.shape
        r0, r1, c0, c1 = (0, h, 0, w) if region is None else region
        r0, r1, c0, c1 = max(int(r0), 0), min(int(r1), h), max(int(c0), 0), min(int(c1), w)
        use_cost = cell_cost is not None
        cost = self._check_cost(cell_cost) if use_cost else _NO_COST
        changed = _changed_cells(
            self._blocked, self._weight, belief, cost, use_cost, self._wp,
            r0, max(r1, r0), c0, max(c1, c0),
        )  # fmt: skip
        if changed.size == 0:
            return []
        self.km += float(_h(self.s_last, self.s_start, self._wp))
        self.s_last = self.s_start
        dirty = _repair(
            changed, self._cost, self._blocked, self._weight, *self._edges(),
            self.g, self.rhs, self.s_goal, h, w, self._mark,
        )  # fmt: skip
        self._pending = np.concatenate((self._pending, dirty))
        return [self._cell(int(s)) for s in changed]

    def next_move(self) -> int | None:
        """The first move of a shortest path from ``s_start`` on the belief; None if no path.

        The move minimises ``c(s_start, s') + g(s')``; ties are broken by ``tie`` (:data:`TIES`;
        by default the first move in :data:`~imipath.grid.moves.MOVES` order). ``None`` when
        ``rhs(s_start) = inf``.
        """
        if self.rhs[self.s_start] == INF:
            return None
        k = int(_best_move(self.s_start, self._cost, self.g, self._off, self._tie_goal, self._wp))
        return None if k < 0 else k

    def cost_to_goal(self, cell: Cell) -> float:
        """``rhs`` of a map cell: its cost to the goal on the belief (inf = unreachable)."""
        return float(self.rhs[self._index(cell)])

    def path(self, limit: int | None = None) -> tuple[Cell, ...]:
        """The current shortest path on the belief from ``s_start`` (for plots).

        Args:
            limit: most moves to follow; ``None`` = ``H * W``.

        Returns:
            Map cells from the agent, ending at the goal unless the limit or a dead end stops it.
        """
        limit = self.shape[0] * self.shape[1] if limit is None else limit
        s = self.s_start
        out = [self._cell(s)]
        if self.rhs[s] == INF:
            return tuple(out)
        for _ in range(limit):
            k = (
                -1
                if s == self.s_goal
                else int(_best_move(s, self._cost, self.g, self._off, self._tie_goal, self._wp))
            )
            if k < 0:
                break
            s += int(self._off[k])
            out.append(self._cell(s))
        return tuple(out)
