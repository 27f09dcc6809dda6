"""The occupancy rule of ImiPath+ (``imipath_astar_local_plus@prior=occupancy``; beyond the
paper; docs/occupancy.md).

Each step the agent folds its ``fov x fov`` window into its seen map (known free, known blocked,
unknown) and plans to the TRUE goal over the whole map on expected costs
(:mod:`imipath.search.expected_cost`): entering an unknown cell costs ``d * (1 + lam * r(p))``,
``p`` the occupancy prior's ``P(blocked)`` there. It executes the plan's first move.

- The prior (one forward pass over the seen map) is computed again as ``refresh`` says:
  ``"obstacle"`` (when a newly seen cell is blocked, and at the first step) or ``"seen"`` (when
  any new cell is seen). Between refreshes the seen cells still enter the costs at once (free 1,
  blocked impassable): only the predictions of the unknown cells wait.
- The plan is searched again whenever the costs changed, i.e. whenever a new cell is seen (for
  ``p = 0`` too: the tie-break of :data:`~imipath.search.expected_cost.UNKNOWN_TIE` then prefers
  the newly seen cells; keeping the plan until a new blocked cell is seen measured 1.009x
  A*_Local's length on the validation instances instead of 1.005x), else the kept plan is
  followed.
- The window search of A*_Local with this cost-to-go as its exit cost returns the window part of
  this plan (inside the window every cell is known, so the plan's first move is that search's
  first move): one search over the dense cost array replaces both, with no callback per node.
- The plan always leads to the true goal over every seen cell, so A*_Local's ``seen`` recovery
  (which does exactly that while the goal cue is stale) has nothing to add: the rule is complete
  on every solvable map (each step either follows a fixed plan that strictly shortens, or
  follows a change of knowledge, of which there are at most ``H * W``).

Its ends (tests/test_occupancy_planner.py): ``p = 0`` (``model="uniform"``) is the freespace
planner, the prior-free twin; ``p`` = the true map walks a shortest path of the true map.
"""

from __future__ import annotations

import numpy as np

from imipath.grid.core import Cell
from imipath.grid.moves import move_index
from imipath.planners.online.context import LocalContext, LocalDecision
from imipath.prior.field import field_features
from imipath.prior.occupancy import OccupancyPrior
from imipath.search.expected_cost import cell_costs, expected_astar

OCCUPANCY_REFRESH: tuple[str, ...] = ("obstacle", "seen")
"""When the occupancy prior is computed again (module docstring)."""


class OccupancyLocalPlanner:
    """The per-step decision of the occupancy rule (a
    :class:`~imipath.planners.online.LocalPlanner`; module docstring).

    Args:
        prior: the occupancy prior.
        lam: weight of the risk in the unknown cells' cost.
        risk: one of :data:`~imipath.search.expected_cost.RISKS`.
        refresh: one of :data:`OCCUPANCY_REFRESH`.

    Attributes:
        p: ``(H, W)`` float32, the last prediction with the seen cells overwritten.
        calls: forward passes of the prior this episode.
        searches: expected-cost searches this episode.
    """

    def __init__(
        self, prior: OccupancyPrior, *, lam: float, risk: str, refresh: str = "obstacle"
    ) -> None:
        self.prior = prior
        self.lam, self.risk, self.refresh = float(lam), risk, refresh
        self.reset((1, 1), (0, 0), (0, 0), rng=np.random.default_rng(0))

    def reset(
        self, shape: tuple[int, int], start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> None:
        """New episode: nothing seen, no plan."""
        del start, rng
        self.goal = goal
        self.known = np.zeros(shape, dtype=np.bool_)
        self.blocked = np.zeros(shape, dtype=np.bool_)
        self.p = np.zeros(shape, dtype=np.float32)
        self.cost = np.ones(shape, dtype=np.float64)
        self.calls = 0
        self.searches = 0
        self._plan: list[Cell] = []

    def _fold(self, ctx: LocalContext) -> tuple[np.ndarray, bool]:
        """Copy the window's in-map part into the seen map: (newly seen mask of the window's
        in-map part, whether one of them is blocked) and its map slices."""
        (h, w), fov = self.known.shape, ctx.fov
        r0, c0 = ctx.origin
        rs, cs, re, ce = max(r0, 0), max(c0, 0), min(r0 + fov, h), min(c0 + fov, w)
        rows, cols = slice(rs, re), slice(cs, ce)
        part = ctx.window[rs - r0 : re - r0, cs - c0 : ce - c0]
        new = ~self.known[rows, cols]
        self.known[rows, cols] = True
        self.blocked[rows, cols] = part
        self._rows, self._cols = rows, cols
        return new, bool((part & new).any())

    def _predict(self) -> None:
        """One forward pass of the prior over the seen map."""
        feats = field_features(self.blocked, self.known, self.goal)
        self.p = np.asarray(self.prior.occupancy(feats), dtype=np.float32).copy()
        self.calls += 1

    def _costs(self) -> np.ndarray:
        p = self.p.copy()
        p[self.known] = self.blocked[self.known]
        p[self.goal] = 0.0  # the goal is free
        return cell_costs(self.known, self.blocked, p, lam=self.lam, kind=self.risk)

    def decide(self, ctx: LocalContext) -> LocalDecision:
        """Fold the window in; refresh the prior and search again as the rules say; the plan's
        first move."""
        new, new_blocked = self._fold(ctx)
        first = self.calls == 0
        if first or new_blocked or (self.refresh == "seen" and new.any()):
            self._predict()
        cost = self._costs()
        spent = 0
        changed = first or not np.array_equal(cost, self.cost)
        self.cost = cost
        if changed or not self._plan or self._plan[0] != ctx.position:
            path, _, spent = expected_astar(
                cost,
                ctx.position,
                ctx.goal,
                corner_cutting=ctx.corner_cutting,
                connectivity=ctx.connectivity,
            )
            self.searches += 1
            self._plan = list(path)
        if len(self._plan) < 2:
            self._plan = []
            return LocalDecision(move=None, explored=spent)
        plan = tuple(self._plan)
        (r0, c0), (r1, c1) = plan[0], plan[1]
        self._plan.pop(0)
        return LocalDecision(move=move_index(r1 - r0, c1 - c0), explored=spent, plan=plan)


__all__ = ["OCCUPANCY_REFRESH", "OccupancyLocalPlanner"]
