"""The dynamic episode (spec §11): the loop among moving obstacles, and the oracle.

Each step ``t`` the agent at ``p_t`` observes the static map inside its ``fov x fov`` window and
the obstacles whose cell at time ``t`` lies inside it (their current cells only: nothing outside
the window, nothing of their future). A :class:`DynamicLocalPlanner` picks one of nine actions
(the eight moves or STOP, :data:`~imipath.grid.moves.STOP`); the agent and the obstacles then step
together. A collision (:func:`~imipath.grid.scene.collision`: same cell at ``t + 1`` or a swap)
ends the episode with ``Status.COLLISION``; a move into a blocked map cell too. The episode is
solved when the agent stands on the goal.

The planner gets a :class:`DynamicContext`: the static-assumption view ``local`` (a
:class:`~imipath.planners.engine.online.LocalContext` whose window is the static window with the
seen obstacles' cells blocked, which is what A*_Local and D* Lite plan on), the static window
alone, and the seen obstacles by id (ids model tracking between frames; a planner may remember
earlier frames itself). It never sees the scene. The goal cell is never drawn blocked in the
static-assumption view (the static planners need a free goal); an obstacle standing on it is
still in ``obstacles``.

A planner with no move (``move=None``) waits while an obstacle is in view (it may clear the
way); with none in view the static map alone stops it and the episode ends, as a static
planner's would: ``Status.STALLED`` where the static map has a path to the goal, else
``Status.NO_PATH``.

The result's ``path`` has one cell per time step (a wait repeats the cell); ``length`` is its
geometric length (waits add 0); ``steps`` the time steps; ``info`` holds ``waits``,
``collisions`` (0 or 1), the collision's ``kind``/``obstacle``/``time`` when there was one,
``plan_time_s`` (time spent in the planner's decisions) and ``explored`` (node expansions).

:class:`SpaceTimeOracle` is the reference with full knowledge: space-time A* on the whole map
against the true obstacle trajectories (waiting allowed, STOP costs ``wait_cost`` = 0.25).
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from imipath.grid.core import Cell
from imipath.grid.moves import STOP, moved
from imipath.grid.scene import Scene, collision
from imipath.observe.window import WindowView, agent_window, check_fov, check_memory, seen_obstacles
from imipath.options import WEIGHT_MAX, as_generator, option, validate
from imipath.planners.engine.online import (
    Decided,
    Episode,
    LocalContext,
    LocalDecision,
    LocalPlanner,
    take_step,
)
from imipath.planners.engine.result import PlanResult, Status, gave_up
from imipath.registry import Registered
from imipath.search.spacetime import DEFAULT_WAIT_COST, scene_search, timed_length


@dataclass(frozen=True, kw_only=True)
class DynamicContext:
    """What a planner may look at when it decides at time ``t``.

    Attributes:
        local: the static-assumption context: its ``window`` is the static window with every
            seen obstacle's current cell blocked but the goal's (its knowledge observed it).
        static_window: ``(fov, fov)`` bool, the static map around the agent (out-of-map blocked).
        obstacles: seen obstacles, ``id -> window cell`` at time ``t``.
        time: ``t``, the steps taken so far (waits included).
    """

    local: LocalContext
    static_window: np.ndarray
    obstacles: Mapping[int, Cell]
    time: int


@dataclass(frozen=True, kw_only=True)
class DynamicStep:
    """One decision of a recorded episode (for animations).

    Attributes:
        time: ``t``.
        position: the agent's cell at ``t``, map coords.
        obstacles: every obstacle's cell at ``t`` (the world's, for drawing), map coords.
        seen: ids of the obstacles inside the window at ``t``.
        action: the action taken (a move index or STOP).
        plan: the planner's plan from the agent, map coords (may be empty).
        time_s: wall time of the decision (observation and planner), seconds.
    """

    time: int
    position: Cell
    obstacles: tuple[Cell, ...]
    seen: tuple[int, ...]
    action: int
    plan: tuple[Cell, ...]
    time_s: float


DynamicLocalPlanner = LocalPlanner[DynamicContext]
"""Decides one action (a move index, or STOP; ``None`` reads as STOP) per step."""


class StaticAssumption:
    """A static planner in a dynamic scene: it plans on the window with the seen obstacles as
    walls, replanning every step (no move: see the module docstring)."""

    def __init__(self, local: LocalPlanner) -> None:
        self.inner = local

    def reset(
        self, shape: tuple[int, int], start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> None:
        """Reset the wrapped planner."""
        self.inner.reset(shape, start, goal, rng=rng)

    def decide(self, ctx: DynamicContext) -> LocalDecision:
        """The wrapped planner's move on the static-assumption view."""
        return self.inner.decide(ctx.local)


