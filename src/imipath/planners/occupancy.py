"""The occupancy rule of ImiPath+ (``imipath_astar_local_plus@prior=occupancy``; beyond the
paper; docs/occupancy.md).

Each step the agent reads its seen map (known free, known blocked, unknown: the seen layer of its
knowledge, :attr:`~imipath.observe.window.Knowledge.seen_blocked`) and plans to the TRUE goal
over the whole map on expected costs (:mod:`imipath.search.expected_cost`): entering an unknown
cell costs ``d * (1 + lam * r(p))``, ``p`` the occupancy prior's ``P(blocked)`` there. It
executes the plan's first move.

- The prior (one forward pass over the seen map) is computed again as ``refresh`` says:
  ``"obstacle"`` (when a newly seen cell is blocked, and at the first step) or ``"seen"`` (when
  any new cell is seen). Between refreshes the seen cells still enter the costs at once (free 1,
  blocked impassable): only the predictions of the unknown cells wait.
- **Self-check** (``check`` not ``None``; DESIGN §13): every cell that comes into view tests
  what the prior said about it before it was seen. The rule keeps, on this map, the squared
  error of those predictions and of the map's running density (the base rate of the cells seen
  before them, Laplace-smoothed: the prediction of a prior that knows nothing but the density),
  and weighs the risk by the prior's Brier skill over that base rate, ``s = max(0, 1 - E_prior /
  E_base)``, starting from full trust and moving to ``s`` as evidence comes in: ``lam_eff = lam
  * (check + n * s) / (check + n)`` over the ``n`` cells checked (``n = 0``: ``lam``). A prior
  that predicts no better than the density (an unfamiliar family) drifts to ``lam_eff = 0``,
  the prior-free twin; the true map keeps ``lam`` throughout, so both ends below hold with
  the self-check too.
- **Completeness.** Where the prior calls cells certainly blocked (``p = 1``, impassable) and
  they cut the goal off, the step searches again on the seen map alone (the twin's costs), so
  no prior can stall the rule on a solvable map.
- The cost array is kept over the episode and brought up to date where it can have changed:
  the last window's cells (what was seen) and the blocks the prior computed again (all of the
  map for a whole-map pass, or when the self-check changed the risk's weight); every value is
  the one a whole-map :func:`~imipath.search.expected_cost.cell_costs` gives (it is elementwise).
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
from imipath.observe.window import Knowledge
from imipath.planners.engine.online.context import LocalContext, LocalDecision
from imipath.prior.field import field_features
from imipath.prior.occupancy import ChangedTiles, FreespaceOccupancy, OccupancyPrior
from imipath.search.dijkstra import GrowingDistance
from imipath.search.expected_cost import cell_costs, expected_astar

OCCUPANCY_REFRESH: tuple[str, ...] = ("obstacle", "seen")
"""When the occupancy prior is computed again (module docstring)."""


class OccupancyLocalPlanner:
    """The per-step decision of the occupancy rule (a
    :class:`~imipath.planners.engine.online.LocalPlanner`; module docstring).

    Args:
        prior: the occupancy prior.
        lam: weight of the risk in the unknown cells' cost.
        risk: one of :data:`~imipath.search.expected_cost.RISKS`.
        refresh: one of :data:`OCCUPANCY_REFRESH`.
        check: the self-check's pseudo-cells (module docstring); ``None``: no self-check, the
            risk keeps ``lam``.
        whole_map_side: maps up to this side get the prior in one pass over the whole map;
            on larger ones it is recomputed only where its input changed
            (:class:`~imipath.prior.occupancy.ChangedTiles`; a prior with a ``radius``) and the
            cost-to-go input is repaired where new walls cut it
            (:class:`~imipath.search.dijkstra.GrowingDistance`); ``None``: the whole map always.

    Attributes:
        p: ``(H, W)`` float32, the last prediction (raw at the unknown cells).
        checked: cells whose prediction was tested when they came into view.
        error_prior, error_base: summed squared errors at those cells of the prior and of the
            running density.
        calls: predictions this episode (each one pass, or the changed tiles' passes).
        searches: expected-cost searches this episode.
    """

    def __init__(
        self,
        prior: OccupancyPrior,
        *,
        lam: float,
        risk: str,
        refresh: str = "obstacle",
        check: float | None = None,
        whole_map_side: int | None = None,
    ) -> None:
        self.prior = prior
        self.lam, self.risk, self.refresh, self.check = float(lam), risk, refresh, check
        self.whole_map_side = whole_map_side
        self.reset((1, 1), (0, 0), (0, 0), rng=np.random.default_rng(0))

    def reset(
        self, shape: tuple[int, int], start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> None:
        """New episode: nothing seen, no plan."""
        del start, rng
        self.goal = goal
        radius = getattr(self.prior, "radius", None)
        big = self.whole_map_side is not None and max(shape) > self.whole_map_side
        self._net: OccupancyPrior = (
            ChangedTiles(self.prior, radius) if big and isinstance(radius, int) else self.prior
        )
        self._distance = GrowingDistance(np.zeros(shape, np.bool_), goal) if big else None
        self.p = np.zeros(shape, dtype=np.float32)
        self.cost = np.ones(shape, dtype=np.float64)
        self._lam_used = -1.0  # the risk weight self.cost was computed with (-1: none yet)
        self.calls = 0
        self.searches = 0
        self.checked = 0
        self.error_prior = self.error_base = 0.0
        self._plan: list[Cell] = []

    def _newly_seen(self, knowledge: Knowledge) -> tuple[np.ndarray, bool]:
        """The last window's in-map part: (its newly seen cells, a mask over it; whether one of
        them is blocked). Scores the prior's predictions there."""
        before = knowledge.seen_before
        rows, cols = before.rows, before.cols
        part = knowledge.seen_blocked[rows, cols]
        new = ~before.seen
        if self.calls and new.any():
            seen = int(knowledge.seen.sum()) - int(new.sum())
            blocked = int(knowledge.seen_blocked.sum()) - int(part.sum())
            blocked += int(before.blocked.sum())
            self._score(self.p[rows, cols][new], part[new], seen, blocked)
        return new, bool((part & new).any())

    def _score(self, predicted: np.ndarray, truth: np.ndarray, seen: int, blocked: int) -> None:
        """Add the newly seen cells' squared errors: the prior's ``predicted`` and the running
        density of the ``seen`` cells seen before them, ``blocked`` of them blocked (Laplace),
        against ``truth`` (bool)."""
        if not truth.size:
            return
        base = (blocked + 1) / (seen + 2)
        y = truth.astype(np.float64)
        self.error_prior += float(((predicted - y) ** 2).sum())
        self.error_base += float(((base - y) ** 2).sum())
        self.checked += int(truth.size)

    @property
    def trust(self) -> float:
        """The risk's weight relative to ``lam``, in ``[0, 1]``: 1 without the self-check, else
        the Brier skill shrunk toward 1 by ``check`` pseudo-cells (module docstring)."""
        if self.check is None or self.checked == 0:
            return 1.0
        skill = max(0.0, 1.0 - self.error_prior / self.error_base) if self.error_base else 1.0
        return (self.check + self.checked * skill) / (self.check + self.checked)

    def _predict(self, knowledge: Knowledge) -> list[tuple[slice, slice]]:
        """One forward pass of the prior over the seen map; the parts of the map whose
        prediction it may have changed."""
        self.calls += 1
        if type(self.prior) is FreespaceOccupancy:  # itself, not a subclass that may read
            return []  # p = 0 whatever the seen map: nothing to compute
        feats = field_features(knowledge.seen_blocked, knowledge.seen, self.goal, self._distance)
        self.p = np.asarray(self._net.occupancy(feats), dtype=np.float32).copy()
        if isinstance(self._net, ChangedTiles):
            return self._net.written
        return [(slice(None), slice(None))]

    def _update_costs(self, knowledge: Knowledge, parts: list[tuple[slice, slice]]) -> bool:
        """Compute :attr:`cost` again on ``parts`` (all of it when the risk's weight changed);
        whether a value changed."""
        lam = self.lam * self.trust
        if lam != self._lam_used:
            parts, self._lam_used = [(slice(None), slice(None))], lam
        (h, w), (gr, gc) = self.p.shape, self.goal
        changed = False
        for rows, cols in parts:
            known, blocked = knowledge.seen[rows, cols], knowledge.seen_blocked[rows, cols]
            (r0, r1, _), (c0, c1, _) = rows.indices(h), cols.indices(w)
            p = self.p[rows, cols].copy()
            if r0 <= gr < r1 and c0 <= gc < c1:
                p[gr - r0, gc - c0] = 0.0  # the goal is free
            cost = cell_costs(known, blocked, p, lam=lam, kind=self.risk)
            changed = changed or not np.array_equal(cost, self.cost[rows, cols])
            self.cost[rows, cols] = cost
        return changed

    def _search(self, cost: np.ndarray, ctx: LocalContext) -> tuple[tuple[Cell, ...], int]:
        """One expected-cost search from the agent to the goal: (path, explored)."""
        path, _, spent = expected_astar(
            cost,
            ctx.position,
            ctx.goal,
            corner_cutting=ctx.corner_cutting,
            connectivity=ctx.connectivity,
        )
        self.searches += 1
        return path, spent

    def decide(self, ctx: LocalContext) -> LocalDecision:
        """Score the newly seen cells; refresh the prior and search again as the rules say; the
        plan's first move."""
        k = ctx.knowledge
        new, new_blocked = self._newly_seen(k)
        first = self.calls == 0
        parts = [(k.seen_before.rows, k.seen_before.cols)]  # where the seen layer changed
        if first or new_blocked or (self.refresh == "seen" and new.any()):
            parts += self._predict(k)
        changed = self._update_costs(k, parts) or first
        spent = 0
        if changed or not self._plan or self._plan[0] != ctx.position:
            path, spent = self._search(self.cost, ctx)
            if not path and self.lam * self.trust > 0.0:
                # the prior's impassable cells (p = 1) cut the goal off: the seen map alone
                twin = cell_costs(k.seen, k.seen_blocked, None)
                path, more = self._search(twin, ctx)
                spent += more
            self._plan = list(path)
        if len(self._plan) < 2:
            self._plan = []
            return LocalDecision(move=None, explored=spent)
        plan = tuple(self._plan)
        (r0, c0), (r1, c1) = plan[0], plan[1]
        self._plan.pop(0)
        return LocalDecision(move=move_index(r1 - r0, c1 - c0), explored=spent, plan=plan)


__all__ = ["OCCUPANCY_REFRESH", "OccupancyLocalPlanner"]
