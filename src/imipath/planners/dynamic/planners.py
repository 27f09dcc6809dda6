"""The planners of dynamic scenes, all under the same view (:mod:`.episode`).

- ``dynamic_astar_local`` / ``dynamic_dstar_lite``: A*_Local and D* Lite unchanged, replanning
  every step on the window with the seen obstacles' current cells as walls (the static
  assumption); when they have no move they wait while an obstacle is in view.
- ``dynamic_imipath_astar_local``: ImiPath_A*_Local in space-time inside the window. Each step
  it runs :func:`~imipath.search.spacetime.spacetime_astar` on the static window from the agent to
  ``g_local`` (or to the target of the shared ``"seen"`` recovery while the goal cue is stale,
  as A*_Local, its belief built from the static windows), up to ``horizon`` steps ahead, over the
  obstacles it sees now. Prediction, from each obstacle's track (its cells over the consecutive
  steps it was in view; ids model tracking): when the track repeats with a period ``P`` over at
  least ``max(2 P, 12)`` steps (a patrol, or an obstacle standing still, watched long enough), the
  period is continued; otherwise, at the next step every cell the obstacle can reach (its cell and
  its legal moves: the worst case of the one-cell rule, so that step is safe whatever it does),
  and later constant velocity (its last observed step, repeated while legal; a newly seen obstacle
  stays). The prior: phi over the nine actions, evaluated once per
  step at the agent's observation, charges ``mu * log((max_a phi(a) + eps) / (phi(a) + eps))``
  on every action ``a`` a plan takes before it leaves the agent's cell (its waits there and its
  first move), moves and STOP alike (the best-rated action costs nothing; a uniform phi is no
  term). The escape rule (``lookahead`` = 2): a first action must survive as many steps (up to
  ``lookahead``) as the best one does when every obstacle without an observed period may be on
  any cell it can reach by then (short of the full depth, more cells left open counts), so the
  agent keeps an escape route instead of being cornered; ``clearance`` (0, off) may charge a
  first action into a cell within two steps of such an obstacle. When no first action is safe,
  it takes the one that survives longest, then the one fewest obstacles can reach (their
  reachable cells weighed equally).
- ``dynamic_stapnet``: STAPNet alone: the most probable of the nine actions that are legal now
  (moves into walls or into a seen obstacle's current cell are masked; STOP is legal when an
  obstacle is in view).
- ``dynamic_oracle``: :class:`~.episode.SpaceTimeOracle` (full knowledge, the reference).

Every planner also answers ``plan(grid, start, goal)`` (a scene without obstacles), so the
registry and the warm-up treat it like any planner. :func:`scene_planner_spec` maps a static
planner's spec (``imipath_astar_local@mu=1``) to its dynamic counterpart.
"""

from __future__ import annotations

import dataclasses
from dataclasses import KW_ONLY, InitVar, dataclass, field
from typing import Any, ClassVar

import numpy as np

from imipath.errors import ConfigError
from imipath.grid.core import Cell, move_allowed
from imipath.grid.moves import MOVES, NUM_MOVES, STOP
from imipath.grid.scene import Scene, is_step
from imipath.observe.window import Knowledge
from imipath.options import WEIGHT_MAX, option
from imipath.planners.astar_local import ESCAPES, AStarLocalPlanner, make_recovery
from imipath.planners.dstar_lite import DStarLitePlanner
from imipath.planners.dynamic.episode import (
    DynamicContext,
    DynamicLocalPlanner,
    DynamicStep,
    StaticAssumption,
    run_dynamic_episode,
)
from imipath.planners.engine.online import LocalDecision, ViewOptions
from imipath.planners.engine.recovery import SeenRecovery
from imipath.planners.engine.result import PlanResult
from imipath.prior import DYNAMIC_MODEL, ActionPrior, check_model, resolve
from imipath.registry import SPEC_SEPARATOR
from imipath.search.spacetime import (
    ACTIONS,
    DEFAULT_WAIT_COST,
    MoveTable,
    action_between,
    spacetime_astar,
)

DYNAMIC_PREFIX = "dynamic_"
"""Registry names of the dynamic planners start with this."""

