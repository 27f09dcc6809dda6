"""The planner protocol shared by every planner."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from imipath.grid.core import Cell
from imipath.planners.result import PlanResult


@runtime_checkable
class Planner(Protocol):
    """Anything that answers a start/goal query on an occupancy grid.

    ``grid`` is the true map ``(H, W)`` bool, True = blocked. A planner under partial
    observability reads it only through its view (the no-peeking rule, spec §3); a global
    planner reads it whole. ``rng`` seeds stochastic planners and is ignored by the others.
    """

    @property
    def name(self) -> str:
        """The registry name (e.g. ``"astar_global"``)."""
        ...

    def plan(
        self, grid: np.ndarray, start: Cell, goal: Cell, *, rng: np.random.Generator | None = None
    ) -> PlanResult:
        """Plan from ``start`` to ``goal``; running out of budget is a result, not an error."""
        ...
