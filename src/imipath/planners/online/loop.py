"""One episode: observe the window, choose ``g_local``, let the local planner move, repeat."""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextvars import ContextVar
from typing import Any

import numpy as np

from imipath.errors import ConfigError
from imipath.grid.core import (
    Cell,
    check_connectivity,
    move_allowed,
    validate_grid,
    validate_query,
)
from imipath.grid.moves import MOVES, NUM_MOVES
from imipath.grid.paths import path_length
from imipath.observe.encode import check_projection
from imipath.observe.window import Knowledge, WindowView, check_fov, check_memory
from imipath.options import as_generator
from imipath.planners.online.context import LocalContext, LocalPlanner
from imipath.planners.result import PlanResult, Status, gave_up

StepObserver = Callable[[int, Cell], None]
"""``observer(steps, cell)``: called after each executed move with the moves so far and the
agent's new cell."""

_STEP_OBSERVER: ContextVar[StepObserver | None] = ContextVar("step_observer", default=None)


@contextlib.contextmanager
def observing_steps(observer: StepObserver) -> Iterator[None]:
    """Call ``observer`` after every executed move of the episodes run inside the block (in
    this thread or task): what the CLI's progress bar on long episodes reads."""
    token = _STEP_OBSERVER.set(observer)
    try:
        yield
    finally:
        _STEP_OBSERVER.reset(token)


def observe_step(
    knowledge: Knowledge,
    window: np.ndarray,
    start: Cell,
    goal: Cell,
    trajectory: Sequence[Cell],
    *,
    corner_cutting: bool = False,
    connectivity: int = 8,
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
        connectivity: the world's moves, 8 or 4.
        projection: how an outside goal becomes ``g_local`` (``"polar"``, the paper).

    Raises:
        ConfigError: a window of the wrong shape, or an agent cell off the map.
    """
    pos = trajectory[-1]
    knowledge.observe(window, pos)
    r = knowledge.radius
    return LocalContext(
        position=pos,
        start=start,
        goal=goal,
        step=len(trajectory) - 1,
        window=window,
        origin=(pos[0] - r, pos[1] - r),
        knowledge=knowledge,
        trajectory=tuple(trajectory),
        corner_cutting=corner_cutting,
        connectivity=connectivity,
        projection=projection,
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
    connectivity: int = 8,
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
        connectivity: the world's moves, 8 (default) or 4; a diagonal chosen at 4 is a
            ``COLLISION``.
        projection: how an outside goal becomes ``g_local`` (``"polar"``, the paper).
        rng: a Generator or a seed (``default_rng(rng)``), passed to ``local.reset``; seed 0 when
            ``None``.
        info: extras to record in ``PlanResult.info``.

    Returns:
        ``PlanResult`` with ``path`` = the executed trajectory, ``replans`` = decisions taken,
        ``explored`` summed over them. Status ``SOLVED`` (goal reached), ``STALLED`` (the
        local planner found no move while a path to the goal exists), ``NO_PATH`` (it found none
        and none exists), ``MAX_STEPS`` (budget spent), ``COLLISION`` (a chosen move is illegal
        or enters a blocked cell; the path stops before it).

    Raises:
        MapError, QueryError: bad map or query.
        ConfigError: bad ``fov``, ``memory``, ``max_steps``, ``connectivity`` or ``projection``.
    """
    grid = validate_grid(grid)
    start, goal = validate_query(grid, start, goal)
    fov = check_fov(fov)
    memory = check_memory(memory)
    check_projection(projection)
    connectivity = check_connectivity(connectivity)
    h, w = grid.shape
    budget = h * w if max_steps is None else _check_max_steps(max_steps)
    t0 = time.perf_counter()
    view = WindowView(grid, fov)
    knowledge = Knowledge(grid.shape, fov, memory)
    local.reset(grid.shape, start, goal, rng=as_generator(rng))
    path: list[Cell] = [start]
    explored = replans = 0
    extra: dict[str, Any] = {"fov": fov, "memory": memory, "max_steps": budget}
    pos = start
    observer = _STEP_OBSERVER.get()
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
            connectivity=connectivity,
            projection=projection,
        )
        decision = local.decide(ctx)
        replans += 1
        explored += int(decision.explored)
        if decision.move is None:
            status = gave_up(grid, pos, goal)
            break
        k = int(decision.move)
        if not (
            0 <= k < NUM_MOVES
            and move_allowed(
                ctx.window, ctx.center, k, corner_cutting=corner_cutting, connectivity=connectivity
            )
        ):
            status = Status.COLLISION
            extra["collision_move"] = k
            break
        pos = (pos[0] + int(MOVES[k, 0]), pos[1] + int(MOVES[k, 1]))
        path.append(pos)
        if observer is not None:
            observer(len(path) - 1, pos)
    if info:
        extra.update(info)
    return PlanResult(
        status=status,
        path=tuple(path),
        length=path_length(path),
        explored=explored,
        steps=len(path) - 1,
        time_s=time.perf_counter() - t0,
        planner=name,
        replans=replans,
        info=extra,
    )


def _check_max_steps(max_steps: object) -> int:
    """``max_steps`` as an int, checked.

    Raises:
        ConfigError: not a non-negative integer.
    """
    if isinstance(max_steps, bool) or not isinstance(max_steps, int | np.integer) or max_steps < 0:
        raise ConfigError(f"max_steps must be a non-negative integer or None, got {max_steps!r}")
    return int(max_steps)
