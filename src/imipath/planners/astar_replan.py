"""Replanning A* over the seen map: the optimistic planner, written the plain way (beyond the
paper).

Each decision follows a shortest path on the agent's belief (every cell ever seen, unknown =
free) from the agent to the goal, found by the compiled A* core with the octile heuristic. The
path is searched again from scratch whenever the view changed the belief; otherwise its next
move is taken (a suffix of a shortest path stays shortest while the belief stands). This is the
policy D* Lite (:mod:`imipath.planners.dstar_lite`) computes incrementally: both follow a shortest
path on the belief at every step, and differ only in which of several equal paths they take (and
so, later, in what they see).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from imipath.grid.core import Cell, grid_heuristic
from imipath.grid.moves import move_index
from imipath.planners.engine.online import (
    LocalContext,
    LocalDecision,
    LocalPlanner,
    SeenMapPlanner,
    require_seen,
)
from imipath.search.astar import astar

__all__ = ["AStarReplan", "AStarReplanPlanner"]


class AStarReplanPlanner:
    """The per-step side of :class:`AStarReplan` (a local planner)."""

    def __init__(self) -> None:
        self._plan: tuple[Cell, ...] = ()

    def reset(
        self, shape: tuple[int, int], start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> None:
        """Forget the previous episode's plan (the planner is deterministic)."""
        del shape, start, goal, rng
        self._plan = ()

    def decide(self, ctx: LocalContext) -> LocalDecision:
        """The next move of the current plan, replanned first if the belief changed.

        Raises:
            ConfigError: when the agent's knowledge does not keep every seen cell.
        """
        require_seen(ctx.knowledge, "astar_replan")
        explored = 0
        on_plan = len(self._plan) > 1 and self._plan[0] == ctx.position
        if not on_plan or ctx.knowledge.changed:
            found = astar(
                ctx.knowledge.belief,
                ctx.position,
                ctx.goal,
                heuristic=grid_heuristic(ctx.connectivity),
                corner_cutting=ctx.corner_cutting,
                connectivity=ctx.connectivity,
            )
            explored = found.explored
            self._plan = found.path
        if len(self._plan) < 2:
            return LocalDecision(move=None, explored=explored)
        (r0, c0), (r1, c1) = self._plan[0], self._plan[1]
        plan, self._plan = self._plan, self._plan[1:]
        return LocalDecision(move=move_index(r1 - r0, c1 - c0), explored=explored, plan=plan)


@dataclass(frozen=True, kw_only=True)
class AStarReplan(SeenMapPlanner):
    """A* over the seen map, replanned when the view changes it (registry name
    ``astar_replan``; beyond the paper; options as :class:`SeenMapPlanner`'s)."""

    registry_name: ClassVar[str] = "astar_replan"

    def make_local(self) -> LocalPlanner:
        """A fresh :class:`AStarReplanPlanner`."""
        return AStarReplanPlanner()
