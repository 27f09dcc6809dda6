"""D* Lite under the partial view (spec §3 and §7, beyond the paper).

S. Koenig and M. Likhachev, "D* Lite", Proc. AAAI-02, pp. 476-483, 2002. The incremental search
itself is compiled (:class:`imipath.search.dstar_lite.DStarLiteSearch`); this module is its
per-step side. The graph is the agent's belief map with the freespace assumption (unknown = free)
and memory ``"seen"`` (every cell ever seen stays known). Because the belief is optimistic (its
blocked cells are a subset of the true ones), ``rhs(s_start) = inf`` proves that the goal cannot
be reached on the true map either.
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
    SeenMapPlanner,
    require_seen,
)
from imipath.search.dstar_lite import TIES, DStarLiteSearch

__all__ = ["DStarLite", "DStarLitePlanner", "DStarLiteSearch"]


class DStarLitePlanner:
    """The per-step side of D* Lite (a :class:`~imipath.planners.engine.online.LocalPlanner`).

    The first decision of an episode builds a :class:`DStarLiteSearch` on the belief and runs
    the initial search; every later one moves ``s_start`` to the agent, takes in the cells the
    view changed and, only if there were any, replans incrementally. The move is the first step
    of the current shortest path on the belief; ``None`` once the belief proves the goal cut off.
    """

    def __init__(self, tie: str = "order") -> None:
        self.tie = tie
        self._goal: Cell | None = None
        self.search: DStarLiteSearch | None = None

    def reset(
        self, shape: tuple[int, int], start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> None:
        """Forget the previous episode (D* Lite is deterministic; ``rng`` is unused)."""
        del shape, start, rng
        self._goal = goal
        self.search = None

    def decide(self, ctx: LocalContext) -> LocalDecision:
        """Replan on the agent's belief if it changed; take the first move of the path.

        Raises:
            ConfigError: when the agent's knowledge does not keep every seen cell.
        """
        require_seen(ctx.knowledge, "D* Lite")
        belief = ctx.knowledge.belief
        if self.search is None:
            goal = ctx.goal if self._goal is None else self._goal
            self.search = DStarLiteSearch(
                belief,
                ctx.position,
                goal,
                corner_cutting=ctx.corner_cutting,
                connectivity=ctx.connectivity,
                tie=self.tie,
            )
            expanded = self.search.compute_shortest_path()
        else:
            self.search.move_to(ctx.position)
            # Only the current window changes the belief between two decisions.
            (r0, c0), fov = ctx.origin, ctx.fov
            changed = self.search.update_belief(belief, region=(r0, r0 + fov, c0, c0 + fov))
            expanded = self.search.compute_shortest_path() if changed else 0
        return LocalDecision(move=self.search.next_move(), explored=expanded)


@dataclass(frozen=True, kw_only=True)
class DStarLite(SeenMapPlanner):
    """D* Lite under the ``fov x fov`` view (registry name ``dstar_lite``; beyond the paper;
    the other options as :class:`SeenMapPlanner`'s).

    Attributes:
        memory: always ``"seen"``: D* Lite plans on the belief of every cell ever seen (unknown =
            free); any other value is rejected.
        tie: which of equally short next moves to take: ``"order"`` (default, the first in move
            order) or ``"goal"`` (the one whose cell is nearest the goal in a straight line;
            beyond the original algorithm, docs/scale.md).
    """

    tie: str = option("order", choices=TIES)

    registry_name: ClassVar[str] = "dstar_lite"

    def make_local(self) -> LocalPlanner:
        """A fresh :class:`DStarLitePlanner`."""
        return DStarLitePlanner(self.tie)
