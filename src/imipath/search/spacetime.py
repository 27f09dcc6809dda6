"""Space-time A*: search over ``(cell, time)`` with waiting, against moving obstacles.

A state is ``(cell, k)``: the agent on ``cell`` after ``k`` steps (and a flag, below). Each
step is one of nine actions (:data:`ACTIONS`): the eight moves of :mod:`imipath.grid.moves`
(legal on the static map under the corner rule), cost 1 or sqrt(2), or STOP (index 8), cost
``wait_cost``. A step
``(a, k) -> (b, k + 1)`` is forbidden when ``conflict(k, a, b)`` says so (an obstacle on ``b`` at
``k + 1``, or a swap). Path cost = geometric length + ``wait_cost`` * waits (+ ``first_cost``
of each action taken before the path first leaves the start, when given: the waits there and
the move out, so a low-rated move is not dodged by waiting first). The search state also carries
whether the path has left the start.

Ordering and counting follow the static core (:mod:`imipath.search.astar`): lower
``f = g + h`` first, then higher ``g``, then first in, first
out; closed states are never reopened; ``explored`` counts popped and expanded states (not the
goal pop). ``h`` is the static map's exact cost-to-go to the goal (a Dijkstra field, moving
obstacles ignored): admissible and consistent, since obstacles and waits only add cost and
``first_cost`` >= 0; cells that cannot reach the goal are never entered. Times run up to
``horizon``: with ``terminal_at_horizon`` a state at ``k = horizon``
is a goal whose cost is ``g + h`` (a receding-horizon search returns the best partial plan),
otherwise it has no successors (the search is optimal among plans that arrive by ``horizon``).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from imipath.grid.core import Cell, move_allowed
from imipath.grid.moves import MOVE_COST, MOVES, NUM_MOVES, STOP
from imipath.grid.scene import Scene
from imipath.search.dijkstra import distance_field

ACTIONS = NUM_MOVES + 1
"""Actions in dynamic scenes: the eight moves, then STOP."""

DEFAULT_WAIT_COST = 0.25
"""Cost of one STOP in every space-time search by default (oracle, expert, ImiPath): a quarter of
a straight move, so waiting for an obstacle to pass beats a detour of a cell or more."""

Conflict = Callable[[int, Cell, Cell], bool]
"""``conflict(k, a, b)``: True when stepping ``a`` (time ``k``) -> ``b`` (time ``k + 1``) hits an
obstacle."""


def action_between(a: Cell, b: Cell) -> int:
    """Index of the action taking ``a`` to ``b`` (STOP when equal).

    Raises:
        ValueError: when ``b`` is not ``a`` or an 8-neighbour of it.
    """
    dr, dc = b[0] - a[0], b[1] - a[1]
    if dr == 0 and dc == 0:
        return STOP
    for k in range(NUM_MOVES):
        if MOVES[k, 0] == dr and MOVES[k, 1] == dc:
            return k
    raise ValueError(f"{a} -> {b} is not a stay or an 8-connected move")


def timed_length(path: Sequence[Cell]) -> float:
    """Geometric length of a timed path (one cell per step, waits repeat a cell and add 0)."""
    return float(
        sum(
            0.0 if (s := action_between(a, b)) == STOP else MOVE_COST[s]
            for a, b in zip(path[:-1], path[1:], strict=True)
        )
    )


@dataclass(frozen=True, kw_only=True, slots=True)
class SpaceTimeResult:
    """The outcome of one space-time search.

    Attributes:
        found: a goal state was popped (the goal, or a horizon state when terminal).
        path: one cell per time step from the start (waits repeat a cell); empty if not found.
        cost: the popped goal's ``g`` (plus ``h`` at a horizon state); ``inf`` if not found.
        explored: states popped and expanded.
        reached_goal: the path ends on the goal (not on a horizon state).
    """

    found: bool
    path: tuple[Cell, ...]
    cost: float
    explored: int
    reached_goal: bool


class MoveTable:
    """The legal moves of every free cell of a static map, computed once per map.

    Args:
        grid: ``(H, W)`` bool, True = blocked.
        corner_cutting: the corner rule.
    """

    def __init__(self, grid: np.ndarray, *, corner_cutting: bool = False) -> None:
        self.grid = grid
        self.corner_cutting = corner_cutting
        self._moves: dict[Cell, list[tuple[int, Cell, float]]] = {}
        self._fields: dict[Cell, np.ndarray] = {}

    def field(self, goal: Cell) -> np.ndarray:
        """``(H, W)`` exact static cost-to-go to ``goal`` (inf where it cannot be reached)."""
        out = self._fields.get(goal)
        if out is None:
            out = distance_field(self.grid, goal, corner_cutting=self.corner_cutting)
            self._fields[goal] = out
        return out

    def moves(self, cell: Cell) -> list[tuple[int, Cell, float]]:
        """``(action, next cell, cost)`` of the legal moves from ``cell`` (STOP not included)."""
        out = self._moves.get(cell)
        if out is None:
            out = [
                (k, (cell[0] + int(MOVES[k, 0]), cell[1] + int(MOVES[k, 1])), float(MOVE_COST[k]))
                for k in range(NUM_MOVES)
                if move_allowed(self.grid, cell, k, corner_cutting=self.corner_cutting)
            ]
            self._moves[cell] = out
        return out


def spacetime_astar(
    table: MoveTable,
    start: Cell,
    goal: Cell,
    conflict: Conflict,
    *,
    horizon: int,
    wait_cost: float = DEFAULT_WAIT_COST,
    first_cost: np.ndarray | None = None,
    terminal_at_horizon: bool = False,
) -> SpaceTimeResult:
    """Space-time A* from ``(start, 0)`` to ``goal`` (see the module docstring).

    Args:
        table: the static map's moves (its ``field`` of ``goal`` is the heuristic).
        start: the agent's cell at ``k = 0``.
        goal: the target cell.
        conflict: the obstacle test of one step.
        horizon: the last time step searched, >= 1.
        wait_cost: cost of a STOP, > 0.
        first_cost: optional ``(9,)`` costs >= 0 of the actions taken from the start until the
            path leaves it (moves, STOP).
        terminal_at_horizon: treat states at ``horizon`` as goals with cost ``g + h``.
    """
    field = table.field(goal)
    h0 = float(field[start])
    if math.isinf(h0):
        return SpaceTimeResult(found=False, path=(), cost=math.inf, explored=0, reached_goal=False)
    counter = 0
    # A state is (cell, k, left): ``left`` once the path has moved off the start (the prior term
    # of ``first_cost`` is charged on every action until then: the waits, and the move out).
    root = (start, 0, first_cost is None)
    heap: list[tuple[float, float, int, tuple[Cell, int, bool]]] = [(h0, -0.0, 0, root)]
    best_g: dict[tuple[Cell, int, bool], float] = {root: 0.0}
    parent: dict[tuple[Cell, int, bool], tuple[Cell, int, bool]] = {}
    closed: set[tuple[Cell, int, bool]] = set()
    explored = 0
    while heap:
        f, neg_g, _, state = heapq.heappop(heap)
        if state in closed:
            continue
        closed.add(state)
        cell, k, left = state
        at_goal = cell == goal
        if at_goal or (terminal_at_horizon and k == horizon):
            path = [cell]
            while state in parent:
                state = parent[state]
                path.append(state[0])
            return SpaceTimeResult(
                found=True,
                path=tuple(reversed(path)),
                cost=f if not at_goal else -neg_g,
                explored=explored,
                reached_goal=at_goal,
            )
        if k >= horizon:
            continue
        explored += 1
        g = -neg_g
        for action, nxt, cost in (*table.moves(cell), (STOP, cell, wait_cost)):
            if conflict(k, cell, nxt):
                continue
            g_new = g + cost
            if not left:
                g_new += float(first_cost[action])  # type: ignore[index]
            key = (nxt, k + 1, left or action != STOP)
            if key in closed or g_new >= best_g.get(key, math.inf):
                continue
            best_g[key] = g_new
            parent[key] = state
            counter += 1
            heapq.heappush(heap, (g_new + float(field[nxt]), -g_new, counter, key))
    return SpaceTimeResult(
        found=False, path=(), cost=math.inf, explored=explored, reached_goal=False
    )


__all__ = [
    "ACTIONS",
    "Conflict",
    "MoveTable",
    "SpaceTimeResult",
    "action_between",
    "spacetime_astar",
    "timed_length",
]


class SceneConflict:
    """The true obstacle test of a scene, ``conflict(k, a, b)``, with per-time caches."""

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self._cells: list[frozenset[Cell]] = []
        self._steps: list[frozenset[tuple[Cell, Cell]]] = []

    def _extend(self, t: int) -> None:
        while len(self._cells) <= t:
            now = len(self._cells)
            cur, nxt = self.scene.positions(now), self.scene.positions(now + 1)
            self._cells.append(frozenset(cur))
            self._steps.append(frozenset(zip(cur, nxt, strict=True)))

    def __call__(self, k: int, a: Cell, b: Cell) -> bool:
        """True when the step ``a`` (time ``k``) -> ``b`` (time ``k + 1``) collides."""
        self._extend(k + 1)
        return b in self._cells[k + 1] or (a != b and (b, a) in self._steps[k])


def scene_search(
    scene: Scene, *, wait_cost: float = DEFAULT_WAIT_COST, max_steps: int | None = None
) -> SpaceTimeResult:
    """Space-time A* on the whole of ``scene`` against its true obstacle motion (the oracle's
    search, and the expert's): the plans that arrive within ``max_steps`` (``None``: ``H * W``)."""
    h, w = scene.shape
    horizon = h * w if max_steps is None else int(max_steps)
    return spacetime_astar(
        MoveTable(scene.grid, corner_cutting=scene.corner_cutting),
        scene.start,
        scene.goal,
        SceneConflict(scene),
        horizon=max(horizon, 1),
        wait_cost=float(wait_cost),
    )
