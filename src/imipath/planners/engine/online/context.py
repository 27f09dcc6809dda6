"""What a local planner sees and answers: the step's context, the decision, the protocol."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Protocol, TypeVar, runtime_checkable

import numpy as np

from imipath.grid.core import Cell
from imipath.grid.moves import move_index
from imipath.observe.encode import cue_cell
from imipath.observe.window import Knowledge
from imipath.planners.engine.online.local_goal import (
    local_goal,
    nearest_reachable,
    window_reachable,
)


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
        knowledge: the agent's belief and known maps; read it, never modify it.
        trajectory: executed cells ``p_0..p_t`` (``p_t == position``).
        corner_cutting: the diagonal-move rule in force.
        connectivity: the world's moves, 8 or 4 (straight moves only).
        projection: how an outside goal becomes ``g_local`` (``"polar"``, the paper).
        reachable: ``(fov, fov)`` bool, window cells reachable from the centre by legal moves
            that stay inside the window (computed on first use).
        g_local: the local goal, map coords (spec §7 rule; always a reachable window cell;
            computed on first use, so planners that never read it do not pay for it).
    """

    position: Cell
    start: Cell
    goal: Cell
    step: int
    window: np.ndarray
    origin: Cell
    knowledge: Knowledge
    trajectory: tuple[Cell, ...]
    corner_cutting: bool
    connectivity: int = 8
    projection: str = "polar"

    @cached_property
    def reachable(self) -> np.ndarray:
        """``(fov, fov)`` bool: the window cells reachable from the centre."""
        return window_reachable(self.window, corner_cutting=self.corner_cutting)

    @cached_property
    def g_local(self) -> Cell:
        """The local goal ``g_local``, map coords."""
        return local_goal(
            self.window,
            self.position,
            self.goal,
            reachable=self.reachable,
            corner_cutting=self.corner_cutting,
            projection=self.projection,
        )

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
        explored: node expansions spent on this decision.
        plan: the planned cells, map coords, from the agent (optional; for plots).
    """

    move: int | None
    explored: int = 0
    plan: tuple[Cell, ...] = ()


def first_move_decision(
    ctx: LocalContext, found: bool, path: tuple[Cell, ...], explored: int
) -> LocalDecision:
    """The decision that executes the first move of a window path (or stops when there is none).

    Args:
        ctx: the step's context (for the window -> map conversion).
        found: whether the local search reached its target.
        path: the window path from the agent (window coords), start included.
        explored: the search's cost, recorded in the decision.

    Returns:
        A :class:`LocalDecision` with the move ``path[0] -> path[1]`` and the plan in map coords,
        or ``move=None`` when nothing was found or the path has no move.
    """
    if not found or len(path) < 2:
        return LocalDecision(move=None, explored=explored)
    (r0, c0), (r1, c1) = path[0], path[1]
    return LocalDecision(
        move=move_index(r1 - r0, c1 - c0),
        explored=explored,
        plan=tuple(ctx.to_map(c) for c in path),
    )


ContextT = TypeVar("ContextT", contravariant=True)
"""The context a local planner reads: :class:`LocalContext`, or a dynamic scene's."""


@runtime_checkable
class LocalPlanner(Protocol[ContextT]):
    """Decides one move at a time from a context (:class:`LocalContext` in static maps; in dynamic
    scenes :class:`~imipath.planners.dynamic.episode.DynamicContext`, and STOP is a move too)."""

    def reset(
        self, shape: tuple[int, int], start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> None:
        """Start a new episode on a map of ``shape`` (stateful planners clear their state)."""
        ...

    def decide(self, ctx: ContextT) -> LocalDecision:
        """The move to execute now (in dynamic scenes: a move index, STOP, or ``None``)."""
        ...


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
