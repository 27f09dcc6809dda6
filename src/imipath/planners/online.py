"""The receding-horizon loop every planner under partial observability runs (spec §7).

One episode: observe the ``fov x fov`` window at the agent's cell, choose the local goal
``g_local``, let a :class:`LocalPlanner` decide a move from what the agent knows, execute it, and
repeat until the goal is reached or ``max_steps`` (default ``H * W``) moves are spent.

The true map is read only through :class:`~imipath.observe.window.WindowView` at the agent's
current cell; the local planner gets a :class:`LocalContext` (the current window and the agent's
:class:`~imipath.observe.window.Knowledge`), never the map. That is the no-peeking rule of
spec §3, and ``tests/test_no_peeking.py`` checks it for every online planner.

``g_local`` (spec §7): the goal when it lies inside the window, else the goal's projection P'_g
on the window (spec §4, polar). When that cell is blocked or cannot be reached from the agent by
moves inside the window, it is replaced by the reachable free window cell with the smallest octile
distance to it; ties go to the cell closer (octile) to the true goal, then to the first cell in
row-major order. The same fallback applies to a visible goal that cannot be reached inside the
window (the agent then heads for the closest reachable cell instead of giving up).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np
from scipy import ndimage

from imipath.errors import ConfigError
from imipath.grid.core import Cell, move_allowed, validate_grid, validate_query
from imipath.grid.moves import MOVES, NUM_MOVES, move_index
from imipath.grid.paths import path_length
from imipath.observe.encode import check_projection, cue_cell
from imipath.observe.window import MEMORY_MODES, Knowledge, WindowView, check_fov, check_memory
from imipath.options import option, validate
from imipath.planners.result import PlanResult, Status, gave_up
from imipath.registry import registered_name

_SQRT2_M1 = math.sqrt(2.0) - 1.0
_FOUR = ndimage.generate_binary_structure(2, 1)


@dataclass(frozen=True, kw_only=True)
class LocalContext:
    """Everything a local planner may look at when it decides one move.

    Attributes:
        position: agent cell ``p_t``, map coords.
        start: episode start, map coords.
        goal: episode goal, map coords.
        step: number of moves executed so far (``t``).
        window: ``(fov, fov)`` bool, True = blocked, the true map around ``position``
            (out-of-map cells blocked). Window cell ``(i, j)`` is map cell ``origin + (i, j)``.
        origin: map cell of ``window[0, 0]`` (may lie off the map).
        reachable: ``(fov, fov)`` bool, window cells reachable from the centre by legal moves
            that stay inside the window.
        g_local: the local goal, map coords (spec §7 rule; always a reachable window cell).
        knowledge: the agent's belief and known maps; read it, never modify it.
        trajectory: executed cells ``p_0..p_t`` (``p_t == position``).
        corner_cutting: the diagonal-move rule in force.
    """

    position: Cell
    start: Cell
    goal: Cell
    step: int
    window: np.ndarray
    origin: Cell
    reachable: np.ndarray
    g_local: Cell
    knowledge: Knowledge
    trajectory: tuple[Cell, ...]
    corner_cutting: bool

    @property
    def fov(self) -> int:
        """Window size."""
        return int(self.window.shape[0])

    @property
    def center(self) -> Cell:
        """The agent's cell in window coords, ``(r_max, r_max)``."""
        r = (self.fov - 1) // 2
        return r, r

    def to_window(self, cell: Cell) -> Cell:
        """Map coords -> window coords."""
        return cell[0] - self.origin[0], cell[1] - self.origin[1]

    def to_map(self, cell: Cell) -> Cell:
        """Window coords -> map coords."""
        return cell[0] + self.origin[0], cell[1] + self.origin[1]


@dataclass(frozen=True, kw_only=True)
class LocalDecision:
    """A local planner's answer for one step.

    Attributes:
        move: index into :data:`~imipath.grid.moves.MOVES` of the move to execute; ``None``
            when no move exists (the episode ends: ``Status.STALLED``, or ``Status.NO_PATH``
            where no path to the goal exists).
        expansions: node expansions spent on this decision.
        plan: the planned cells, map coords, from the agent (optional; for plots).
    """

    move: int | None
    expansions: int = 0
    plan: tuple[Cell, ...] = ()


