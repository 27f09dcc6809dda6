"""One episode: observe the window, choose ``g_local``, let the local planner move, repeat."""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator, Mapping
from contextvars import ContextVar
from typing import Any

import numpy as np

from imipath.grid.core import Cell, check_connectivity, validate_grid, validate_query
from imipath.grid.moves import moved
from imipath.grid.paths import path_length
from imipath.observe.encode import check_projection
from imipath.observe.window import WindowView, check_fov, check_memory
from imipath.planners.engine.online.context import LocalPlanner
from imipath.planners.engine.online.step import Episode, take_step
from imipath.planners.engine.result import PlanResult, Status, gave_up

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
    t0 = time.perf_counter()
    view = WindowView(grid, fov)
    ep = Episode(
        shape=grid.shape,
        start=start,
        goal=goal,
        local=local,
        fov=fov,
        memory=memory,
        max_steps=max_steps,
        rng=rng,
        corner_cutting=corner_cutting,
        connectivity=connectivity,
        projection=projection,
    )
    ep.trajectory.append(start)
    observer = _STEP_OBSERVER.get()
    while (move := take_step(ep, view.crop(ep.position))) is not None:
        ep.trajectory.append(moved(ep.position, move))
        if observer is not None:
            observer(len(ep.trajectory) - 1, ep.position)
    status = ep.ended
    if status is Status.STALLED:
        status = gave_up(grid, ep.position, goal)
    extra: dict[str, Any] = {"fov": fov, "memory": memory, "max_steps": ep.budget}
    if ep.collision_move is not None:
        extra["collision_move"] = ep.collision_move
    if info:
        extra.update(info)
    path = tuple(ep.trajectory)
    return PlanResult(
        status=status,
        path=path,
        length=path_length(path),
        explored=ep.explored,
        steps=len(path) - 1,
        time_s=time.perf_counter() - t0,
        planner=name,
        replans=ep.decisions,
        info=extra,
    )
