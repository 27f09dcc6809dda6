"""TransPath's guidance maps (spec §9): the exact targets and the oracle guidance.

- **CF**, the correction factor ``cf(n) = h_octile(n) / h*(n)`` (``h*`` the exact cost to the
  goal; 1 at the goal and on cells that cannot reach it).
- **PPM**, the path probability map: 1 on every optimal path, ``C* / (g*(n) + h*(n))`` elsewhere
  (the cost of the best path through ``n``), values below :data:`PPM_CUTOFF` set to 0 (and 0 on
  blocked and unreachable cells).

:func:`cf_target` and :func:`ppm_target` compute the exact maps from Dijkstra fields
(:func:`~imipath.search.dijkstra.distance_field`): they are the training targets and, through
``model="oracle"``, a guidance of their own that shows the ceiling of each search rule. A planner
reads either map through :func:`imipath.prior.resolve` (kinds ``"cf"`` and ``"ppm"``), like every
other prior. The searches that read the maps are in :mod:`imipath.planners.transpath`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from imipath.errors import QueryError
from imipath.grid.core import Cell
from imipath.search.dijkstra import distance_field

KINDS: tuple[str, ...] = ("cf", "ppm")
"""The two guidance maps."""

PPM_CUTOFF = 0.95
"""PPM values below this are set to 0 (spec §9)."""

ORACLE = "oracle"
"""The ``model`` value that uses the exact targets instead of a network."""

DEFAULT_MODELS: dict[str, str] = {"cf": "transpath_cf", "ppm": "transpath_ppm"}
"""The shipped network of each kind (``imipath/model/pretrained/transpath/NAME.onnx``)."""


def octile_field(shape: tuple[int, int], goal: Cell) -> np.ndarray:
    """Octile distance from every cell of a ``shape`` map to ``goal``, ``(H, W)`` float64."""
    rows, cols = np.indices(shape)
    dr = np.abs(rows - goal[0])
    dc = np.abs(cols - goal[1])
    return np.maximum(dr, dc) + (math.sqrt(2.0) - 1.0) * np.minimum(dr, dc)


def cf_target(grid: np.ndarray, goal: Cell, *, corner_cutting: bool = False) -> np.ndarray:
    """The exact correction factor ``h_octile / h*`` of every cell, ``(H, W)`` float32 in (0, 1].

    1 at the goal and on blocked cells and cells that cannot reach the goal (there the octile
    heuristic is left as it is).

    Raises:
        MapError: invalid grid.
        QueryError: goal out of bounds or blocked.
    """
    field = distance_field(grid, goal, corner_cutting=corner_cutting)
    h = octile_field(field.shape, goal)
    out = np.ones(field.shape, dtype=np.float64)
    ok = np.isfinite(field) & (field > 0)
    out[ok] = h[ok] / field[ok]
    return out.astype(np.float32)


def ppm_target(
    grid: np.ndarray,
    start: Cell,
    goal: Cell,
    *,
    corner_cutting: bool = False,
    rtol: float = 1e-9,
) -> np.ndarray:
    """The exact path probability map of a query, ``(H, W)`` float32 in {0} U [0.95, 1].

    ``C* / (g*(n) + h*(n))``, exactly 1 where the best path through ``n`` is optimal (within
    ``rtol`` relative), 0 below :data:`PPM_CUTOFF`, on blocked cells and on cells off the
    start's component.

    Raises:
        MapError: invalid grid.
        QueryError: start or goal out of bounds or blocked, or the goal unreachable.
    """
    to_goal = distance_field(grid, goal, corner_cutting=corner_cutting)
    best = to_goal[start]
    if not np.isfinite(best):
        raise QueryError(f"the goal {goal} cannot be reached from the start {start}")
    through = distance_field(grid, start, corner_cutting=corner_cutting) + to_goal
    out = np.zeros(through.shape, dtype=np.float64)
    ok = np.isfinite(through)
    out[ok] = best / np.maximum(through[ok], 1e-12)
    out[ok & (through <= best * (1.0 + rtol))] = 1.0
    out[out < PPM_CUTOFF] = 0.0
    return out.astype(np.float32)


@dataclass(frozen=True)
class OracleGuidance:
    """The exact targets as guidance (:func:`cf_target`, :func:`ppm_target`)."""

    kind: str
    corner_cutting: bool = False

    def predict(self, grid: np.ndarray, start: Cell, goal: Cell) -> np.ndarray:
        """The exact CF or PPM of the query."""
        if self.kind == "cf":
            return cf_target(grid, goal, corner_cutting=self.corner_cutting)
        return ppm_target(grid, start, goal, corner_cutting=self.corner_cutting)
