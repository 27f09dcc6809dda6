"""One step of every episode under the view: budget -> observe -> decide -> legality.

:func:`take_step` is the step the static episode
(:func:`~imipath.planners.engine.online.run_episode`), the dynamic scenes
(:func:`~imipath.planners.dynamic.episode.run_dynamic_episode`, through a :class:`WorldHook`) and
:meth:`~imipath.planners.engine.navigator.Navigator.step` run. It decides; the caller moves the
agent (appends its new cell to :attr:`Episode.trajectory`). The rules, stated here once:

- **Budget**: ``max_steps`` is a non-negative integer or ``None`` (``H * W``); it counts
  decisions (a wait is one), and the step ends the episode ``MAX_STEPS`` once they are spent.
- **Generator**: ``rng`` goes through :func:`~imipath.options.as_generator` (``None`` = seed 0).
- **Give up**: a planner with no move (and, in a scene, nothing in view to wait for) ends the
  episode ``STALLED``; whoever holds the true map turns that into ``NO_PATH`` where no path
  exists (:func:`~imipath.planners.engine.result.gave_up`), the navigator never does.
- **Legality**: a move index outside :data:`~imipath.grid.moves.MOVES` or one the window forbids
  ends the episode ``COLLISION`` (:attr:`Episode.collision_move`); in a scene STOP is legal.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import InitVar, dataclass, field
from typing import Protocol

import numpy as np

from imipath.errors import ConfigError
from imipath.grid.core import Cell, move_allowed
from imipath.grid.moves import NUM_MOVES, STOP
from imipath.observe.window import Knowledge
from imipath.options import as_generator
from imipath.planners.engine.online.context import LocalContext, LocalDecision, LocalPlanner
from imipath.planners.engine.result import Status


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
    others: np.ndarray | None = None,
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
        others: ``(fov, fov)`` bool, the cells other agents hold now (:meth:`Knowledge.observe`).

    Raises:
        ConfigError: a window of the wrong shape, or an agent cell off the map.
    """
    pos = trajectory[-1]
    knowledge.observe(window, pos, others=others)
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


def check_max_steps(max_steps: object, shape: tuple[int, int]) -> int:
    """The decision budget on a map of ``shape`` (``(H, W)``): ``max_steps``; ``None`` = ``H * W``.

    Raises:
        ConfigError: not a non-negative integer or ``None``.
    """
    if max_steps is None:
        return shape[0] * shape[1]
    if isinstance(max_steps, bool) or not isinstance(max_steps, int | np.integer) or max_steps < 0:
        raise ConfigError(f"max_steps must be a non-negative integer or None, got {max_steps!r}")
    return int(max_steps)


@dataclass(frozen=True, kw_only=True)
class Decided:
    """One decision of an episode, as the observers of :attr:`Episode.observers` get it.

    Attributes:
        context: the step's view (in a scene: the static-assumption view, seen obstacles
            blocked), what the world hook builds the planner's context from.
        decision: the local planner's answer.
        action: the action to execute (a move index, or STOP in a scene); ``None`` when the
            episode ends at this step without one.
        time_s: wall time of the observation and the decision, seconds.
    """

    context: LocalContext
    decision: LocalDecision
    action: int | None
    time_s: float


DecisionObserver = Callable[[Decided], None]
"""``observer(decided)``: called once per decision, before its legality is checked (recording)."""


class WorldHook(Protocol):
    """What a world with more than the static map adds to one step (a dynamic scene's frame)."""

    walls: np.ndarray
    """``(fov, fov)`` bool, the static window a move's legality is read on."""

    others: np.ndarray | None
    """``(fov, fov)`` bool, the cells other agents hold now, or ``None`` (the knowledge takes
    them into its seen layer only: :meth:`~imipath.observe.window.Knowledge.observe`)."""

    def context(self, ctx: LocalContext) -> object:
        """The context the local planner decides on, built from the step's static view."""
        ...

    def action(self, move: int | None) -> int | None:
        """The action of the planner's answer (``None``: no move, the episode gives up)."""
        ...


