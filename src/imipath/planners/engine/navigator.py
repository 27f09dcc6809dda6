"""The step-wise navigator (spec §12): hand it what the robot senses, get the next move.

A :class:`Navigator` wraps any online planner for a robot in a closed loop. The robot calls
:meth:`Navigator.reset` with its start and goal cells, then, once per step, :meth:`Navigator.step`
with the cell it stands on and the ``fov x fov`` occupancy window its sensor sees there; the
answer is the index of the move to execute (into :data:`~imipath.grid.moves.MOVES`), or ``None``
when the episode is over (:attr:`Navigator.status` says why). The navigator never sees the map:
it keeps its own :class:`~imipath.observe.window.Knowledge` and history, fed from the windows.

Each step is :func:`~imipath.planners.engine.online.take_step`, the step
:func:`~imipath.planners.engine.online.run_episode` runs (the same observation, local planner,
budget and end rules), so a robot that executes every move exactly gets the trajectory ``plan()``
gives on the true map.

A window may mark cells unknown (``-1``): they are read as free, the freespace assumption of the
paper, or as blocked with ``unknown="blocked"``.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from imipath.errors import ConfigError, MapError, PathError, QueryError
from imipath.grid.core import Cell, as_cell, free_cell, move_allowed, validate_grid
from imipath.grid.moves import MOVE_NAMES, NUM_MOVES, moved, octile
from imipath.observe.window import WindowView, check_choice
from imipath.planners.engine.online import Decided, Episode, OnlinePlanner, take_step
from imipath.planners.engine.result import PlanResult, Status, gave_up

UNKNOWN = -1
"""Window code of a cell the sensor could not see (``0`` free, ``1`` blocked)."""

UNKNOWN_RULES: tuple[str, ...] = ("free", "blocked")
"""How an unknown window cell is read: free (the freespace assumption) or blocked."""


@dataclass(frozen=True, kw_only=True)
class NavStep:
    """One decision of a :class:`Navigator`, kept in :attr:`Navigator.history`.

    Attributes:
        position: the robot's cell, map coords.
        window: ``(fov, fov)`` bool, True = blocked, the window as the planner read it.
        g_local: the local goal of this step, map coords.
        move: the move chosen (``None``: the planner had none, or an illegal one, see ``status``).
        plan: the local plan from ``position``, map coords (may be empty).
        explored: node expansions spent on this decision.
        known: ``(H, W)`` bool, cells the robot knew after observing (``record=True`` only).
        belief: ``(H, W)`` bool, known blocked cells after observing (``record=True`` only).
    """

    position: Cell
    window: np.ndarray
    g_local: Cell
    move: int | None
    plan: tuple[Cell, ...]
    explored: int
    known: np.ndarray | None = None
    belief: np.ndarray | None = None


def _not_online(planner: object) -> ConfigError:
    return ConfigError(
        f"the navigator needs an online planner (one under the fov view), got {planner!r}"
    )


class Navigator:
    """Closed-loop decisions of an online planner from the robot's own windows.

    Args:
        planner: an online planner, or its spec (``"imipath_astar_local"``,
            ``"astar_local@escape=none"``).
        shape: map size ``(H, W)`` in cells (the robot's workspace).
        model: the decision prior of a learned planner (``"default"``, ``"uniform"``, a checkpoint
            path); only with a spec.
        unknown: how a window cell marked ``-1`` is read, ``"free"`` (default) or ``"blocked"``.
        record: keep the known and belief maps of every step in :attr:`history` (for animations).
        **options: further planner options, with a spec (``fov=11``, ``memory="seen"``...).

    Raises:
        ConfigError: an unknown spec or option, a planner that is not online, a bad ``shape``.
    """

    def __init__(
        self,
        planner: str | OnlinePlanner,
        shape: tuple[int, int],
        *,
        model: str | None = None,
        unknown: str = "free",
        record: bool = False,
        **options: Any,
    ) -> None:
        if isinstance(planner, str):
            from imipath.planners.engine.registry import make_planner, planner_spec

            known = planner_spec(planner).values()
            if known is not None and "fov" not in known:  # a planner that sees the whole map
                raise _not_online(planner)
            planner = make_planner(planner, model=model, **options)  # type: ignore[assignment]
        elif model is not None or options:
            raise ConfigError("model and planner options go with a spec, not a planner object")
        if not isinstance(planner, OnlinePlanner):
            raise _not_online(getattr(planner, "name", planner))
        self.planner: OnlinePlanner = planner
        self.unknown = check_choice("unknown", unknown, UNKNOWN_RULES)
        self.record = bool(record)
        self.shape = _check_shape(shape)
        self.history: list[NavStep] = []
        self.time_s = 0.0
        self._episode: Episode | None = None

    @property
    def fov(self) -> int:
        """Window size the navigator expects (the planner's)."""
        return self.planner.fov

    @property
    def trajectory(self) -> tuple[Cell, ...]:
        """The cells reported so far, ``p_0..p_t``."""
        return () if self._episode is None else tuple(self._episode.trajectory)

    @property
    def status(self) -> Status | None:
        """How the episode ended; ``None`` while it runs (or before :meth:`reset`)."""
        return None if self._episode is None else self._episode.status

    def reset(
        self,
        start: Cell,
        goal: Cell,
        *,
        rng: np.random.Generator | None = None,
        shape: tuple[int, int] | None = None,
    ) -> None:
        """Start an episode from ``start`` to ``goal``.

        Args:
            start: start cell ``(row, col)``.
            goal: goal cell ``(row, col)``.
            rng: the local planner's generator or seed (stochastic planners); seed 0 when
                ``None``, as in ``plan()``.
            shape: a new map size ``(H, W)``, when the workspace changed.

        Raises:
            QueryError: a start or goal off the map.
        """
        if shape is not None:
            self.shape = _check_shape(shape)
        p = self.planner
        self._episode = Episode(
            shape=self.shape,
            start=self._in_map(start, "start"),
            goal=self._in_map(goal, "goal"),
            local=p.make_local(),
            rng=rng,
            observers=(self._keep,),
            **p.episode_options(),
        )
        self.history = []
        self.time_s = 0.0

    def step(self, position: Cell, window: np.ndarray) -> int | None:
        """The move to execute from ``position``, given the window seen there.

        Args:
            position: the robot's cell ``(row, col)`` (re-localised; it need not be where the
                last move should have led; the same cell again adds nothing to the trajectory).
            window: ``(fov, fov)`` occupancy centred at ``position``: bool (True = blocked) or
                integers ``0`` free, ``1`` blocked, ``-1`` unknown; outside the map blocked.

        Returns:
            The move index, or ``None`` when the episode ended at this step: ``status`` is
            ``SOLVED`` (``position`` is the goal), ``MAX_STEPS`` (the planner's ``max_steps``
            decisions spent, default ``H * W``), ``STALLED`` (the planner has no move; the
            navigator never sees the whole map, so :func:`drive` on a simulated robot tells
            ``NO_PATH`` where no path exists) or ``COLLISION`` (it chose a move the window
            forbids).

        Raises:
            ConfigError: no episode started, or the episode is over.
            QueryError: ``position`` off the map.
            MapError: a window of the wrong shape or with values other than -1, 0, 1.
        """
        ep = self._episode
        if ep is None:
            raise ConfigError("call reset(start, goal) before step()")
        if ep.status is not None:
            raise ConfigError(f"the episode is over ({ep.status.value}); call reset()")
        t0 = time.perf_counter()
        pos = self._in_map(position, "position")
        blocked = self._read_window(window)
        if not ep.trajectory or ep.trajectory[-1] != pos:
            ep.trajectory.append(pos)  # a robot that did not move adds no cell
        move = take_step(ep, blocked)
        self.time_s += time.perf_counter() - t0
        return move

    def _keep(self, decided: Decided) -> None:
        """Append the decision to :attr:`history`."""
        ctx, decision = decided.context, decided.decision
        self.history.append(
            NavStep(
                position=ctx.position,
                window=ctx.window,
                g_local=ctx.g_local,
                move=decided.action,
                plan=tuple(decision.plan),
                explored=int(decision.explored),
                known=ctx.knowledge.known.copy() if self.record else None,
                belief=ctx.knowledge.belief.copy() if self.record else None,
            )
        )

    def result(self) -> PlanResult:
        """The episode as a :class:`PlanResult` (``path`` = the cells reported, ``length`` the
        octile length along them, ``replans`` = decisions).

        Raises:
            ConfigError: the episode is still running (``status`` is ``None``).
        """
        ep = self._episode
        if ep is None or ep.status is None:
            raise ConfigError("the episode is still running; step() until it returns None")
        p = self.planner
        info: dict[str, Any] = {"fov": p.fov, "memory": p.memory, "max_steps": ep.budget}
        if ep.collision_move is not None:
            info["collision_move"] = ep.collision_move
        info["options"] = p.options()
        path = tuple(ep.trajectory)
        return PlanResult(
            status=ep.status,
            path=path,
            length=float(sum(octile(a, b) for a, b in zip(path, path[1:], strict=False))),
            explored=ep.explored,
            steps=len(path) - 1,
            time_s=self.time_s,
            planner=p.name,
            replans=ep.decisions,
            info=info,
        )

    def _in_map(self, value: object, name: str) -> Cell:
        cell = as_cell(value, name)
        h, w = self.shape
        if not (0 <= cell[0] < h and 0 <= cell[1] < w):
            raise QueryError(
                f"{name} {cell} is outside the {h}x{w} map (rows 0..{h - 1}, cols 0..{w - 1})"
            )
        return cell

    def _read_window(self, window: object) -> np.ndarray:
        arr = np.asarray(window)
        fov = self.fov
        if arr.shape != (fov, fov):
            raise MapError(f"window must have shape ({fov}, {fov}), got {arr.shape}")
        if arr.dtype == np.bool_:
            return arr.copy()
        if not np.issubdtype(arr.dtype, np.integer) or not np.isin(arr, (-1, 0, 1)).all():
            raise MapError(
                "window values must be bool, or integers -1 (unknown), 0 free, 1 blocked"
            )
        return (arr == 1) | ((arr == UNKNOWN) & (self.unknown == "blocked"))


def _check_shape(shape: object) -> tuple[int, int]:
    try:
        h, w = (int(v) for v in shape)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        raise ConfigError(f"shape must be two positive integers (H, W), got {shape!r}") from None
    if h < 1 or w < 1:
        raise ConfigError(f"shape must be two positive integers (H, W), got {shape!r}")
    return h, w


class SimulatedRobot:
    """A robot on a true map: it senses the window at its cell and executes moves, with slip.

    Slip (beyond the paper, for robustness checks): with probability ``slip`` an executed move
    turns 45 degrees to one side (uniform), when that move is legal; otherwise the robot stays
    where it is. The robot is re-localised exactly: :attr:`position` is its true cell.

    Args:
        grid: the true map ``(H, W)`` bool, True = blocked.
        position: the starting cell (free).
        fov: window size of the sensor, odd, >= 3.
        slip: slip probability in ``[0, 1]``.
        rng: the slip's generator (``default_rng(0)`` when ``None``); no draw when ``slip == 0``.
        corner_cutting: the diagonal-move rule of the robot's motion.

    Raises:
        MapError, QueryError: bad map or start cell.
        ConfigError: bad ``fov`` or ``slip``.
    """

    def __init__(
        self,
        grid: np.ndarray,
        position: Cell,
        *,
        fov: int,
        slip: float = 0.0,
        rng: np.random.Generator | None = None,
        corner_cutting: bool = False,
    ) -> None:
        self.grid = validate_grid(grid)
        self.position: Cell = free_cell(self.grid, position, "position")
        self.view = WindowView(self.grid, fov)
        if isinstance(slip, bool) or not isinstance(slip, int | float) or not 0 <= slip <= 1:
            raise ConfigError(f"slip must be a probability in [0, 1], got {slip!r}")
        self.slip = float(slip)
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.corner_cutting = bool(corner_cutting)
        self.slips = 0

    def sense(self) -> np.ndarray:
        """The ``(fov, fov)`` bool window at the robot's cell (out of the map blocked)."""
        return self.view.crop(self.position)

    def execute(self, move: int) -> Cell:
        """Execute move ``move`` (index into :data:`~imipath.grid.moves.MOVES`); the new cell.

        Raises:
            PathError: ``move`` is not a move index, or it leads into a blocked cell or off the
                map (or cuts a corner the rule forbids).
        """
        if (
            isinstance(move, bool)
            or not isinstance(move, int | np.integer)
            or not (0 <= move < NUM_MOVES)
        ):
            raise PathError(f"move must be an index 0..{NUM_MOVES - 1}, got {move!r}")
        cc = self.corner_cutting
        if not move_allowed(self.grid, self.position, int(move), corner_cutting=cc):
            target = moved(self.position, int(move))
            raise PathError(
                f"move {MOVE_NAMES[move]} from {self.position} enters {target}, "
                "a blocked or off-map cell"
            )
        k = int(move)
        if self.slip > 0 and self.rng.random() < self.slip:
            self.slips += 1
            k = (k + (1 if self.rng.random() < 0.5 else -1)) % NUM_MOVES
            if not move_allowed(self.grid, self.position, k, corner_cutting=cc):
                return self.position
        self.position = moved(self.position, k)
        return self.position


def drive(
    navigator: Navigator,
    robot: SimulatedRobot,
    goal: Cell,
    *,
    rng: np.random.Generator | None = None,
) -> PlanResult:
    """Run one closed-loop episode of ``navigator`` on ``robot`` from its cell to ``goal``.

    Args:
        navigator: the navigator (reset here).
        robot: the simulated robot; its current cell is the start.
        goal: goal cell ``(row, col)``.
        rng: the planner's generator (see :meth:`Navigator.reset`).

    Returns:
        :meth:`Navigator.result` of the episode; a stall is ``NO_PATH`` where the robot's map
        has no path from its cell to ``goal``.
    """
    navigator.reset(robot.position, goal, rng=rng, shape=robot.grid.shape)
    while (move := navigator.step(robot.position, robot.sense())) is not None:
        robot.execute(move)
    result = navigator.result()
    if result.status is Status.STALLED:
        return dataclasses.replace(result, status=gave_up(robot.grid, robot.position, goal))
    return result


__all__ = ["UNKNOWN", "NavStep", "Navigator", "SimulatedRobot", "drive"]
