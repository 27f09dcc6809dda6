"""A*_Global: A* with the octile heuristic on the full map (spec §7); Manhattan at
``connectivity=4``.

The search itself is the compiled core of :mod:`imipath.search.astar`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from imipath.grid.core import (
    CONNECTIVITIES,
    Cell,
    diagonal_need,
    grid_heuristic,
    validate_grid,
    validate_query,
)
from imipath.options import as_generator, option, validate
from imipath.planners.engine.result import PlanResult, Status
from imipath.registry import registered_name
from imipath.search.astar import HEURISTICS, astar_core


@dataclass(frozen=True, kw_only=True)
class AStarGlobal:
    """A*_Global: plain A* with the octile heuristic on the full map (spec §7).

    The optimal reference and the expert of the demonstrations. It reads the whole map, so it is
    not a partial-observability planner.

    Attributes:
        corner_cutting: the corner rule; False (default) is the MovingAI rule, under which the
            ``.scen`` optimal lengths hold.
        connectivity: 8 (default) or 4 (straight moves only, POGEMA's world).
    """

    corner_cutting: bool = False
    connectivity: int = option(8, choices=CONNECTIVITIES)

    def __post_init__(self) -> None:
        validate(self)

    @property
    def name(self) -> str:
        """The spec this planner was made from (default ``"astar_global"``)."""
        return registered_name(self, "astar_global")

    def plan(
        self,
        grid: np.ndarray,
        start: Cell,
        goal: Cell,
        *,
        rng: np.random.Generator | None = None,
    ) -> PlanResult:
        """Plan from ``start`` to ``goal`` on the full map.

        Args:
            grid: ``(H, W)`` bool, True = blocked.
            start: ``(row, col)``.
            goal: ``(row, col)``.
            rng: ignored (the search is deterministic).

        Returns:
            ``Status.SOLVED`` with the optimal path, or ``Status.NO_PATH`` with ``path = (start,)``,
            ``length = 0`` and ``steps = 0`` when the goal is unreachable.

        Raises:
            MapError: invalid grid.
            QueryError: start or goal out of bounds or blocked.
        """
        t0 = time.perf_counter()
        arr = validate_grid(grid)
        start, goal = validate_query(arr, start, goal)
        as_generator(rng)  # checked, unused
        kind = HEURISTICS[grid_heuristic(self.connectivity)]
        need = diagonal_need(self.corner_cutting, self.connectivity)
        found, path, length, explored = astar_core(
            arr, start[0], start[1], goal[0], goal[1], kind, 1.0, need
        )
        cells: tuple[Cell, ...] = tuple(map(tuple, path.tolist())) if found else (start,)
        elapsed = time.perf_counter() - t0
        return PlanResult(
            status=Status.SOLVED if found else Status.NO_PATH,
            path=cells,
            length=float(length) if found else 0.0,
            explored=int(explored),
            steps=len(cells) - 1,
            time_s=elapsed,
            planner=self.name,
            replans=0,
        )