PREDICTIONS: tuple[str, ...] = ("velocity", "position")
"""How the space-time search moves the seen obstacles after the next step: constant velocity
(default) or constant position."""


@dataclass(frozen=True, kw_only=True)
class DynamicOnlinePlanner(ViewOptions):
    """Base of the registered dynamic planners: the view's options (``memory`` is that of the
    static-assumption view; ``max_steps`` counts waits too)."""

    registry_name: ClassVar[str] = "dynamic"

    def make_local(self) -> DynamicLocalPlanner:
        """A fresh per-step planner for one episode."""
        raise NotImplementedError

    def plan_scene(
        self,
        scene: Scene,
        *,
        rng: np.random.Generator | int | None = None,
        record: list[DynamicStep] | None = None,
    ) -> PlanResult:
        """One episode in ``scene`` (see :func:`~.episode.run_dynamic_episode`; ``record``
        receives its decisions)."""
        return run_dynamic_episode(
            scene,
            self.make_local(),
            name=self.name,
            rng=rng,
            info={"options": self.options()},
            record=record,
            **self.episode_options(),
        )

    def plan(
        self, grid: np.ndarray, start: Cell, goal: Cell, *, rng: np.random.Generator | None = None
    ) -> PlanResult:
        """An episode on a static map (a scene without obstacles)."""
        return self.plan_scene(Scene(grid=grid, start=start, goal=goal), rng=rng)


@dataclass(frozen=True, kw_only=True)
class DynamicAStarLocal(DynamicOnlinePlanner):
    """A*_Local under the static assumption.

    Attributes:
        escape: the stale-cue rule, as ``astar_local``'s (default ``"seen"``).
    """

    escape: str = option("seen", choices=ESCAPES)

    registry_name: ClassVar[str] = "dynamic_astar_local"

    def make_local(self) -> DynamicLocalPlanner:
        """A*_Local's per-step decision on the static-assumption view."""
        return StaticAssumption(AStarLocalPlanner(escape=self.escape))


@dataclass(frozen=True, kw_only=True)
class DynamicDStarLite(DynamicOnlinePlanner):
    """D* Lite under the static assumption (memory ``"seen"``: seen obstacles stay walls until
    the agent sees their cells free again)."""

    memory: str = "seen"

    registry_name: ClassVar[str] = "dynamic_dstar_lite"

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.memory != "seen":
            raise ConfigError(f"dynamic_dstar_lite always uses memory='seen', got {self.memory!r}")

    def make_local(self) -> DynamicLocalPlanner:
        """D* Lite's per-step decision on the static-assumption view."""
        return StaticAssumption(DStarLitePlanner())


MAX_PERIOD = 20
"""Longest obstacle period the space-time planner looks for in what it observed."""

MIN_REPEATS = 12
"""Observed steps a period must explain before it is trusted (and two full periods at least)."""


