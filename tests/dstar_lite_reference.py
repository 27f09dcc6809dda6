"""Pure-Python D* Lite: the reference the compiled search (:mod:`imipath.search.dstar_lite`)
is checked against, move for move.

The same algorithm, keys and tie-breaking as the compiled search, written with ``heapq`` and a
dict of live keys (it was the package's D* Lite before the search was compiled).
"""

from __future__ import annotations

import heapq
import math

import numpy as np

from imipath.grid.core import Cell
from imipath.grid.moves import DIAGONAL, MOVE_COST, MOVES, NUM_MOVES
from imipath.search.dstar_lite import KEY_TOLERANCE

INF = math.inf
_SQRT2_M1 = math.sqrt(2.0) - 1.0

Key = tuple[float, float]
"""A D* Lite priority ``[k1, k2]``, compared lexicographically."""


class ReferenceDStarLite:
    """The incremental search state of one episode.

    Cells live in a flat array of the map padded by one blocked cell on each side, so every
    neighbour lookup is one index addition and needs no bounds check; the padding never leaves
    this class (the public methods take and return ``(row, col)`` map cells).

    Args:
        belief: ``(H, W)`` bool, True = blocked as far as the agent knows (unknown = free).
        start: the agent's cell ``(row, col)``; must be free in ``belief``.
        goal: the goal cell ``(row, col)``; must be free in ``belief``.
        corner_cutting: the grid's corner rule (see :mod:`imipath.grid.core`).
        connectivity: 8, or 4 (no diagonal edges).

    Attributes:
        g: ``((H + 2) * (W + 2),)`` float64, the cost-to-goal estimates (padded flat layout).
        rhs: same shape, the one-step lookahead values ``min_s' c(s, s') + g(s')``.
        km: the key modifier (sum of the heuristic distances moved between replans).
        U: the priority queue, a heap of ``(k1, k2, s)`` with lazy deletion.
        s_start: the agent's vertex; ``s_last``: the vertex at the last edge-cost change.
        explored: vertices expanded so far, over all calls.
    """

    def __init__(
        self,
        belief: np.ndarray,
        start: Cell,
        goal: Cell,
        *,
        corner_cutting: bool = False,
        connectivity: int = 8,
        tie: str = "order",
    ) -> None:
        if tie != "order":
            raise NotImplementedError("the reference breaks ties in move order only")
        h, w = belief.shape
        self.shape = (int(h), int(w))
        self.corner_cutting = corner_cutting
        self.connectivity = connectivity
        self._wp = wp = w + 2
        padded = np.ones((h + 2, wp), dtype=np.bool_)
        padded[1:-1, 1:-1] = belief
        self._blocked = padded.reshape(-1)
        self._interior = padded[1:-1, 1:-1]  # a view: the belief as this search knows it
        self._offsets = (MOVES[:, 0] * wp + MOVES[:, 1]).astype(np.int64)
        self._side_a = np.where(DIAGONAL, MOVES[:, 0] * wp, 0).astype(np.int64)
        self._side_b = np.where(DIAGONAL, MOVES[:, 1], 0).astype(np.int64)
        self._off = [int(o) for o in self._offsets]
        n = (h + 2) * wp
        self._cost = np.full((n, NUM_MOVES), INF)
        inner = (np.arange(1, h + 1)[:, None] * wp + np.arange(1, w + 1)[None, :]).reshape(-1)
        self._cost[inner] = self._edge_costs(inner)
        self.g = np.full(n, INF)
        self.rhs = np.full(n, INF)
        self.km = 0.0
        self.U: list[tuple[float, float, int]] = []
        self._key: dict[int, Key] = {}  # the live key of every vertex in U
        self.s_start = self._index(start)
        self.s_last = self.s_start
        self.s_goal = self._index(goal)
        self.explored = 0
        self.rhs[self.s_goal] = 0.0
        self._insert(self.s_goal, self.calculate_key(self.s_goal))

    # --- cells and edges -------------------------------------------------------------------

    def _index(self, cell: Cell) -> int:
        return (cell[0] + 1) * self._wp + cell[1] + 1

    def _cell(self, s: int) -> Cell:
        return s // self._wp - 1, s % self._wp - 1

    def _edge_costs(self, us: np.ndarray) -> np.ndarray:
        """Edge costs ``c(u, u + move k)`` of vertices ``us``, ``(len(us), 8)``; inf = none."""
        b = self._blocked
        col = us[:, None]
        ok = ~b[col + self._offsets] & ~b[us][:, None]
        side_a = ~b[col + self._side_a]
        side_b = ~b[col + self._side_b]
        beside = (side_a | side_b) if self.corner_cutting else (side_a & side_b)
        ok &= (beside & (self.connectivity == 8)) | ~DIAGONAL
        return np.where(ok, MOVE_COST, INF)

    def _h(self, a: int, b: int) -> float:
        """Octile distance between vertices ``a`` and ``b``."""
        wp = self._wp
        dr = abs(a // wp - b // wp)
        dc = abs(a % wp - b % wp)
        return _SQRT2_M1 * dr + dc if dr < dc else _SQRT2_M1 * dc + dr

    # --- the paper's procedures ------------------------------------------------------------

    def calculate_key(self, s: int) -> Key:
        """``[min(g, rhs) + h(s_start, s) + km; min(g, rhs)]``."""
        g_s, rhs_s = self.g[s], self.rhs[s]
        m = float(g_s if g_s < rhs_s else rhs_s)
        return (m + self._h(self.s_start, s) + self.km, m)

    def _insert(self, s: int, key: Key) -> None:
        self._key[s] = key
        heapq.heappush(self.U, (key[0], key[1], s))

    def _top(self) -> tuple[float, float, int] | None:
        """The live minimum of ``U`` (stale entries are dropped on the way)."""
        U, live = self.U, self._key
        while U:
            k1, k2, s = U[0]
            if live.get(s) == (k1, k2):
                return U[0]
            heapq.heappop(U)
        return None

    def update_vertex(self, u: int) -> None:
        """Put ``u`` in ``U`` (with a fresh key) iff it is locally inconsistent."""
        if self.g[u] != self.rhs[u]:
            self._insert(u, self.calculate_key(u))
        else:
            self._key.pop(u, None)

    def _best_rhs(self, u: int) -> float:
        """``min over successors s' of c(u, s') + g(s')``."""
        g = self.g
        best = INF
        for k, c in enumerate(self._cost[u].tolist()):
            if c != INF:
                v = c + g[u + self._off[k]]
                if v < best:
                    best = v
        return float(best)

    def compute_shortest_path(self) -> int:
        """Expand until ``s_start`` is consistent and no queued key is below its key.

        Returns:
            The number of vertices expanded by this call.
        """
        g, rhs, cost, off, goal = self.g, self.rhs, self._cost, self._off, self.s_goal
        expanded = 0
        while True:
            top = self._top()
            if top is None:
                break
            ss = self.s_start
            # The paper's "U.TopKey() < CalculateKey(s_start)" with ties in k1 counted as less
            # (see KEY_TOLERANCE): every vertex whose k1 equals that of s_start is expanded.
            if top[0] > self.calculate_key(ss)[0] + KEY_TOLERANCE and not rhs[ss] > g[ss]:
                break
            u = top[2]
            k_new = self.calculate_key(u)
            if k_new[0] > top[0] + KEY_TOLERANCE:  # k_old < k_new: stale after a move, lift it
                heapq.heappop(self.U)
                self._insert(u, k_new)
                continue
            expanded += 1
            heapq.heappop(self.U)
            del self._key[u]
            row = cost[u].tolist()
            if g[u] > rhs[u]:  # overconsistent: settle g(u) and relax the predecessors
                g[u] = g_u = rhs[u]
                for k, c in enumerate(row):
                    if c != INF:
                        s = u + off[k]
                        if s != goal and c + g_u < rhs[s]:
                            rhs[s] = c + g_u
                        self.update_vertex(s)
            else:  # underconsistent: reset g(u); repair the vertices that leaned on it
                g_old = g[u]
                g[u] = INF
                for k, c in enumerate(row):
                    if c != INF:
                        s = u + off[k]
                        if s != goal and rhs[s] == c + g_old:
                            rhs[s] = self._best_rhs(s)
                        self.update_vertex(s)
                self.update_vertex(u)  # the "{u}" of Pred(u) + {u}; rhs(u) is unchanged
        self.explored += expanded
        return expanded

    # --- the agent's side ------------------------------------------------------------------

    def move_to(self, cell: Cell) -> None:
        """Set ``s_start`` to the agent's new cell (keys are corrected lazily through ``km``)."""
        self.s_start = self._index(cell)

    def update_belief(self, belief: np.ndarray, *, region: object = None) -> list[Cell]:
        """Take in a new belief map and update every vertex whose out-edges changed.

        Follows the paper's main loop: ``km += h(s_last, s_start)``, ``s_last = s_start``, then
        for each changed directed edge ``(u, v)`` the ``rhs(u)`` repair and ``update_vertex(u)``.
        Call :meth:`compute_shortest_path` afterwards.

        Args:
            belief: ``(H, W)`` bool, the agent's current belief (True = blocked).
            region: ignored: the reference always compares the whole map.

        Returns:
            The map cells whose belief changed (row-major order); empty when nothing changed.
        """
        diff = np.argwhere(belief != self._interior)
        if diff.size == 0:
            return []
        self.km += self._h(self.s_last, self.s_start)
        self.s_last = self.s_start
        h, w = self.shape
        wp = self._wp
        rows = np.clip(diff[:, :1] + np.arange(-1, 2)[None, :], 0, h - 1)  # in map coords
        cols = np.clip(diff[:, 1:] + np.arange(-1, 2)[None, :], 0, w - 1)
        area = np.unique(((rows[:, :, None] + 1) * wp + cols[:, None, :] + 1).reshape(-1))
        c_old = self._cost[area]
        self._interior[diff[:, 0], diff[:, 1]] = belief[diff[:, 0], diff[:, 1]]
        c_new = self._edge_costs(area)
        self._cost[area] = c_new
        g, rhs, goal, off = self.g, self.rhs, self.s_goal, self._off
        for i in np.flatnonzero((c_old != c_new).any(axis=1)).tolist():
            u = int(area[i])
            if u != goal:
                # The paper repairs rhs(u) edge by edge; the costs are all updated already, so
                # one exact recomputation covers every edge once any raised edge was u's best.
                edges = list(
                    zip(range(NUM_MOVES), c_old[i].tolist(), c_new[i].tolist(), strict=True)
                )
                if any(old < new and rhs[u] == old + g[u + off[k]] for k, old, new in edges):
                    rhs[u] = self._best_rhs(u)
                else:
                    for k, old, new in edges:
                        if old > new:
                            rhs[u] = min(rhs[u], new + g[u + off[k]])
            self.update_vertex(u)
        return [(int(r), int(c)) for r, c in diff.tolist()]

    def _best_move(self, u: int) -> int | None:
        """The move from ``u`` minimising ``c(u, s') + g(s')`` (first in move order on ties)."""
        best, best_k = INF, None
        for k, c in enumerate(self._cost[u].tolist()):
            if c != INF:
                v = c + self.g[u + self._off[k]]
                if v < best:
                    best, best_k = v, k
        return best_k

    def next_move(self) -> int | None:
        """The first move of a shortest path from ``s_start`` on the belief; None if no path.

        The move minimises ``c(s_start, s') + g(s')``; ties go to the first move in
        :data:`~imipath.grid.moves.MOVES` order. ``None`` when ``rhs(s_start) = inf``.
        """
        if self.rhs[self.s_start] == INF:
            return None
        return self._best_move(self.s_start)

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
            k = None if s == self.s_goal else self._best_move(s)
            if k is None:
                break
            s += self._off[k]
            out.append(self._cell(s))
        return tuple(out)
