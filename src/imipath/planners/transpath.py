"""The TransPath baselines (Kirilenko et al., AAAI 2023; spec §9): WA*+CF and FS+PPM.

Both are global planners: they read the whole map (they are not no-peeking planners, spec §3) and
make one call of a guidance map per query, a per-cell map ``(H, W)`` predicted from the obstacle
map, the goal and (PPM only) the start:

- **CF**, the correction factor ``cf(n) = h_octile(n) / h*(n)`` (``h*`` the exact cost to the
  goal; 1 at the goal and on cells that cannot reach it). ``wastar_cf`` searches with
  ``f = g + w * h_octile / max(cf, 0.1)`` (w = 1 is the paper's rule).
- **PPM**, the path probability map: 1 on every optimal path, ``C* / (g*(n) + h*(n))`` elsewhere
  (the cost of the best path through ``n``), values below
  :data:`~imipath.prior.guidance.PPM_CUTOFF` set to 0 (and 0 on blocked and unreachable cells).
  ``fs_ppm`` is focal search: among the open nodes with ``f = g + h_octile <= w * f_min`` it
  expands the one with the highest PPM (ties: lower ``f``, then higher ``g``, then lower cell
  index). Closed nodes are reopened when reached more cheaply, so the path cost is at most ``w``
  times the optimum whatever the PPM.

The maps come from :func:`imipath.prior.resolve` (kinds ``cf``, ``ppm``): the exact targets
(``model="oracle"``), the shipped networks or a model file.

The open list is an unsorted array scanned at every pop (``O(open)`` per expansion): on the maps
these baselines are meant for (up to 64x64, TransPath's scale) that costs microseconds and keeps
the focal rule exact.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numba import njit

from imipath.errors import ConfigError, QueryError
from imipath.grid.core import Cell, validate_grid, validate_query
from imipath.grid.moves import DIAGONAL, MOVE_COST, MOVES
from imipath.options import WEIGHT_MAX, as_generator
from imipath.planners.engine.result import PlanResult, Status
from imipath.prior.guidance import octile_field
from imipath.prior.registry import resolve
from imipath.registry import Registered
from imipath.search.astar import pad_grid

CF_FLOOR = 0.1
"""The smallest correction factor the WA* heuristic divides by (TransPath's clamp)."""

_DR = np.ascontiguousarray(MOVES[:, 0])
_DC = np.ascontiguousarray(MOVES[:, 1])
_COST = np.ascontiguousarray(MOVE_COST)
_DIAG = np.ascontiguousarray(DIAGONAL)


@njit(cache=True, inline="always")
def _better(
    c: int, b: int, fc: float, fb: float, g: np.ndarray, priority: np.ndarray, focal: bool
) -> bool:
    """Whether open cell ``c`` goes before ``b`` (see :func:`_guided_core` for the order)."""
    if focal and priority[c] != priority[b]:
        return priority[c] > priority[b]
    if fc != fb:
        return fc < fb
    if g[c] != g[b]:
        return g[c] > g[b]
    return c < b


@njit(cache=True)
def _guided_core(
    blocked: np.ndarray,
    wp: int,
    start: int,
    goal: int,
    h: np.ndarray,
    priority: np.ndarray,
    focal_w: float,
    focal: bool,
    corner_cutting: bool,
    g: np.ndarray,
    parent: np.ndarray,
) -> tuple[bool, int]:
    """Best-first search on a padded flat grid (as :func:`imipath.search.astar.search_core`).

    ``f = g + h`` with ``h`` a per-cell array. Without ``focal`` it pops the lowest ``f`` (ties:
    higher ``g``, lower cell) and never reopens; with ``focal`` it pops, among open cells with
    ``f <= focal_w * f_min``, the highest ``priority`` (ties: lower ``f``, higher ``g``, lower
    cell) and reopens closed cells whose ``g`` improves. Fills ``g`` (inf where unreached) and
    ``parent`` (the move that reached each cell); returns ``(found, explored)``.
    """
    state = blocked.astype(np.uint8)  # 0 = free, 1 = blocked, 2 = closed
    n = blocked.shape[0]
    open_cells = np.empty(n, dtype=np.int64)
    g[start] = 0.0
    open_cells[0] = start
    size = 1
    explored = 0
    while size > 0:
        f_min = np.inf
        for i in range(size):
            f_min = min(f_min, g[open_cells[i]] + h[open_cells[i]])
        bound = focal_w * f_min + 1e-9 * max(1.0, f_min)
        pick = -1
        for i in range(size):
            c = open_cells[i]
            fc = g[c] + h[c]
            if focal and fc > bound:
                continue
            if pick < 0:
                pick = i
                continue
            b = open_cells[pick]
            if _better(c, b, fc, g[b] + h[b], g, priority, focal):
                pick = i
        node = open_cells[pick]
        size -= 1
        open_cells[pick] = open_cells[size]
        state[node] = 2
        if node == goal:
            return True, explored
        explored += 1
        for k in range(8):
            nb = node + _DR[k] * wp + _DC[k]
            if state[nb] == 1:
                continue
            if _DIAG[k]:
                side_a = state[node + _DR[k] * wp] == 1
                side_b = state[node + _DC[k]] == 1
                if (side_a and side_b) if corner_cutting else (side_a or side_b):
                    continue
            g_new = g[node] + _COST[k]
            if g_new >= g[nb] or (state[nb] == 2 and not focal):
                continue
            was_open = np.isfinite(g[nb]) and state[nb] == 0
            g[nb] = g_new
            parent[nb] = k
            if not was_open:
                state[nb] = 0
                open_cells[size] = nb
                size += 1
    return False, explored


def _trace(parent: np.ndarray, wp: int, start: int, goal: int) -> tuple[list[Cell], float]:
    """The path start -> goal from the parent moves, in map cells, and its length."""
    cells: list[Cell] = []
    length = 0.0
    cur = goal
    while True:
        row = cur // wp
        cells.append((int(row - 1), int(cur - row * wp - 1)))
        if cur == start:
            break
        k = int(parent[cur])
        length += float(MOVE_COST[k])
        cur -= int(MOVES[k, 0]) * wp + int(MOVES[k, 1])
    cells.reverse()
    return cells, length


def guided_search(
    grid: np.ndarray,
    start: Cell,
    goal: Cell,
    h: np.ndarray,
    *,
    priority: np.ndarray | None = None,
    focal_w: float = 1.0,
    corner_cutting: bool = False,
) -> tuple[list[Cell] | None, float, int]:
    """Best-first search with a per-cell heuristic, or focal search when ``priority`` is given.

    Args:
        grid: ``(H, W)`` bool, True = blocked (already validated).
        start: ``(row, col)`` of a free cell.
        goal: ``(row, col)`` of a free cell.
        h: ``(H, W)`` heuristic added to ``g`` (already weighted), finite on free cells.
        priority: ``(H, W)`` focal priority (higher first); ``None`` for plain best-first search.
        focal_w: the focal bound, ``>= 1``: candidates have ``f <= focal_w * f_min``.
        corner_cutting: the corner rule.

    Returns:
        ``(path or None, length, explored)``.
    """
    height, width = grid.shape
    wp = width + 2
    blocked = pad_grid(grid)
    hp = np.zeros((height + 2, wp))
    hp[1:-1, 1:-1] = h
    pp = np.zeros((height + 2, wp))
    if priority is not None:
        pp[1:-1, 1:-1] = priority
    g = np.full(blocked.shape[0], np.inf)
    parent = np.zeros(blocked.shape[0], dtype=np.int8)
    s = (start[0] + 1) * wp + start[1] + 1
    t = (goal[0] + 1) * wp + goal[1] + 1
    found, explored = _guided_core(
        blocked,
        wp,
        s,
        t,
        hp.ravel(),
        pp.ravel(),
        float(focal_w),
        priority is not None,
        bool(corner_cutting),
        g,
        parent,
    )
    if not found:
        return None, math.inf, int(explored)
    path, length = _trace(parent, wp, s, t)
    return path, length, int(explored)


@dataclass(frozen=True, kw_only=True)
class _TransPathPlanner(Registered):
    """Shared options and the query loop of the two baselines; ``kind`` picks the rule: the
    ``"cf"`` map divides the A* heuristic, the ``"ppm"`` map orders a focal list.

    Attributes:
        w: the weight (WA*) or focal bound (FS), ``>= 1``.
        model: ``None`` (the shipped network), ``"oracle"`` (exact targets), a shipped name or a
            model file, or a :class:`~imipath.prior.Guidance` object.
        corner_cutting: the corner rule.
    """

    w: float = 1.0
    model: Any = None
    corner_cutting: bool = False

    kind: ClassVar[str]
    full_map: ClassVar[bool] = True
    """A global planner: it reads the whole map (not a no-peeking planner)."""

    def __post_init__(self) -> None:
        if not isinstance(self.w, int | float) or not 1.0 <= self.w <= WEIGHT_MAX:
            raise ConfigError(f"w must be a number in [1, {WEIGHT_MAX:g}], got {self.w!r}")
        if not isinstance(self.corner_cutting, bool | np.bool_):
            raise ConfigError(f"corner_cutting must be True or False, got {self.corner_cutting!r}")

    def plan(
        self, grid: np.ndarray, start: Cell, goal: Cell, *, rng: np.random.Generator | None = None
    ) -> PlanResult:
        """Predict the guidance map once, then search the full map.

        Returns:
            ``Status.SOLVED`` with the path, or ``Status.NO_PATH`` with ``path = (start,)``;
            ``info`` holds ``inference_s`` (the guidance call, included in ``time_s``) and ``w``.

        Raises:
            MapError: invalid grid.
            QueryError: start or goal out of bounds or blocked.
            CheckpointError: the model cannot be loaded.
        """
        t0 = time.perf_counter()
        arr = validate_grid(grid)
        start, goal = validate_query(arr, start, goal)
        as_generator(rng)  # checked, unused
        guidance = resolve(self.model, kind=self.kind, corner_cutting=bool(self.corner_cutting))
        t1 = time.perf_counter()
        try:
            guide = np.asarray(guidance.predict(arr, start, goal), dtype=np.float64)
        except QueryError:  # the oracle PPM of an unreachable goal
            guide = np.zeros(arr.shape)
        t2 = time.perf_counter()
        h = octile_field(arr.shape, goal)
        priority: np.ndarray | None = guide
        focal_w = float(self.w)
        if self.kind == "cf":  # the CF map weighs the heuristic of a plain A*
            h, priority, focal_w = float(self.w) * h / np.maximum(guide, CF_FLOOR), None, 1.0
        path, length, explored = guided_search(
            arr,
            start,
            goal,
            h,
            priority=priority,
            focal_w=focal_w,
            corner_cutting=self.corner_cutting,
        )
        cells = tuple(path) if path is not None else (start,)
        return PlanResult(
            status=Status.SOLVED if path is not None else Status.NO_PATH,
            path=cells,
            length=float(length) if path is not None else 0.0,
            explored=explored,
            steps=len(cells) - 1,
            time_s=time.perf_counter() - t0,
            planner=self.name,
            info={"inference_s": t2 - t1, "w": float(self.w)},
        )


@dataclass(frozen=True, kw_only=True)
class WAStarCF(_TransPathPlanner):
    """WA*+CF: A* with ``f = g + w * h_octile / max(cf, 0.1)``, cf from the CF map (spec §9)."""

    kind: ClassVar[str] = "cf"
    registry_name: ClassVar[str] = "wastar_cf"


@dataclass(frozen=True, kw_only=True)
class FocalPPM(_TransPathPlanner):
    """FS+PPM: focal search with bound ``w`` on ``f = g + h_octile``, highest PPM first (§9)."""

    kind: ClassVar[str] = "ppm"
    registry_name: ClassVar[str] = "fs_ppm"


__all__ = ["CF_FLOOR", "FocalPPM", "WAStarCF", "guided_search"]