@dataclass(kw_only=True, eq=False)
class Episode:
    """The state of one episode under the view, what :func:`take_step` reads and updates.

    Built from the map size ``shape`` (``(H, W)`` cells), ``fov``, ``memory``, ``max_steps``
    and ``rng``: the budget checked, the knowledge empty, ``local`` reset with
    ``as_generator(rng)``; the trajectory starts empty (the caller appends the start).

    Attributes:
        start: episode start, map coords.
        goal: episode goal, map coords.
        local: the local planner.
        corner_cutting: the diagonal-move rule.
        connectivity: the world's moves, 8 or 4.
        projection: how an outside goal becomes ``g_local``.
        observers: called with every decision (:data:`DecisionObserver`).
        knowledge: the agent's knowledge.
        budget: decisions allowed (:func:`check_max_steps`).
        trajectory: cells ``p_0..p_t``; whoever moves the agent appends its cell.
        decisions: decisions taken so far.
        explored: node expansions summed over them.
        status: ``None`` while the episode runs.
        collision_move: the illegal move that ended it (``COLLISION`` only).

    Raises:
        ConfigError: a bad ``max_steps`` or ``rng``.
    """

    shape: InitVar[tuple[int, int]]
    fov: InitVar[int]
    memory: InitVar[str]
    max_steps: InitVar[object] = None
    rng: InitVar[object] = None
    start: Cell
    goal: Cell
    local: LocalPlanner
    corner_cutting: bool = False
    connectivity: int = 8
    projection: str = "polar"
    observers: tuple[DecisionObserver, ...] = ()
    knowledge: Knowledge = field(init=False)
    budget: int = field(init=False)
    trajectory: list[Cell] = field(default_factory=list)
    decisions: int = 0
    explored: int = 0
    status: Status | None = None
    collision_move: int | None = None

    def __post_init__(
        self, shape: tuple[int, int], fov: int, memory: str, max_steps: object, rng: object
    ) -> None:
        self.budget = check_max_steps(max_steps, shape)
        self.local.reset(shape, self.start, self.goal, rng=as_generator(rng))
        self.knowledge = Knowledge(shape, fov, memory)

    @property
    def ended(self) -> Status:
        """The status of the ended episode.

        Raises:
            ConfigError: the episode is still running.
        """
        if self.status is None:
            raise ConfigError("the episode is still running; step it until it ends")
        return self.status

    @property
    def position(self) -> Cell:
        """The agent's cell ``p_t``."""
        return self.trajectory[-1]


def take_step(ep: Episode, window: np.ndarray, world: WorldHook | None = None) -> int | None:
    """One step of ``ep`` with the agent at ``ep.position``.

    Args:
        ep: the episode (its counters, knowledge and status are updated).
        window: ``(fov, fov)`` bool, True = blocked, what the agent sees at its cell (in a scene:
            the static window with the seen obstacles).
        world: the scene's frame, or ``None`` on a static map.

    Returns:
        The action to execute (a move index; in a scene also STOP), or ``None`` when the episode
        ended at this step (``ep.status`` says why: ``SOLVED``, ``MAX_STEPS``, ``STALLED`` or
        ``COLLISION``).
    """
    if ep.position == ep.goal:
        ep.status = Status.SOLVED
        return None
    if ep.decisions >= ep.budget:
        ep.status = Status.MAX_STEPS
        return None
    tic = time.perf_counter()
    ctx = observe_step(
        ep.knowledge,
        window,
        ep.start,
        ep.goal,
        ep.trajectory,
        corner_cutting=ep.corner_cutting,
        connectivity=ep.connectivity,
        projection=ep.projection,
        others=None if world is None else world.others,
    )
    decision = ep.local.decide(ctx if world is None else world.context(ctx))
    spent = time.perf_counter() - tic
    ep.decisions += 1
    ep.explored += int(decision.explored)
    move = None if decision.move is None else int(decision.move)
    action = move if world is None else world.action(move)
    for observer in ep.observers:
        observer(Decided(context=ctx, decision=decision, action=action, time_s=spent))
    if action is None:
        ep.status = Status.STALLED
        return None
    if world is not None and action == STOP:
        return action
    walls = ctx.window if world is None else world.walls
    cc, conn = ep.corner_cutting, ep.connectivity
    if not (
        0 <= action < NUM_MOVES
        and move_allowed(walls, ctx.center, action, corner_cutting=cc, connectivity=conn)
    ):
        ep.status = Status.COLLISION
        ep.collision_move = action
        return None
    return action