def observed_period(track: list[Cell]) -> int | None:
    """The smallest period ``P <= MAX_PERIOD`` with ``track[j] == track[j + P]`` over the last
    ``max(2 P, MIN_REPEATS)`` observations, or ``None`` (too short, or no period)."""
    n = len(track)
    for p in range(1, min(MAX_PERIOD, n // 2) + 1):
        span = max(2 * p, MIN_REPEATS)
        if span > n:
            break
        if track[-1] == track[-1 - p] and all(
            track[j] == track[j + p] for j in range(n - span, n - p)
        ):
            return p
    return None


WIDTH_SCALE = 1000.0
"""Divides the cells an escape route leaves open in the survival score (fewer than this fit in a
window, so the steps survived come first)."""


def reachable(win: np.ndarray, cell: Cell) -> list[Cell]:
    """``cell`` and the cells one legal move away on the static window ``win`` (where an
    obstacle on ``cell`` may be one step later, by the one-cell rule)."""
    return [cell] + [
        (cell[0] + int(MOVES[m, 0]), cell[1] + int(MOVES[m, 1]))
        for m in range(NUM_MOVES)
        if move_allowed(win, cell, m)
    ]


class ObservationTrack:
    """The agent's own observation at each step: encoder, history, one buffer."""

    def __init__(self, prior: ActionPrior) -> None:
        self.prior = prior
        fov = prior.encoder.fov
        self.obs = np.zeros((1, 4, fov, fov), dtype=np.float32)

    def probs(self, ctx: DynamicContext) -> np.ndarray:
        """phi ``(9,)`` at the agent's observation (``M_O`` = static window + seen obstacles)."""
        loc = ctx.local
        self.prior.encoder.encode(
            loc.window, loc.position, loc.start, loc.goal, loc.trajectory, out=self.obs[0]
        )
        return self.prior.action_probs(self.obs)[0]


@dataclass(eq=False)
class SpaceTimeLocalPlanner:
    """The per-step decision of ``dynamic_imipath_astar_local`` (see the module docstring).

    Args:
        prior: the action prior, or ``None`` for no prior term.
        horizon: time steps searched ahead, >= 1.
        mu: weight of the prior term, >= 0.
        eps: inside the log, > 0.
        wait_cost: cost of one STOP in the search.
        prediction: one of :data:`PREDICTIONS`.
        escape: the stale-cue rule shared with A*_Local (``"seen"`` or ``"none"``).
        clearance: extra cost of a first action into a cell two steps or less from an obstacle
            without an observed period (keeps the agent from being cornered), >= 0.
        lookahead: steps of the worst-case survival rule (:meth:`_survival`), >= 0; 0 = off.

    Attributes:
        walls: the knowledge of the static windows seen this episode, whose seen layer the
            recovery plans over (``None`` without a recovery or before the first decision).
    """

    prior: InitVar[ActionPrior | None]
    _: KW_ONLY
    horizon: int
    mu: float
    eps: float
    wait_cost: float
    prediction: str
    escape: str
    clearance: float
    lookahead: int = 0
    track: ObservationTrack | None = field(init=False)
    recovery: SeenRecovery | None = field(init=False)
    _tracks: dict[int, list[Cell]] = field(init=False, default_factory=dict)
    _seen_at: dict[int, int] = field(init=False, default_factory=dict)
    walls: Knowledge | None = field(init=False, default=None)

    def __post_init__(self, prior: ActionPrior | None) -> None:
        self.track = ObservationTrack(prior) if prior is not None else None
        self.recovery = make_recovery(self.escape)

    def reset(
        self, shape: tuple[int, int], start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> None:
        """Forget the previous episode's frames and recovery state."""
        del start, rng
        self._tracks, self._seen_at = {}, {}
        self.walls = None
        if self.recovery is not None:
            self.recovery.reset(goal)

    def _observe(self, ctx: DynamicContext) -> None:
        """Extend each seen obstacle's track (its map cells at consecutive steps; a track
        restarts when the obstacle was out of view the step before)."""
        loc = ctx.local
        for i, cell in ctx.obstacles.items():
            track = self._tracks.get(i)
            if track is None or self._seen_at.get(i) != ctx.time - 1:
                track = self._tracks[i] = []
            track.append(loc.to_map(cell))
            self._seen_at[i] = ctx.time
            del track[: -2 * MAX_PERIOD]

    def _forecast(self, track: list[Cell], win: np.ndarray, loc: Any) -> tuple[list[Cell], bool]:
        """Predicted map cells at ``k = 1..horizon`` and whether they repeat an observed period."""
        period = observed_period(track)
        out: list[Cell] = []
        if period is not None:
            seq = list(track)
            for _ in range(self.horizon):
                seq.append(seq[-period])
                out.append(seq[-1])
            return out, True
        last = track[-1]
        dr, dc = (0, 0)
        if self.prediction == "velocity" and len(track) >= 2:
            dr, dc = last[0] - track[-2][0], last[1] - track[-2][1]
        fov = win.shape[0]
        for _ in range(self.horizon):
            a = loc.to_window(last)
            b = (a[0] + dr, a[1] + dc)
            if 0 <= b[0] < fov and 0 <= b[1] < fov and is_step(win, a, b):
                last = loc.to_map(b)
            out.append(last)
        return out, False

    def _layers(
        self, ctx: DynamicContext
    ) -> tuple[list[set[Cell]], list[set[tuple[Cell, Cell]]], list[Cell]]:
        """Predicted obstacle cells per time ``k = 0..horizon`` and their steps, window coords
        (at ``k = 1`` every cell an obstacle without an observed period can reach), and the
        current window cells of the obstacles without an observed period."""
        loc, win = ctx.local, ctx.static_window
        cells: list[set[Cell]] = [set(ctx.obstacles.values())] + [
            set() for _ in range(self.horizon)
        ]
        steps: list[set[tuple[Cell, Cell]]] = [set() for _ in range(self.horizon)]
        wild: list[Cell] = []
        for i, now in ctx.obstacles.items():
            future, periodic = self._forecast(self._tracks[i], win, loc)
            prev = now
            for k, cell in enumerate(future, start=1):
                w = loc.to_window(cell)
                cells[k].add(w)
                steps[k - 1].add((prev, w))
                prev = w
            if not periodic:
                cells[1].update(reachable(win, now))
                wild.append(now)
        return cells, steps, wild

    def _survival(
        self,
        ctx: DynamicContext,
        table: MoveTable,
        cells: list[set[Cell]],
        steps: list[set[tuple[Cell, Cell]]],
        wild: list[Cell],
    ) -> np.ndarray | None:
        """``(9,)``: the steps (0 to ``lookahead``) each first action survives in the worst case,
        plus, short of the full depth, the cells still open at its last step / ``WIDTH_SCALE``;
        -1 for an illegal move; ``None`` when no obstacle without an observed period is near
        enough to matter (Chebyshev ``2 lookahead``).

        The worst case: an obstacle without an observed period may be on any cell within ``k``
        legal steps of its cell at ``k`` (its reachable set, grown one step per step); the others
        follow the prediction (``cells``, ``steps``). An action survives ``d`` steps when some
        timed path from it avoids those sets up to ``k = d``; entering a cell outside a grown set
        cannot swap with its obstacle. Surviving ``d >= 2`` steps now leaves, one step later, an
        action that survives ``d - 1`` whatever the obstacles did (if nothing new comes into
        view): the agent keeps an escape route instead of being cornered."""
        depth = min(self.lookahead, self.horizon)
        center = ctx.local.center
        if depth == 0 or not any(
            max(abs(o[0] - center[0]), abs(o[1] - center[1])) <= 2 * depth for o in wild
        ):
            return None
        win = ctx.static_window
        grown: list[set[Cell]] = [set(wild)]
        for _ in range(depth):
            grown.append({n for c in grown[-1] for n in reachable(win, c)})
        blocked = [grown[k] | cells[k] for k in range(depth + 1)]

        def steps_from(k: int, cell: Cell) -> list[Cell]:
            out = [n for _, n, _ in table.moves(cell)] + [cell]
            return [n for n in out if n not in blocked[k + 1] and (n, cell) not in steps[k]]

        survived = np.full(ACTIONS, -1.0)
        safe_first = set(steps_from(0, center))
        for a, first in [(a, n) for a, n, _ in table.moves(center)] + [(STOP, center)]:
            survived[a] = 0.0
            front = {first} if first in safe_first else set()
            k = 1
            while front:
                # short of the full depth, more cells left at the last step is more room
                survived[a] = k if k == depth else k + len(front) / WIDTH_SCALE
                if k == depth:
                    break
                front = {n for c in front for n in steps_from(k, c)}
                k += 1
        return survived

    def _target(self, ctx: DynamicContext) -> tuple[Cell, int]:
        """The window cell to search to (``g_local``, or the recovery's target) and the
        recovery's expansions."""
        loc = ctx.local
        rec = None
        if self.recovery is not None:
            # The recovery plans over the static windows seen (:attr:`walls`, the knowledge of
            # them): a moving obstacle is no wall to remember.
            if self.walls is None:
                self.walls = Knowledge(loc.knowledge.shape, loc.fov)
            self.walls.observe(ctx.static_window, loc.position)
            static = dataclasses.replace(loc, window=ctx.static_window, knowledge=self.walls)
            rec = self.recovery.step(static)
        if rec is not None and rec.target is not None:
            return rec.target, rec.explored
        return loc.to_window(loc.g_local), 0

    def decide(self, ctx: DynamicContext) -> LocalDecision:
        """Search space-time inside the window; execute the first action."""
        loc = ctx.local
        target, spent = self._target(ctx)
        first = np.zeros(ACTIONS)
        if self.track is not None:
            phi = self.track.probs(ctx)
            logp = np.log(phi.astype(np.float64) + self.eps)
            first += self.mu * (logp.max() - logp)  # 0 for the best-rated action
        table = MoveTable(ctx.static_window, corner_cutting=loc.corner_cutting)
        self._observe(ctx)
        if self.clearance > 0:
            first += self.clearance * self._near_unpredictable(ctx)
        cells, steps, wild = self._layers(ctx)
        survived = self._survival(ctx, table, cells, steps, wild)
        # Under the lookahead rule, a first action that survives fewer steps than the best one
        # is ruled out (ruled_out holds the cells such first actions enter).
        ruled_out: set[Cell] = set()
        if survived is not None:
            c = loc.center
            ruled_out = {
                c if a == STOP else (c[0] + int(MOVES[a, 0]), c[1] + int(MOVES[a, 1]))
                for a in range(ACTIONS)
                if 0 <= survived[a] < survived.max()
            }

        def conflict(k: int, a: Cell, b: Cell) -> bool:
            if k == 0 and b in ruled_out:
                return True
            return b in cells[k + 1] or (a != b and (b, a) in steps[k])

        found = spacetime_astar(
            table,
            loc.center,
            target,
            conflict,
            horizon=self.horizon,
            wait_cost=self.wait_cost,
            first_cost=first,
            terminal_at_horizon=True,
        )
        spent += found.explored
        if found.found and len(found.path) >= 2:
            return LocalDecision(
                move=action_between(found.path[0], found.path[1]),
                explored=spent,
                plan=tuple(loc.to_map(c) for c in found.path),
            )
        if not ctx.obstacles:
            return LocalDecision(move=None, explored=spent)  # the static map stops it
        return LocalDecision(move=self._least_risk(ctx, table, target, survived), explored=spent)

    def _near_unpredictable(self, ctx: DynamicContext) -> np.ndarray:
        """``(9,)``: 1 where the action's cell lies within two steps (Chebyshev 2) of an obstacle
        whose motion shows no period, else 0."""
        wild = [c for i, c in ctx.obstacles.items() if observed_period(self._tracks[i]) is None]
        r = ctx.local.center
        out = np.zeros(ACTIONS)
        for a in range(ACTIONS):
            dr, dc = (0, 0) if a == STOP else (int(MOVES[a, 0]), int(MOVES[a, 1]))
            cell = (r[0] + dr, r[1] + dc)
            out[a] = any(max(abs(cell[0] - o[0]), abs(cell[1] - o[1])) <= 2 for o in wild)
        return out

    def _least_risk(
        self, ctx: DynamicContext, table: MoveTable, target: Cell, survived: np.ndarray | None
    ) -> int:
        """No plan is safe: the action that survives the most steps in the worst case (when
        ``survived`` is given), then the one whose cell the fewest obstacles can reach next,
        weighing each obstacle's reachable cells equally (ties: closer to ``target``, then STOP
        first)."""
        win, center = ctx.static_window, ctx.local.center
        risk: dict[Cell, float] = {}
        for now in ctx.obstacles.values():
            reach = reachable(win, now)
            for cell in reach:
                risk[cell] = risk.get(cell, 0.0) + 1.0 / len(reach)
        field = table.field(target)
        options = [(STOP, center)] + [(k, nxt) for k, nxt, _ in table.moves(center)]
        lasts = np.zeros(ACTIONS) if survived is None else survived
        return min(options, key=lambda kc: (-lasts[kc[0]], risk.get(kc[1], 0.0), field[kc[1]]))[0]


@dataclass(frozen=True, kw_only=True)
class _ActionPriorPlanner(DynamicOnlinePlanner):
    """A dynamic planner with a 9-action prior, ``model`` (checked when made)."""

    model: str = DYNAMIC_MODEL

    def __post_init__(self) -> None:
        super().__post_init__()
        check_model(self.model)


@dataclass(frozen=True, kw_only=True)
class DynamicImiPathAStarLocal(_ActionPriorPlanner):
    """ImiPath_A*_Local in space-time inside the window (see the module docstring).

    Attributes:
        model: the 9-action prior: ``"dynamic"`` (shipped), a model path, or ``"uniform"``.
        horizon: steps searched ahead (default 11, the window's side).
        mu: weight of the prior term (0.1, chosen on validation scenes; docs/dynamic.md).
        eps: inside the log (1e-6).
        wait_cost: cost of one STOP in the search (0.25, as the oracle's).
        prediction: ``"velocity"`` (default) or ``"position"`` after the next step.
        escape: ``"seen"`` (default, the recovery shared with A*_Local) or ``"none"``.
        clearance: cost of a first action into a cell within two steps of an obstacle whose
            motion shows no period (0, off: chosen with ``lookahead`` on validation scenes).
        lookahead: the escape rule: a first action must survive, in the worst case of the
            obstacles without an observed period, as many steps (up to ``lookahead``) as the best
            one (2, chosen on validation scenes; 0 turns it off).
    """

    horizon: int = option(11, ge=1, le=1024)
    mu: float = option(0.1, ge=0, le=WEIGHT_MAX)
    eps: float = option(1e-6, gt=0, lt=1)
    wait_cost: float = option(DEFAULT_WAIT_COST, gt=0, le=WEIGHT_MAX)
    prediction: str = option("velocity", choices=PREDICTIONS)
    escape: str = option("seen", choices=("seen", "none"))
    clearance: float = option(0.0, ge=0, le=WEIGHT_MAX)
    lookahead: int = option(2, ge=0, le=64)

    registry_name: ClassVar[str] = "dynamic_imipath_astar_local"

    def make_local(self) -> DynamicLocalPlanner:
        """A fresh space-time window planner."""
        prior = None if self.mu == 0 else resolve(self.model, self.fov, kind="action")
        return SpaceTimeLocalPlanner(
            prior,
            horizon=self.horizon,
            mu=float(self.mu),
            eps=float(self.eps),
            wait_cost=float(self.wait_cost),
            prediction=self.prediction,
            escape=self.escape,
            clearance=float(self.clearance),
            lookahead=int(self.lookahead),
        )


class STAPNetDynamicStep:
    """The per-step decision of ``dynamic_stapnet``: the most probable legal action."""

    def __init__(self, prior: ActionPrior) -> None:
        self.track = ObservationTrack(prior)

    def reset(
        self, shape: tuple[int, int], start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> None:
        """No state between episodes."""

    def decide(self, ctx: DynamicContext) -> LocalDecision:
        """argmax of phi over the legal actions."""
        phi = self.track.probs(ctx).astype(np.float64)
        loc = ctx.local
        legal = np.ones(ACTIONS, dtype=bool)
        legal[STOP] = bool(ctx.obstacles)  # waiting helps only when something moves in view
        for k in range(NUM_MOVES):
            legal[k] = move_allowed(loc.window, loc.center, k, corner_cutting=loc.corner_cutting)
        return LocalDecision(move=int(np.argmax(np.where(legal, phi, -1.0))), explored=1)


@dataclass(frozen=True, kw_only=True)
class DynamicSTAPNet(_ActionPriorPlanner):
    """STAPNet alone over the nine actions.

    Attributes:
        model: the 9-action prior (``"dynamic"``, a path, or ``"uniform"``).
    """

    registry_name: ClassVar[str] = "dynamic_stapnet"

    def make_local(self) -> DynamicLocalPlanner:
        """A fresh per-step decision."""
        return STAPNetDynamicStep(resolve(self.model, self.fov, kind="action"))


def scene_planner_spec(spec: str) -> str:
    """The dynamic counterpart of a planner spec: ``astar_local@escape=none`` ->
    ``dynamic_astar_local@escape=none``, ``astar_global`` (full knowledge) -> ``dynamic_oracle``;
    a ``dynamic_`` spec is returned as it is."""
    if spec.startswith(DYNAMIC_PREFIX):
        return spec
    name, sep, rest = spec.partition(SPEC_SEPARATOR)
    return ("dynamic_oracle" if name == "astar_global" else DYNAMIC_PREFIX + name) + sep + rest
