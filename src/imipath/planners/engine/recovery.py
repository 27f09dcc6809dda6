"""Recovery when the goal cue is stale: plan over everything seen so far (prior-free, complete).

The paper is silent on what A*_Local does when ``g_local`` stops leading to the goal (a wall
wider than the view across the goal direction, a bug trap: the agent stalls or cycles), yet it
reports 100% SR. This module is our reading of that gap, usable by any local planner: it uses no
learned prior, so a baseline and its ImiPath variant can share it like for like.

:class:`SeenRecovery` keeps no map: its belief is the seen layer of the agent's knowledge
(:attr:`~imipath.observe.window.Knowledge.seen_blocked`, ``(H, W)`` bool: every cell ever seen,
unknown = free; the knowledge is fed the windows only, never the map). Each step it is handed the
:class:`~imipath.planners.engine.online.LocalContext` first:

- **enter** when the goal cue is stale (:func:`cue_stale`: ``g_local`` is the agent's cell or a
  cell of the trajectory, or the agent stands on a cell it had left before, i.e. it is cycling);
- **while active** follow an A* path (octile, optimal) on the belief map from the agent to the
  TRUE goal; the path is kept while every step of it is legal on the belief and searched again
  when a newly seen obstacle blocks one of its cells or one of its diagonal steps (the
  freespace assumption of D* Lite, with repeated A*);
- **leave** (``leave="record"``, default) when the agent is closer (octile) to the goal than at
  any earlier cell of its trajectory and the cue is no longer stale; ``leave="never"`` stays on
  until the goal.

The plan's search is the compiled A* (octile, prior-free) unless the planner plugs in its own
(``search``, a :data:`BeliefSearch`): ImiPath_A*_Local's option ``recovery_prior`` plugs its
prior-guided A*, so the prior ranks the nodes of the recovery's search too (the rule for
entering, following and leaving stays the shared one).

When active it returns a :class:`RecoveryDecision`: the move to execute (the plan's first step)
and the window target (the last plan cell before the plan first leaves the window), for a
planner that prefers to search the window itself. In a local planner::

    def reset(self, shape, start, goal, *, rng):
        self.recovery = SeenRecovery()
        self.recovery.reset(goal)

    def decide(self, ctx):
        if (rec := self.recovery.step(ctx)) is not None:
            return rec.as_local()  # or search the window to rec.target
        ...  # the planner's own rule

Completeness (the goal reachable from the start; moves are reversible, so it is reachable from
every cell the agent reaches). Let the planner execute :attr:`RecoveryDecision.move` whenever
the recovery is active, and otherwise any legal move (A*_Local always has one when the cue is
fresh: ``g_local`` is then a reachable window cell other than its own). The argument covers the
move only; a planner that searches to :attr:`RecoveryDecision.target` instead must check its SR.
1. An inactive phase ends in at most ``H * W`` steps: in it no step has a stale cue, so the agent
   never stands on a cell it had left before, i.e. every step enters a new cell. It ends in the
   goal or in an entry.
2. An active phase ends: the belief marks blocked only truly blocked cells, so a belief path to
   the goal exists from every cell the agent reaches. Between two re-searches the agent walks a
   fixed finite path, and a re-search follows a newly seen obstacle on it; the map has finitely
   many cells, so after finitely many re-searches the path is never invalidated again and is
   walked to the goal, unless the phase ends earlier by leaving.
3. Leaving happens finitely often: each leave is at a cell strictly closer to the goal than
   every earlier cell of the trajectory, so the distances at successive leaves strictly
   decrease, and they take at most ``H * W`` values.
Hence, after finitely many phases, an active phase runs to the goal. The episode's move budget
(``max_steps``, default ``H * W``) is a separate limit; the tests check 100% SR within it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from imipath.grid.core import Cell, grid_heuristic
from imipath.grid.moves import move_index, octile
from imipath.observe.window import check_choice
from imipath.planners.engine.online import LocalContext, LocalDecision
from imipath.search.astar import astar

LEAVE_RULES: tuple[str, ...] = ("record", "never")
"""When an active recovery hands back: ``"record"`` (closer to the goal than ever, cue fresh)
or ``"never"`` (follow the plan to the goal)."""


BeliefSearch = Callable[[np.ndarray, LocalContext], tuple[tuple[Cell, ...], int]]
"""``search(belief, ctx)`` -> (path from ``ctx.position`` to ``ctx.goal`` on the ``(H, W)`` bool
belief, map coords, empty when none; node expansions)."""


def astar_belief(belief: np.ndarray, ctx: LocalContext) -> tuple[tuple[Cell, ...], int]:
    """The default :data:`BeliefSearch`: the compiled A* with the grid's exact heuristic
    (octile, Manhattan at 4-connectivity: optimal on the belief)."""
    found = astar(
        belief,
        ctx.position,
        ctx.goal,
        heuristic=grid_heuristic(ctx.connectivity),
        corner_cutting=ctx.corner_cutting,
        connectivity=ctx.connectivity,
    )
    return tuple(found.path), found.explored


def cue_stale(ctx: LocalContext) -> bool:
    """The goal cue is stale: ``g_local`` was visited, or the agent is back on a cell it left.

    ``g_local == position`` (no move toward the cue exists) counts as visited.
    """
    before = set(ctx.trajectory[:-1])
    return ctx.position in before or ctx.g_local in before or ctx.g_local == ctx.position


@dataclass(frozen=True, kw_only=True, slots=True)
class RecoveryDecision:
    """What an active recovery does this step.

    Attributes:
        move: index into :data:`~imipath.grid.moves.MOVES` of the plan's first step; ``None``
            when the belief map admits no path to the goal (the goal is then unreachable).
        target: window coords of the last plan cell before the plan first leaves the window
            (reachable inside the window); ``None`` with ``move``.
        explored: A* expansions spent this step (0 while an earlier plan is followed).
        plan: the remaining plan in map coords, from the agent to the goal.
    """

    move: int | None
    target: Cell | None
    explored: int
    plan: tuple[Cell, ...]

    def as_local(self) -> LocalDecision:
        """The :class:`LocalDecision` that executes :attr:`move`."""
        return LocalDecision(move=self.move, explored=self.explored, plan=self.plan)


class SeenRecovery:
    """The ``"seen"`` recovery (see the module docstring); one object per episode.

    Call :meth:`step` with every step's context (also while inactive: it keeps the trajectory's
    record distance to the goal).

    Args:
        leave: one of :data:`LEAVE_RULES`.
        search: the belief search of the plans (default :func:`astar_belief`, prior-free).
    """

    def __init__(self, *, leave: str = "record", search: BeliefSearch = astar_belief) -> None:
        self.leave = check_choice("leave", leave, LEAVE_RULES)
        self.search = search
        self.goal: Cell = (0, 0)
        self.active = False
        self.entries = 0
        self._best = math.inf  # smallest octile distance to the goal over earlier cells
        self._seen_steps = 0  # trajectory cells already folded into _best
        self._plan: list[Cell] = []  # remaining plan, plan[0] = the agent's cell

    def reset(self, goal: Cell) -> None:
        """New episode toward ``goal``."""
        self.goal = goal
        self.active = False
        self.entries = 0
        self._best = math.inf
        self._seen_steps = 0
        self._plan = []

    def step(self, ctx: LocalContext) -> RecoveryDecision | None:
        """Update the mode; the recovery's decision when active, else ``None``."""
        here = octile(ctx.position, self.goal)
        best = self._record(ctx)
        if self.active and self.leave == "record" and here < best and not cue_stale(ctx):
            self.active = False
        elif not self.active and cue_stale(ctx):
            self.active = True
            self.entries += 1
            self._plan = []
        if not self.active:
            return None
        return self._follow(ctx)

    def _record(self, ctx: LocalContext) -> float:
        """The smallest octile distance to the goal over the trajectory before the agent's cell."""
        earlier = ctx.trajectory[:-1]
        for cell in earlier[self._seen_steps :]:
            self._best = min(self._best, octile(cell, self.goal))
        self._seen_steps = len(earlier)
        return self._best

    def _follow(self, ctx: LocalContext) -> RecoveryDecision:
        """The next move of a valid belief plan to the goal, searching a new one when needed."""
        explored = 0
        belief = ctx.knowledge.seen_blocked
        if not self._valid(belief, ctx.position, ctx.corner_cutting):
            path, explored = self.search(belief, ctx)
            self._plan = list(path)
        if len(self._plan) < 2:
            self._plan = []
            return RecoveryDecision(move=None, target=None, explored=explored, plan=())
        (r0, c0), (r1, c1) = self._plan[0], self._plan[1]
        plan = tuple(self._plan)
        self._plan.pop(0)  # the agent executes the move; plan[0] is then its cell again
        return RecoveryDecision(
            move=move_index(r1 - r0, c1 - c0),
            target=self._window_target(ctx, plan),
            explored=explored,
            plan=plan,
        )

    def _valid(self, b: np.ndarray, position: Cell, corner_cutting: bool) -> bool:
        """The kept plan starts at the agent and every step is legal on the belief ``b``."""
        if len(self._plan) < 2 or self._plan[0] != position:
            return False
        cells = np.asarray(self._plan)
        if b[cells[:, 0], cells[:, 1]].any():
            return False
        a, z = cells[:-1], cells[1:]
        diag = (a[:, 0] != z[:, 0]) & (a[:, 1] != z[:, 1])
        side_a = b[z[diag, 0], a[diag, 1]]  # (r + dr, c)
        side_b = b[a[diag, 0], z[diag, 1]]  # (r, c + dc)
        refused = (side_a & side_b) if corner_cutting else (side_a | side_b)
        return not bool(refused.any())

    @staticmethod
    def _window_target(ctx: LocalContext, plan: tuple[Cell, ...]) -> Cell:
        """Window coords of the last plan cell before the plan first leaves the window."""
        fov = ctx.fov
        last = ctx.center
        for cell in plan:
            i, j = ctx.to_window(cell)
            if not (0 <= i < fov and 0 <= j < fov):
                break
            last = (i, j)
        return last


__all__ = [
    "LEAVE_RULES",
    "BeliefSearch",
    "RecoveryDecision",
    "SeenRecovery",
    "astar_belief",
    "cue_stale",
]
