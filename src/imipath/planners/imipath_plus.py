"""ImiPath+: the paper's planners with a learned prior and rules of our choosing (beyond the paper).

``imipath_astar_local_plus`` is ImiPath_A*_Local with one of two priors (``prior``, chosen on
validation maps held out by content: docs/occupancy.md, "Which rule is the default?"):

- ``prior="occupancy"`` (the default): an **occupancy prior** (the shipped OccNet) predicts
  which unknown cells are blocked, and one compiled search plans to the goal over the seen map
  on expected costs (:mod:`imipath.planners.occupancy`);
- ``prior="moves"``: a **field prior** (:mod:`imipath.prior.field`; the shipped ``plus``
  FieldNet): one forward pass scores every move of every cell from the agent's seen map, read by
  the rule the oracle bound picked (docs/notes/imipath_astar.md, "Does the prior pay?"): each
  move's :func:`relative_term` accumulated along the tree path, the true goal as the window
  target (``local_goal="exit"``) and the prior in the shared recovery's search
  (``recovery_prior``), with ``rho = 1``.

The episode loop, the view and the cadence (one decision per executed move) are A*_Local's, and
the move field keeps its ``seen`` recovery's rule, so ``astar_local`` is the like-for-like
baseline of both; the same planner with ``model="uniform"`` is each one's prior-free twin
(``p = 0``: the freespace planner over the seen map; a uniform field: plain A* searches). The
prior is computed again as ``refresh`` says.

``imipath_pfaco_plus`` is ImiPath_PFACO with the move field as its window phi
(:meth:`PlusColonyPlanner.window_phi`, no network call per cell) and the shared ``seen``
recovery searching with the same rule; ``pfaco`` is its baseline.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from imipath.grid.core import Cell
from imipath.grid.moves import NUM_MOVES
from imipath.observe.window import Knowledge, in_map
from imipath.options import WEIGHT_MAX, option
from imipath.planners.aco.planners import ACOLocalPlanner, ACOOnline
from imipath.planners.engine.online.context import LocalContext, LocalDecision
from imipath.planners.engine.online.planner import OnlinePlanner
from imipath.planners.engine.result import PlanResult
from imipath.planners.imipath_astar import LOCAL_GOALS, WindowRule
from imipath.planners.occupancy import OccupancyLocalPlanner
from imipath.prior import check_model, model_label, resolve
from imipath.prior.field import (
    FIELD_CHANNELS,
    TILE,
    FieldPrior,
    TiledField,
    field_features,
    field_radius,
)
from imipath.prior.occupancy import OccupancyPrior
from imipath.registry import registered_name
from imipath.search.colony_rules import budget_size, variant_rules, with_rho
from imipath.search.dijkstra import GrowingDistance
from imipath.search.expected_cost import RISKS
from imipath.search.prior_astar import PriorSearchResult, cell_astar

PRIOR_KINDS: tuple[str, ...] = ("moves", "occupancy")
"""What the plus A*_Local plans with: the move field and its accumulated rule (``"moves"``) or
an occupancy prior and the expected-cost search (``"occupancy"``, the default,
:mod:`imipath.planners.occupancy`)."""

REFRESH: tuple[str, ...] = ("obstacle", "seen")
"""When the field is computed again: only after a newly seen blocked cell (``"obstacle"``, the
planners' default: the field then lags behind the free cells seen since; on the validation maps
the same lengths within 0.01 with half the forward passes), or after any newly seen cell
(``"seen"``)."""


WHOLE_MAP_SIDE = 128
"""Maps up to this side get the prior in one pass over the whole map at every refresh, as it was
trained; on larger ones phi is computed tile by tile where the search reads it
(:class:`TiledField`) and the occupancy only where its input changed
(:class:`~imipath.prior.occupancy.ChangedTiles`)."""


class SeenField:
    """The field prior's phi over the agent's seen map (the seen layer of its
    :class:`~imipath.observe.window.Knowledge`), kept up to date step by step.

    Args:
        prior: the field prior.
        shape: the map's ``(H, W)``.
        goal: the episode's goal.
        refresh: one of :data:`REFRESH`.
        tile: the tile side of :class:`TiledField` on maps larger than :data:`WHOLE_MAP_SIDE`
            (``TILE``; ``0``: always the whole map), where the cost-to-go input is also repaired
            behind new walls (:class:`~imipath.search.dijkstra.GrowingDistance`). A prior
            without a stated receptive radius (:func:`~imipath.prior.field.field_radius`) is
            always run on the whole map.

    Attributes:
        field: phi of the seen map as of the last refresh.
        refreshes: fields computed so far (one per refresh).
    """

    def __init__(
        self,
        prior: FieldPrior,
        shape: tuple[int, int],
        goal: Cell,
        refresh: str = "obstacle",
        *,
        tile: int = TILE,
    ) -> None:
        self.prior = prior
        self.goal = goal
        self.refresh = refresh
        self.shape = shape
        self.radius = field_radius(prior)
        self.tile = tile if self.radius is not None and max(shape) > WHOLE_MAP_SIDE else 0
        self._distance = GrowingDistance(np.zeros(shape, np.bool_), goal) if self.tile else None
        self.field = TiledField(prior, np.zeros((FIELD_CHANNELS, *shape), np.float32), 0, 1)
        self.refreshes = 0
        self._passes = 0  # forward passes of the fields before the current one

    @property
    def calls(self) -> int:
        """Forward passes so far: one per refresh on the whole map, one per tile read."""
        return self._passes + self.field.passes

    def observe(self, knowledge: Knowledge) -> bool:
        """Take in the last window of ``knowledge`` (its ``seen_before``, the seen layer there
        before); compute phi again as :attr:`refresh` says. Returns whether phi changed."""
        before = knowledge.seen_before
        new = ~before.seen
        first = self.refreshes == 0
        if not (first or new.any()):
            return False
        part = knowledge.seen_blocked[before.rows, before.cols]
        if not (first or self.refresh == "seen" or (part & new).any()):
            return False
        features = field_features(knowledge.seen_blocked, knowledge.seen, self.goal, self._distance)
        self._passes = self.calls
        self.refreshes += 1
        h, w = self.shape
        if self.tile:  # the tiles whose input did not change keep their phi
            radius = int(self.radius or 0)
            self.field = TiledField(self.prior, features, radius, self.tile, self.field)
        else:  # one tile, the whole map, now
            self.field = TiledField(self.prior, features, 0, max(h, w))
            self.field.region(slice(0, h), slice(0, w))
        return True


class FieldTerms:
    """The plus rule's per-move rows at map cells, a
    :class:`~imipath.search.prior_astar.CellTerms`: ``transform(phi)`` of the current field,
    computed one tile of the field at a time (a whole-map field is one tile) and kept until the
    field is computed again.

    Args:
        seen: the episode's :class:`SeenField` (a callable: the planner replaces it per episode).
        transform: ``(B, 8)`` phi -> ``(B, 8)`` float64 rows (:func:`relative_term`).
    """

    def __init__(
        self, seen: Callable[[], SeenField], transform: Callable[[np.ndarray], np.ndarray]
    ) -> None:
        self._seen = seen
        self.transform = transform
        self._field: TiledField | None = None
        self._rows: np.ndarray = np.zeros((0, 0, NUM_MOVES))
        self._ready: np.ndarray = np.zeros((0, 0), dtype=np.bool_)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """``(rows (H, W, 8) float64, ready (H, W) bool)`` of the current field; when it is
        computed again, the rows of the tiles it kept from the field before stay."""
        field = self._seen().field
        if field is not self._field:
            before, self._field = self._field, field
            (h, w), t = field.phi.shape[:2], field.tile
            if self._ready.shape != (h, w):
                self._rows = np.empty((h, w, NUM_MOVES))
                self._ready = np.zeros((h, w), dtype=np.bool_)
            elif before is not None and field.previous is not None and field.previous() is before:
                kept = np.repeat(np.repeat(field.kept_tiles, t, axis=0), t, axis=1)[:h, :w]
                self._ready &= kept
            else:
                self._ready[:] = False
        return self._rows, self._ready

    def fill(self, cell: Cell) -> None:
        """Compute the rows of the field's tile holding the map cell ``cell``."""
        self.arrays()
        field = self._field
        assert field is not None
        (h, w), t = field.phi.shape[:2], field.tile
        i, j = cell[0] // t, cell[1] // t
        rows = slice(i * t, min((i + 1) * t, h))
        cols = slice(j * t, min((j + 1) * t, w))
        phi = field.region(rows, cols)
        terms = np.asarray(self.transform(phi.reshape(-1, NUM_MOVES)), dtype=np.float64)
        self._rows[rows, cols] = terms.reshape(phi.shape)
        self._ready[rows, cols] = True

    def at(self, cell: Cell) -> np.ndarray:
        """The ``(8,)`` row of the map cell ``cell`` (filled first if needed)."""
        rows, ready = self.arrays()
        if not ready[cell]:
            self.fill(cell)
        return rows[cell]


