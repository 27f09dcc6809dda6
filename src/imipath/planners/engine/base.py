"""The planner protocol shared by every planner."""

from __future__ import annotations

import logging
from typing import Protocol, runtime_checkable

import numpy as np

from imipath.errors import ImipathError
from imipath.grid.core import Cell
from imipath.planners.engine.result import PlanResult

logger = logging.getLogger(__name__)

_WARMUP_GRID = np.zeros((5, 5), dtype=bool)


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


def warm_up(planner: Planner) -> None:
    """Plan once on an empty 5x5 map, so loading compiled code stays out of the first timed query.

    A planner that rejects so small a map is left cold (it then warms up on its first query).
    """
    try:
        planner.plan(_WARMUP_GRID, (0, 0), (4, 4), rng=np.random.default_rng(0))
    except ImipathError as exc:
        logger.debug("warm-up of %s skipped: %s", getattr(planner, "name", planner), exc)