def first_move_decision(
    ctx: LocalContext, found: bool, path: tuple[Cell, ...], expansions: int
) -> LocalDecision:
    """The decision that executes the first move of a window path (or stops when there is none).

    Args:
        ctx: the step's context (for the window -> map conversion).
        found: whether the local search reached its target.
        path: the window path from the agent (window coords), start included.
        expansions: the search's cost, recorded in the decision.

    Returns:
        A :class:`LocalDecision` with the move ``path[0] -> path[1]`` and the plan in map coords,
        or ``move=None`` when nothing was found or the path has no move.
    """
    if not found or len(path) < 2:
        return LocalDecision(move=None, expansions=expansions)
    (r0, c0), (r1, c1) = path[0], path[1]
    return LocalDecision(
        move=move_index(r1 - r0, c1 - c0),
        expansions=expansions,
        plan=tuple(ctx.to_map(c) for c in path),
    )


@runtime_checkable
class LocalPlanner(Protocol):
    """Decides one move at a time from a :class:`LocalContext`."""

    def reset(
        self, shape: tuple[int, int], start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> None:
        """Start a new episode on a map of ``shape`` (stateful planners clear their state)."""
        ...

    def decide(self, ctx: LocalContext) -> LocalDecision:
        """The move to execute now."""
        ...


def window_reachable(window: np.ndarray, *, corner_cutting: bool = False) -> np.ndarray:
    """Window cells reachable from the centre by legal moves that stay inside the window.

    Under both corner rules a legal diagonal move has a free orthogonal side, so reachability
    equals 4-connectivity of the free cells.

    Args:
        window: ``(fov, fov)`` bool, True = blocked.
        corner_cutting: the diagonal-move rule (does not change the answer; kept for clarity).

    Returns:
        ``(fov, fov)`` bool, True = reachable (the centre always is).
    """
    del corner_cutting  # reachability is the same under both rules (see above)
    c = (window.shape[0] - 1) // 2
    labels, _ = ndimage.label(~window, structure=_FOUR)
    label = labels[c, c]
    if label == 0:  # the agent's own cell reads blocked (dynamic scenes): only itself
        out = np.zeros(window.shape, dtype=np.bool_)
        out[c, c] = True
        return out
    return labels == label


def _octile_field(fov: int, target: Cell) -> np.ndarray:
    """Octile distance of every window cell to ``target`` (window coords), ``(fov, fov)``."""
    dr = np.abs(np.arange(fov) - target[0])[:, None]
    dc = np.abs(np.arange(fov) - target[1])[None, :]
    return _SQRT2_M1 * np.minimum(dr, dc) + np.maximum(dr, dc)


def local_goal(
    window: np.ndarray,
    position: Cell,
    goal: Cell,
    *,
    reachable: np.ndarray | None = None,
    corner_cutting: bool = False,
    projection: str = "polar",
) -> Cell:
    """The local goal ``g_local`` of spec §7, in map coords.

    Args:
        window: ``(fov, fov)`` bool, True = blocked, centred at ``position``.
        position: agent cell, map coords.
        goal: true goal, map coords (may lie outside the window).
        reachable: :func:`window_reachable` of ``window`` when already computed.
        corner_cutting: the diagonal-move rule.
        projection: how an outside goal is drawn on the window (``"polar"``, the paper).

    Returns:
        A reachable free window cell (or the agent's cell when nothing else is reachable), map
        coords.
    """
    fov = int(window.shape[0])
    r = (fov - 1) // 2
    if reachable is None:
        reachable = window_reachable(window, corner_cutting=corner_cutting)
    target = cue_cell(position, goal, fov, projection)  # P'_g, or the goal itself when inside
    if reachable[target]:
        return position[0] - r + target[0], position[1] - r + target[1]
    goal_w = (goal[0] - position[0] + r, goal[1] - position[1] + r)  # may lie off the window
    i, j = nearest_reachable(reachable, target, goal_w)
    return position[0] - r + i, position[1] - r + j


def nearest_reachable(allowed: np.ndarray, target: Cell, goal: Cell) -> Cell:
    """The allowed window cell closest (octile) to ``target``, in window coords.

    Ties go to the cell closer (octile) to ``goal``, then to the first in row-major order.

    Args:
        allowed: ``(fov, fov)`` bool mask of candidate cells; at least one True.
        target: window coords of the cell to approach (e.g. P'_g).
        goal: window coords of the true goal (may lie outside the window).
    """
    fov = int(allowed.shape[0])
    cand = np.flatnonzero(allowed)
    d_target = _octile_field(fov, target).ravel()[cand]
    d_goal = _octile_field(fov, goal).ravel()[cand]
    best = int(cand[np.lexsort((cand, d_goal, d_target))[0]])
    i, j = divmod(best, fov)
    return i, j


def nearest_unvisited(ctx: LocalContext) -> Cell | None:
    """The reachable window cell not on the trajectory closest (octile) to P'_g, window coords.

    Ties as in :func:`nearest_reachable` (closer to the goal, then row-major); ``None`` when every
    reachable window cell was visited.
    """
    free = ctx.reachable.copy()
    fov = ctx.fov
    for cell in ctx.trajectory:
        i, j = ctx.to_window(cell)
        if 0 <= i < fov and 0 <= j < fov:
            free[i, j] = False
    if not free.any():
        return None
    return nearest_reachable(free, cue_cell(ctx.position, ctx.goal, fov), ctx.to_window(ctx.goal))


def observe_step(
    knowledge: Knowledge,
    window: np.ndarray,
    start: Cell,
    goal: Cell,
    trajectory: Sequence[Cell],
    *,
    corner_cutting: bool = False,
    projection: str = "polar",
) -> LocalContext:
    """Take in one step's window and build the :class:`LocalContext` the local planner decides on.

    Args:
        knowledge: the agent's knowledge; it observes ``window`` at ``trajectory[-1]``.
        window: ``(fov, fov)`` bool, True = blocked, centred at the agent (out-of-map blocked).
        start: episode start, map coords.
        goal: episode goal, map coords.
        trajectory: executed cells ``p_0..p_t``; the agent stands at ``p_t``.
        corner_cutting: the diagonal-move rule.
        projection: how an outside goal becomes ``g_local`` (``"polar"``, the paper).

    Raises:
        ConfigError: a window of the wrong shape, or an agent cell off the map.
    """
    pos = trajectory[-1]
    knowledge.observe(window, pos)
    r = knowledge.radius
    reachable = window_reachable(window, corner_cutting=corner_cutting)
    g_local = local_goal(
        window, pos, goal, reachable=reachable, corner_cutting=corner_cutting, projection=projection
    )
    return LocalContext(
        position=pos,
        start=start,
        goal=goal,
        step=len(trajectory) - 1,
        window=window,
        origin=(pos[0] - r, pos[1] - r),
        reachable=reachable,
        g_local=g_local,
        knowledge=knowledge,
        trajectory=tuple(trajectory),
        corner_cutting=corner_cutting,
    )


def run_episode(
    grid: np.ndarray,
    start: Cell,
    goal: Cell,
    local: LocalPlanner,
    *,
    name: str,
    fov: int = 11,
    memory: str = "none",
    max_steps: int | None = None,
    corner_cutting: bool = False,
    projection: str = "polar",
    rng: np.random.Generator | None = None,
    info: Mapping[str, Any] | None = None,
) -> PlanResult:
    """Run one online episode under the ``fov x fov`` view.

    Args:
        grid: the true map ``(H, W)`` bool, True = blocked (read only through the window).
        start: start cell ``(row, col)``.
        goal: goal cell ``(row, col)``.
        local: the local planner (its :meth:`LocalPlanner.reset` is called first).
        name: planner name recorded in the result.
        fov: odd window size >= 3.
        memory: knowledge mode, ``"none"`` (the paper) or ``"seen"``.
        max_steps: move budget; ``None`` = ``H * W``.
        corner_cutting: the diagonal-move rule.
        projection: how an outside goal becomes ``g_local`` (``"polar"``, the paper).
        rng: a Generator or a seed (``default_rng(rng)``), passed to ``local.reset``; seed 0 when
            ``None``.
        info: extras to record in ``PlanResult.info``.

    Returns:
        ``PlanResult`` with ``path`` = the executed trajectory, ``replans`` = decisions taken,
        ``expansions`` summed over them. Status ``SOLVED`` (goal reached), ``STALLED`` (the
        local planner found no move while a path to the goal exists), ``NO_PATH`` (it found none
        and none exists), ``MAX_STEPS`` (budget spent), ``COLLISION`` (a chosen move is illegal
        or enters a blocked cell; the path stops before it).

    Raises:
        MapError, QueryError: bad map or query.
        ConfigError: bad ``fov``, ``memory``, ``max_steps`` or ``projection``.
    """
    grid = validate_grid(grid)
    start, goal = validate_query(grid, start, goal)
    fov = check_fov(fov)
    memory = check_memory(memory)
    check_projection(projection)
    h, w = grid.shape
    budget = h * w if max_steps is None else _check_max_steps(max_steps)
    t0 = time.perf_counter()
    view = WindowView(grid, fov)
    knowledge = Knowledge(grid.shape, fov, memory)
    local.reset(grid.shape, start, goal, rng=np.random.default_rng(0 if rng is None else rng))
    path: list[Cell] = [start]
    expansions = replans = 0
    extra: dict[str, Any] = {"fov": fov, "memory": memory, "max_steps": budget}
    pos = start
    while True:
        if pos == goal:
            status = Status.SOLVED
            break
        if len(path) - 1 >= budget:
            status = Status.MAX_STEPS
            break
        ctx = observe_step(
            knowledge,
            view.crop(pos),
            start,
            goal,
            path,
            corner_cutting=corner_cutting,
            projection=projection,
        )
        decision = local.decide(ctx)
        replans += 1
        expansions += int(decision.expansions)
        if decision.move is None:
            status = gave_up(grid, pos, goal)
            break
        k = int(decision.move)
        if not (
            0 <= k < NUM_MOVES
            and move_allowed(ctx.window, ctx.center, k, corner_cutting=corner_cutting)
        ):
            status = Status.COLLISION
            extra["collision_move"] = k
            break
        pos = (pos[0] + int(MOVES[k, 0]), pos[1] + int(MOVES[k, 1]))
        path.append(pos)
    if info:
        extra.update(info)
    return PlanResult(
        status=status,
        path=tuple(path),
        length=path_length(path),
        expansions=expansions,
        steps=len(path) - 1,
        time_s=time.perf_counter() - t0,
        planner=name,
        replans=replans,
        info=extra,
    )


def _check_max_steps(max_steps: object) -> int:
    if isinstance(max_steps, bool) or not isinstance(max_steps, int | np.integer) or max_steps < 0:
        raise ConfigError(f"max_steps must be a non-negative integer or None, got {max_steps!r}")
    return int(max_steps)


@dataclass(frozen=True, kw_only=True)
class ViewOptions:
    """The options of every planner under the ``fov x fov`` view, static or dynamic scenes.

    Attributes:
        fov: window size, odd, 3..2047 (the paper: 11).
        memory: knowledge mode, ``"none"`` (the paper: current window + own trajectory) or
            ``"seen"`` (every cell ever seen; unknown = free).
        max_steps: step budget per episode; ``None`` = ``H * W``.
    """

    fov: int = 11
    memory: str = option("none", choices=MEMORY_MODES)
    max_steps: int | None = option(None, ge=0)

    registry_name: ClassVar[str] = "online"

    def __post_init__(self) -> None:
        validate(self)
        check_fov(self.fov)

    @property
    def name(self) -> str:
        """The spec this planner was made from (default: its registry name)."""
        return registered_name(self, self.registry_name)

    def options(self) -> dict[str, Any]:
        """This planner's options as a JSON-ready dict (recorded in ``PlanResult.info``)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


@dataclass(frozen=True, kw_only=True)
class OnlinePlanner(ViewOptions):
    """Base of every registered planner under partial observability.

    Subclasses add their own option fields, set :attr:`registry_name`, and implement
    :meth:`make_local`; :meth:`plan` runs :func:`run_episode` with a fresh local planner.

    Attributes:
        corner_cutting: allow diagonal moves past one blocked corner (default off).
    """

    corner_cutting: bool = False

    def make_local(self) -> LocalPlanner:
        """A fresh local planner for one episode."""
        raise NotImplementedError

    def plan(
        self, grid: np.ndarray, start: Cell, goal: Cell, *, rng: np.random.Generator | None = None
    ) -> PlanResult:
        """Run one episode from ``start`` to ``goal`` under the view (see :func:`run_episode`)."""
        return self.run_local(self.make_local(), grid, start, goal, rng=rng)

    def run_local(
        self,
        local: LocalPlanner,
        grid: np.ndarray,
        start: Cell,
        goal: Cell,
        *,
        rng: np.random.Generator | None = None,
    ) -> PlanResult:
        """:func:`run_episode` with ``local`` and this planner's options (name, view, budget).

        For subclasses that read the local planner's state after the episode.
        """
        return run_episode(
            grid,
            start,
            goal,
            local,
            name=self.name,
            fov=self.fov,
            memory=self.memory,
            max_steps=self.max_steps,
            corner_cutting=self.corner_cutting,
            rng=rng,
            info={"options": self.options()},
        )
