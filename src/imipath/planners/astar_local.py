"""A*_Local: A* inside the ``fov x fov`` window, one move per replan (spec §7, the paper).

At each step the agent runs A* on the current window only (cells outside it cannot be searched)
from its own cell to ``g_local`` with ``f(n) = g(n) + h_local(n)``, ``h_local`` = Manhattan
distance to ``g_local`` (as in the paper; Manhattan is not admissible on an 8-connected grid, so
the local path need not be the shortest), then executes the first move of that path.

With memory ``"none"`` the paper's rule can stall: when the agent itself is the reachable window
cell closest to P'_g (a wall across the goal direction, a bug trap) ``g_local`` is the agent's own
cell and no move exists; it can also cycle between a few cells. ``escape`` says what A*_Local
does then (beyond the paper, which is silent here yet reports 100% SR):

- ``"seen"`` (default, our reading of the paper's 100% SR): the prior-free recovery of
  :mod:`imipath.planners.engine.recovery`. When the goal cue is stale the agent follows an A* plan
  to the true goal over every cell it has seen (unknown = free) until it is closer to the goal
  than ever before and the cue is fresh; complete on every solvable map. ImiPath_A*_Local shares
  it.
- ``"none"``: the paper's literal rule (stalls and cycles stay failures).
- ``"unvisited"``: whenever ``g_local`` is a cell of the executed trajectory, retarget to the
  reachable unvisited window cell closest (octile) to P'_g (ties: closer to the goal, then
  row-major); not complete (it can circle).

Every rule uses only the windows and the trajectory, which the agent knows.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from imipath.grid.core import Cell
from imipath.options import option
from imipath.planners.engine.online import (
    LocalContext,
    LocalDecision,
    LocalPlanner,
    OnlinePlanner,
    first_move_decision,
    nearest_unvisited,
)
from imipath.planners.engine.recovery import SeenRecovery
from imipath.search.astar import astar

ESCAPES: tuple[str, ...] = ("seen", "none", "unvisited")
"""What A*_Local does when the goal cue is stale: plan over everything seen (default), nothing
(the paper) or retarget to an unvisited window cell."""


def make_recovery(escape: str) -> SeenRecovery | None:
    """The shared recovery object of an escape rule (``"seen"``), else ``None``."""
    return SeenRecovery() if escape == "seen" else None


class AStarLocalPlanner:
    """The per-step decision of A*_Local (a :class:`~imipath.planners.engine.online.LocalPlanner`).

    Args:
        escape: one of :data:`ESCAPES` (docs/closed_loop.md).
    """

    def __init__(self, escape: str = "seen") -> None:
        self.escape = escape
        self.recovery = make_recovery(escape)

    def reset(
        self, shape: tuple[int, int], start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> None:
        """A*_Local keeps no state between steps; the recovery starts afresh."""
        del start, rng
        if self.recovery is not None:
            self.recovery.reset(goal)

    def decide(self, ctx: LocalContext) -> LocalDecision:
        """Search the window from the agent to ``g_local``; take the first move."""
        if self.recovery is not None and (rec := self.recovery.step(ctx)) is not None:
            return rec.as_local()
        src = ctx.center
        dst = ctx.to_window(ctx.g_local)
        if self.escape == "unvisited" and ctx.g_local in set(ctx.trajectory):
            dst = nearest_unvisited(ctx) or dst
        if dst == src:
            return LocalDecision(move=None, explored=0)
        found = astar(
            ctx.window,
            src,
            dst,
            heuristic="manhattan",
            corner_cutting=ctx.corner_cutting,
            connectivity=ctx.connectivity,
        )
        return first_move_decision(ctx, found.found, found.path, found.explored)


@dataclass(frozen=True, kw_only=True)
class AStarLocal(OnlinePlanner):
    """A*_Local under the ``fov x fov`` view (registry name ``astar_local``).

    Attributes:
        fov: window size, odd, 3..2047 (the paper: 11).
        memory: knowledge mode; A*_Local searches the current window only, so the mode does not
            change its moves (it is recorded, and the loop keeps the knowledge either way).
        max_steps: move budget per episode; ``None`` = ``H * W``.
        corner_cutting: allow diagonal moves past one blocked corner (default off).
        connectivity: 8 (default) or 4 (straight moves only; Manhattan is then exact on an empty
            window, so the window path is a shortest one).
        escape: ``"seen"`` (default: plan over every seen cell while the goal cue is stale,
            :mod:`imipath.planners.engine.recovery`), ``"none"`` (the paper) or ``"unvisited"``
            (head for the reachable unvisited window cell closest to P'_g).
    """

    escape: str = option("seen", choices=ESCAPES)

    registry_name: ClassVar[str] = "astar_local"
    connectivities: ClassVar[tuple[int, ...]] = (4, 8)

    def make_local(self) -> LocalPlanner:
        """A fresh per-step decision maker."""
        return AStarLocalPlanner(escape=self.escape)