def run_dynamic_episode(
    scene: Scene,
    local: DynamicLocalPlanner,
    *,
    name: str,
    fov: int = 11,
    memory: str = "none",
    max_steps: int | None = None,
    rng: np.random.Generator | int | None = None,
    info: Mapping[str, Any] | None = None,
    record: list[DynamicStep] | None = None,
) -> PlanResult:
    """Run one episode in ``scene`` under the ``fov x fov`` view (see the module docstring).

    Args:
        scene: the world (read here only: the planner gets :class:`DynamicContext` objects).
        local: the planner (reset first).
        name: recorded in the result.
        fov: odd window size >= 3.
        memory: the knowledge mode of the static-assumption view (``"none"`` or ``"seen"``).
        max_steps: time budget (waits count); ``None`` = ``H * W``.
        rng: passed to ``local.reset``; seed 0 when ``None``.
        info: extras recorded in ``PlanResult.info``.
        record: when given, one :class:`DynamicStep` per decision is appended to it (for
            animations and per-decision timings).

    Raises:
        ConfigError: bad ``fov``, ``memory`` or ``max_steps``.
    """
    fov = check_fov(fov)
    memory = check_memory(memory)
    t0 = time.perf_counter()
    frames = _Frames(scene, fov, record)
    ep = Episode(
        shape=scene.shape,
        start=scene.start,
        goal=scene.goal,
        local=local,
        fov=fov,
        memory=memory,
        max_steps=max_steps,
        rng=rng,
        corner_cutting=scene.corner_cutting,
        observers=(frames.keep,),
    )
    ep.trajectory.append(scene.start)
    extra: dict[str, Any] = {"fov": fov, "memory": memory, "max_steps": ep.budget, "collisions": 0}
    waits = 0
    while (
        k := take_step(ep, frames.observe(ep.position, len(ep.trajectory) - 1), frames)
    ) is not None:
        t, pos = frames.time, ep.position
        nxt = pos if k == STOP else moved(pos, k)
        waits += int(k == STOP)
        hit = collision(scene, t, pos, nxt)
        ep.trajectory.append(nxt)
        if hit is not None:
            status = Status.COLLISION
            extra.update(collisions=1, kind=hit[0], obstacle=hit[1], time=t + 1)
            break
    else:
        status = ep.ended
        if status is Status.STALLED:  # nothing in view could clear the way
            status = gave_up(scene.grid, ep.position, scene.goal)
        elif status is Status.COLLISION:
            extra.update(collisions=1, kind="wall", obstacle=-1, time=frames.time + 1)
    path = ep.trajectory
    extra.update(waits=waits, plan_time_s=frames.plan_time, explored=ep.explored)
    if info:
        extra.update(info)
    return PlanResult(
        status=status,
        path=tuple(path),
        length=timed_length(path),
        explored=ep.explored,
        steps=len(path) - 1,
        time_s=time.perf_counter() - t0,
        planner=name,
        replans=len(path) - 1,
        info=extra,
    )


class _Frames:
    """The scene as the agent sees it, one frame a step: the world hook of
    :func:`~imipath.planners.engine.online.take_step` (seen obstacles, STOP) and its recorder."""

    others: np.ndarray | None = None
    """No other agents: the seen obstacles are in the observed window itself."""

    def __init__(self, scene: Scene, fov: int, record: list[DynamicStep] | None) -> None:
        self.scene = scene
        self.view = WindowView(scene.grid, fov)
        self.record = record
        self.plan_time = 0.0
        """Seconds spent in the decisions (observation and planner), summed."""

    def observe(self, pos: Cell, t: int) -> np.ndarray:
        """The frame at time ``t`` with the agent at ``pos``: the ``(fov, fov)`` bool window the
        agent sees (static map, seen obstacles but on the goal)."""
        self.time = t
        self.walls = self.view.crop(pos)
        self.now = self.scene.positions(t)
        self.seen = seen_obstacles(self.now, pos, self.view.fov)
        return agent_window(self.walls, self.seen, pos, self.scene.goal)

    def context(self, ctx: LocalContext) -> DynamicContext:
        """The planner's context of this frame."""
        return DynamicContext(
            local=ctx, static_window=self.walls, obstacles=self.seen, time=self.time
        )

    def action(self, move: int | None) -> int | None:
        """No move waits while an obstacle is in view (it may clear the way)."""
        return STOP if move is None and self.seen else move

    def keep(self, decided: Decided) -> None:
        """Sum the decision's time; record it (``record`` given, an action taken)."""
        self.plan_time += decided.time_s
        if self.record is not None and decided.action is not None:
            self.record.append(
                DynamicStep(
                    time=self.time,
                    position=decided.context.position,
                    obstacles=tuple(self.now),
                    seen=tuple(self.seen),
                    action=decided.action,
                    plan=decided.decision.plan,
                    time_s=decided.time_s,
                )
            )


@dataclass(frozen=True, kw_only=True)
class SpaceTimeOracle(Registered):
    """Space-time A* with full knowledge of the obstacles' motion (the reference; not a
    partial-observability planner). Minimises length + ``wait_cost`` * waits among plans that
    arrive within ``max_steps`` (default ``H * W``).

    Attributes:
        wait_cost: cost of one STOP, > 0 (default 0.25 of a straight move).
        max_steps: the time horizon; ``None`` = ``H * W``.
    """

    wait_cost: float = option(DEFAULT_WAIT_COST, gt=0, le=WEIGHT_MAX)
    max_steps: int | None = option(None, ge=0)

    registry_name: ClassVar[str] = "dynamic_oracle"

    def __post_init__(self) -> None:
        validate(self)

    def plan_scene(
        self, scene: Scene, *, rng: np.random.Generator | int | None = None
    ) -> PlanResult:
        """The optimal timed path of ``scene`` (``Status.NO_PATH`` when none within the horizon)."""
        as_generator(rng)  # checked, unused: the search has no randomness
        t0 = time.perf_counter()
        found = scene_search(scene, wait_cost=float(self.wait_cost), max_steps=self.max_steps)
        path = found.path if found.found else (scene.start,)
        waits = sum(a == b for a, b in zip(path[:-1], path[1:], strict=True))
        return PlanResult(
            status=Status.SOLVED if found.found else Status.NO_PATH,
            path=path,
            length=timed_length(path),
            explored=found.explored,
            steps=len(path) - 1,
            time_s=time.perf_counter() - t0,
            planner=self.name,
            info={"cost": found.cost, "waits": waits, "collisions": 0},
        )

    def plan(
        self, grid: np.ndarray, start: Cell, goal: Cell, *, rng: np.random.Generator | None = None
    ) -> PlanResult:
        """The optimal path on a static map (a scene without obstacles)."""
        return self.plan_scene(Scene(grid=grid, start=start, goal=goal), rng=rng)
