"""An ORACLE decision prior for ImiPath_A*_Local: the bound on what any network can give.

phi(. | state_m) is uniform over the moves that keep a shortest path to the goal on the TRUE map
(the exact cost-to-go of :func:`~imipath.search.dijkstra.distance_field`), and ~0
elsewhere.
It reads the map the agent cannot see, so it is an upper bound only, never a planner: it is not
registered, and lives with the benchmarks. The search, the fusion rule, the recovery and every
option are ImiPath_A*_Local's own; only ``phi`` changes.

``state_m`` is replaced by the map cell ``m`` itself (the oracle needs nothing else), so the
per-episode cache keys on the cell.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

from imipath.grid.core import Cell
from imipath.observe.encode import ObservationEncoder
from imipath.planners.engine.online import LocalContext
from imipath.planners.engine.result import PlanResult
from imipath.planners.imipath_astar import ImiPathAStarLocal, ImiPathAStarLocalPlanner
from imipath.search.dijkstra import distance_field, optimal_moves
from imipath.search.prior_astar import CellState, StateFn


class OraclePrior:
    """phi uniform over the optimal moves toward ``goal`` on the true ``grid``.

    Args:
        grid: ``(H, W)`` bool, the true map.
        goal: the episode's goal.
        corner_cutting: the corner rule of the episode.
        fov: the encoder's window (the planner checks it).
    """

    def __init__(
        self, grid: np.ndarray, goal: Cell, *, corner_cutting: bool = False, fov: int = 11
    ) -> None:
        self.grid = np.asarray(grid, dtype=np.bool_)
        self.corner_cutting = corner_cutting
        self.field = distance_field(self.grid, goal, corner_cutting=corner_cutting)
        self.encoder = ObservationEncoder(fov=fov)

    def probs(self, obs: np.ndarray) -> np.ndarray:
        """``(B, 8)`` float32 for ``obs`` = ``(B, 2)`` map cells (uniform where none is optimal)."""
        out = np.full((obs.shape[0], 8), 1.0 / 8, dtype=np.float32)
        for b, (r, c) in enumerate(np.asarray(obs, dtype=np.int64).tolist()):
            if not np.isfinite(self.field[r, c]) or self.field[r, c] == 0:
                continue
            best = optimal_moves(self.grid, self.field, (r, c), corner_cutting=self.corner_cutting)
            if best.any():
                out[b] = best / best.sum()
        return out


class OracleLocalPlanner(ImiPathAStarLocalPlanner):
    """ImiPath_A*_Local's decision maker whose ``state_m`` is the cell ``m`` (for the oracle)."""

    def _state_fn(
        self,
        ctx: LocalContext,
        origin: Cell | None = None,
        cells: int | None = None,
        window_at: Callable[[Cell], np.ndarray] | None = None,
    ) -> StateFn:
        del cells, window_at
        return CellState(ctx.origin if origin is None else origin)


def oracle_plan(
    planner: ImiPathAStarLocal,
    grid: np.ndarray,
    start: Cell,
    goal: Cell,
    *,
    rng: np.random.Generator | None = None,
) -> PlanResult:
    """One episode of ``planner`` (its options: rho, mu, fusion, escape, ...) with the oracle."""
    prior = OraclePrior(grid, goal, corner_cutting=planner.corner_cutting, fov=planner.fov)
    opts: dict[str, Any] = {
        "rho": planner.rho,
        "mu": planner.mu,
        "eps": planner.eps,
        "fusion": planner.fusion,
        "escape": planner.escape,
        "lookahead": planner.lookahead,
        "visit_weight": planner.visit_weight,
        "recovery_prior": planner.recovery_prior,
        "local_goal": planner.local_goal,
        "accumulate": planner.accumulate,
    }
    local = OracleLocalPlanner(prior, **opts)
    result = planner.run_local(local, grid, start, goal, rng=rng)
    return dataclasses.replace(result, info={**result.info, "prior": local.cache.stats().as_dict()})