def field_search(
    terms: FieldTerms,
    grid: np.ndarray,
    start: Cell,
    goal: Cell,
    *,
    origin: Cell,
    heuristic: str,
    rho: float,
    corner_cutting: bool,
    border_exit: bool = False,
) -> PriorSearchResult:
    """The plus rule's search: :func:`~imipath.search.prior_astar.cell_astar` over ``grid`` (a
    window at map cell ``origin``, or the seen map at ``(0, 0)``) with each move's row of
    ``terms`` added to the path cost (the relative term is >= 0 already)."""
    return cell_astar(
        grid,
        start,
        goal,
        terms=terms,
        origin=origin,
        heuristic=heuristic,
        weight=rho,
        corner_cutting=corner_cutting,
        border_exit=border_exit,
        accumulate=0.0,
    )


def relative_term(mu: float, eps: float) -> Callable[[np.ndarray], np.ndarray]:
    """The plus rule's per-move cost, a cache transform: ``-mu log((phi + eps) / (max phi +
    eps))``, ``(B, 8)`` -> ``(B, 8)`` float64 >= 0. The prior's favourite move costs nothing
    extra and a uniform prior adds nothing at all, so the prior-free twin's searches are plain
    A* (the paper's term, accumulated, adds a constant per move instead, which bends the
    search toward fewer moves)."""

    def term(phi: np.ndarray) -> np.ndarray:
        p = np.asarray(phi, dtype=np.float64) + eps
        return -mu * np.log(p / p.max(axis=1, keepdims=True))

    return term


class _FollowsSeenField:
    """The episode's :class:`SeenField`, fed the knowledge before every decision, and the
    recovery's search over it: the part the two plus decision makers share (first in their
    bases, so ``super()`` is the planner's own)."""

    field_prior: FieldPrior
    refresh: str
    seen: SeenField
    terms: FieldTerms
    rho: float

    def _follow(
        self, field_prior: FieldPrior, refresh: str, rho: float, mu: float, eps: float
    ) -> None:
        """Set the field prior, its refresh rule and the search's weights (see the planners)."""
        self.field_prior = field_prior
        self.refresh = refresh
        self.rho = float(rho)
        self.seen = SeenField(field_prior, (1, 1), (0, 0))
        self.terms = FieldTerms(lambda: self.seen, relative_term(mu, eps))

    def reset(
        self, shape: tuple[int, int], start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> None:
        """New episode: an empty seen map."""
        super().reset(shape, start, goal, rng=rng)  # type: ignore[misc]
        self.seen = SeenField(self.field_prior, shape, goal, self.refresh)

    def decide(self, ctx: LocalContext) -> LocalDecision:
        """Take in the seen map (phi again if it changed), then decide."""
        self.seen.observe(ctx.knowledge)
        return super().decide(ctx)  # type: ignore[misc]

    def _belief_search(self, belief: np.ndarray, ctx: LocalContext) -> tuple[tuple[Cell, ...], int]:
        """The recovery's plan: :func:`field_search` over the belief map from the agent to the
        goal."""
        found = field_search(
            self.terms,
            belief,
            ctx.position,
            ctx.goal,
            origin=(0, 0),
            heuristic="octile",
            rho=self.rho,
            corner_cutting=ctx.corner_cutting,
        )
        return found.path, found.explored


class ImiPathPlusLocalPlanner(_FollowsSeenField, WindowRule):
    """ImiPath_A*_Local's rule (:class:`~imipath.planners.imipath_astar.WindowRule`, the shared
    ``seen`` recovery) reading a field prior (module docstring): each move's
    :func:`relative_term` added to the path cost, read by the compiled search from the field's
    rows (:func:`field_search`).

    Args:
        field_prior: the field prior.
        refresh: one of :data:`REFRESH`.
        rho: weight on the octile heuristic.
        mu, eps: the :func:`relative_term`'s.
        recovery_prior: the recovery's search reads the prior too.
        local_goal: one of :data:`~imipath.planners.imipath_astar.LOCAL_GOALS`.
    """

    def __init__(
        self,
        field_prior: FieldPrior,
        *,
        refresh: str = "obstacle",
        rho: float,
        mu: float,
        eps: float,
        recovery_prior: bool,
        local_goal: str,
    ) -> None:
        super().__init__(escape="seen", recovery_prior=recovery_prior, local_goal=local_goal)
        self._follow(field_prior, refresh, rho, mu, eps)

    def _search(
        self, ctx: LocalContext, dst: Cell, heuristic: str, *, border_exit: bool = False
    ) -> PriorSearchResult:
        """:func:`field_search` over the window from the agent to ``dst`` (window coords)."""
        return field_search(
            self.terms,
            ctx.window,
            ctx.center,
            dst,
            origin=ctx.origin,
            heuristic=heuristic,
            rho=self.rho,
            corner_cutting=ctx.corner_cutting,
            border_exit=border_exit,
        )


@dataclass(frozen=True, kw_only=True)
class ImiPathAStarLocalPlus(OnlinePlanner):
    """ImiPath+ A*_Local (registry ``imipath_astar_local_plus``; module docstring).

    Attributes:
        fov: window size (11).
        memory, max_steps, corner_cutting: as for A*_Local.
        model: the prior ``prior`` names: ``None`` (the shipped ``occupancy`` OccNet, or the
            shipped ``plus`` FieldNet with ``prior="moves"``), ``"uniform"`` (the prior-free
            twin: ``p = 0``, or a uniform field), a checkpoint path, or a
            :class:`~imipath.prior.occupancy.OccupancyPrior` /
            :class:`~imipath.prior.field.FieldPrior`.
        rho: ``prior="moves"``: weight on the octile heuristic (1).
        mu: ``prior="moves"``: weight on the accumulated :func:`relative_term` of each move
            (0.5).
        eps: ``prior="moves"``: inside the log (1e-3).
        local_goal: ``prior="moves"``: the window search's target, as for ImiPath_A*_Local
            (``"exit"``).
        recovery_prior: ``prior="moves"``: the shared recovery's search reads the prior too
            (True).
        refresh: when the prior is computed again, one of :data:`REFRESH` (``"obstacle"``).
        prior: one of :data:`PRIOR_KINDS` (``"occupancy"``, chosen on validation maps held out
            by content; ``"moves"``: the move field, the default before).
        lam: ``prior="occupancy"``: weight of the risk of an unknown cell (1, chosen on
            validation maps held out by content: docs/occupancy.md).
        risk: ``prior="occupancy"``: the risk function, one of
            :data:`~imipath.search.expected_cost.RISKS`.
        check: ``prior="occupancy"``: the self-check (``None``, off: it did not pay on
            validation); a number of pseudo-cells: the risk's weight follows the prior's Brier
            skill at the cells that came into view (:mod:`imipath.planners.occupancy`).
    """

    model: str | FieldPrior | OccupancyPrior | None = None
    rho: float = option(1.0, ge=0, le=WEIGHT_MAX)
    mu: float = option(0.5, ge=0, le=WEIGHT_MAX)
    eps: float = option(1e-3, gt=0, lt=1)
    local_goal: str = option("exit", choices=LOCAL_GOALS)
    recovery_prior: bool = True
    refresh: str = option("obstacle", choices=REFRESH)
    prior: str = option("occupancy", choices=PRIOR_KINDS)
    lam: float = option(1.0, ge=0, le=WEIGHT_MAX)
    risk: str = option("odds", choices=RISKS)
    check: float | None = option(None, ge=0, le=WEIGHT_MAX)

    registry_name: ClassVar[str] = "imipath_astar_local_plus"

    def __post_init__(self) -> None:
        super().__post_init__()
        check_model(self.model)

    def runs_at(self, connectivity: int) -> bool:
        """The occupancy prior predicts cells, so ``prior="occupancy"`` runs at 4 as well; the
        move field has 8 outputs and runs at 8 only."""
        return connectivity == 8 or self.prior == "occupancy"

    @property
    def recovery(self) -> str:
        """The recovery rule in force when the goal cue is stale: A*_Local's ``seen``; with
        ``prior="occupancy"`` ``"plan"`` (every step plans to the goal over the seen map, what
        the ``seen`` recovery does while it is active: :mod:`imipath.planners.occupancy`)."""
        return "plan" if self.prior == "occupancy" else "seen"

    def field_prior(self) -> FieldPrior:
        """The field prior (loaded once per process)."""
        prior: FieldPrior = resolve(self.model, kind="field")
        return prior

    def make_local(self) -> ImiPathPlusLocalPlanner | OccupancyLocalPlanner:
        """A fresh per-step decision maker."""
        if self.prior == "occupancy":
            return OccupancyLocalPlanner(
                resolve(self.model, kind="occupancy"),
                lam=self.lam,
                risk=self.risk,
                refresh=self.refresh,
                check=self.check,
                whole_map_side=WHOLE_MAP_SIDE,
            )
        return ImiPathPlusLocalPlanner(
            self.field_prior(),
            refresh=self.refresh,
            rho=self.rho,
            mu=self.mu,
            eps=self.eps,
            recovery_prior=self.recovery_prior,
            local_goal=self.local_goal,
        )

    def options(self) -> dict[str, Any]:
        """Options as a JSON-ready dict, the model by name."""
        return {**super().options(), "model": model_label(self.model)}

    def plan(
        self, grid: np.ndarray, start: Cell, goal: Cell, *, rng: np.random.Generator | None = None
    ) -> PlanResult:
        """One episode; ``info["prior"]["network_calls"]`` counts the prior's forward passes."""
        local = self.make_local()
        result = self.run_local(local, grid, start, goal, rng=rng)
        if isinstance(local, OccupancyLocalPlanner):
            prior = {
                "network_calls": local.calls,
                "searches": local.searches,
                "checked": local.checked,
                "trust": local.trust,
            }
        else:
            prior = {"network_calls": local.seen.calls}
        info = {**result.info, "prior": prior}
        return dataclasses.replace(result, info=info)


class PlusColonyPlanner(_FollowsSeenField, ACOLocalPlanner):
    """ImiPath_PFACO's colony reading the field prior in its window, and the shared ``seen``
    recovery planning with the same accumulated rule as :class:`ImiPathAStarLocalPlus`.

    Args:
        field_prior: the field prior.
        rho, mu, eps: the recovery search's weights (as in :class:`ImiPathAStarLocalPlus`).
        **colony: :class:`~imipath.planners.aco.planners.ACOLocalPlanner`'s arguments.
    """

    def __init__(
        self,
        field_prior: FieldPrior,
        *,
        rho: float,
        mu: float,
        eps: float,
        refresh: str = "obstacle",
        **colony: Any,
    ) -> None:
        super().__init__(escape="seen", **colony)
        self._follow(field_prior, refresh, rho, mu, eps)
        assert self.recovery is not None
        self.recovery.search = self._belief_search

    def window_phi(self, ctx: LocalContext, dst: Cell, own: np.ndarray | None) -> np.ndarray:
        """The field inside the window, ``(fov, fov, 8)`` (1/8 off the map)."""
        del dst, own
        rows, cols, wr, wc = in_map(ctx.origin, ctx.fov, self.seen.shape)
        phi = np.full((ctx.fov, ctx.fov, 8), 1.0 / 8)
        phi[wr, wc] = self.seen.field.region(rows, cols)
        return phi


@dataclass(frozen=True, kw_only=True)
class ImiPathPFACOPlus(ACOOnline):
    """ImiPath+ PFACO (registry ``imipath_pfaco_plus``; module docstring): PFACO's colony
    (Hybrid v2, the full budget) with the field prior, and the shared ``seen`` recovery.

    Attributes:
        model: the field prior: ``None`` (the shipped ``plus`` FieldNet), ``"uniform"`` (the
            prior-free twin), a FieldNet checkpoint path, or a
            :class:`~imipath.prior.field.FieldPrior`.
        plus_rho: weight on the octile heuristic of the recovery's search (1).
        plus_mu: weight on the recovery search's accumulated prior terms (0.5).
        plus_eps: inside their log (1e-3).
        refresh: when the field is computed again, one of :data:`REFRESH` (``"obstacle"``).
    """

    fusion: str = "v2"
    model: str | FieldPrior | None = None  # type: ignore[assignment]
    plus_rho: float = option(1.0, ge=0, le=WEIGHT_MAX)
    plus_mu: float = option(0.5, ge=0, le=WEIGHT_MAX)
    plus_eps: float = option(1e-3, gt=0, lt=1)
    refresh: str = option("obstacle", choices=REFRESH)

    registry_name: ClassVar[str] = "imipath_pfaco_plus"

    def __post_init__(self) -> None:
        super().__post_init__()
        check_model(self.model)

    @property
    def name(self) -> str:
        """The spec this planner was made from (default ``imipath_pfaco_plus``)."""
        return registered_name(self, "imipath_pfaco_plus")

    def make_local(self) -> PlusColonyPlanner:
        """A fresh per-step colony runner."""
        ants, iterations = budget_size(self.budget)
        return PlusColonyPlanner(
            resolve(self.model, kind="field"),
            rho=self.plus_rho,
            mu=self.plus_mu,
            eps=self.plus_eps,
            refresh=self.refresh,
            rules=with_rho(variant_rules(self.variant), self.rho),
            ants=ants,
            iterations=iterations,
            heuristic=self.heuristic,
            fusion=self.fusion,
            prior=None,
        )

    def plan(
        self, grid: np.ndarray, start: Cell, goal: Cell, *, rng: np.random.Generator | None = None
    ) -> PlanResult:
        """One episode; ``info["prior"]["network_calls"]`` counts the field's forward passes."""
        local = self.make_local()
        result = self.run_local(local, grid, start, goal, rng=rng)
        info = {**result.info, "prior": {"network_calls": local.seen.calls}}
        return dataclasses.replace(result, info=info)


__all__ = [
    "PRIOR_KINDS",
    "REFRESH",
    "FieldTerms",
    "ImiPathAStarLocalPlus",
    "ImiPathPFACOPlus",
    "ImiPathPlusLocalPlanner",
    "PlusColonyPlanner",
    "SeenField",
    "field_search",
]
