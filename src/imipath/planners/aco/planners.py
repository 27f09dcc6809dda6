"""Ant-colony planners: under the ``fov x fov`` view (one colony per replan) and on the full map.

Online (:class:`ACOOnline`, registry names ``as``, ``pfaco_light``, ``imipath_pfaco``, ...): at
every step a colony runs inside the current window from the agent to ``g_local``
(:func:`imipath.planners.engine.online.local_goal`) and the agent executes the first move of the
colony's best path. The replan's colony is seeded by one ``uint32`` drawn from the episode's
generator, so an episode is a function of its ``rng``. The ``imipath_*`` names fuse the decision
prior (:mod:`imipath.planners.aco.fusion`).

``escape`` (beyond the paper, which is silent) says what the agent does when the goal cue is
stale (``g_local`` already visited, its own cell included: a wall across the goal direction; or
the agent back on a cell it had left). The default ``"auto"`` is :data:`SHARED_ESCAPE`, one
prior-free rule for a classical colony and its ``imipath_*`` variant alike (like for like):

- ``"seen"`` (:data:`SHARED_ESCAPE`, our reading of the paper's 100% SR): A*_Local's complete
  recovery (:mod:`imipath.planners.engine.recovery`): while the cue is stale the agent follows an A*
  plan to the goal over every cell seen so far (unknown = free), no colony runs; it hands back to
  the colony when the agent is closer to the goal than ever before;
- ``"unvisited"``: the colony heads for the reachable unvisited window cell closest (octile) to
  P'_g instead (ties: closer to the goal, then row-major), the rule of ``astar_local``'s option
  of the same name;
- ``"prior"`` (fused planners, beyond the paper: STAPNet steers the agent): while the
  ``"unvisited"`` rule would escape, the agent takes the prior's most likely legal move at its
  own cell instead of running a colony, provided that move enters a cell not visited yet and the
  agent stands on a cell visited at most :data:`PRIOR_ESCAPE_VISITS` times before; otherwise the
  ``"unvisited"`` rule decides;
- ``"none"``: the paper's loop as written; ``"learn"``: an LRTA*-style learned cost-to-go.

``prior_radius`` (fused planners): ``None`` (default, the paper's rule) = phi at every window cell
an ant can reach, one batched network call per replan
(:func:`~imipath.planners.aco.fusion.window_phi`); ``k`` = only the cells within Chebyshev
distance ``k`` of the agent; 0 = the agent's own cell (one observation per replan, a labelled
option beyond the paper: Hybrid v2 then weights only an ant's first step).

Parameters: each variant's rules (:data:`~imipath.search.colony_rules.RULES`); ``rho=None``
(default) keeps the variant's own evaporation rule, where AS, EAS and MMAS draw ``rho`` from
:data:`~imipath.search.colony_rules.RHO_RANGE` once per episode with the episode's generator (the
same for every replan); a number fixes it.

Full map (:class:`ACOGlobal`, registry ``pfaco_global``): one colony from start to goal on the
whole true map (the demonstration experts run the same colony:
:class:`imipath.data.experts.ColonyExpert`).

Effort: ``PlanResult.explored`` = ant steps (forward and backtrack steps of all ants of all
iterations of all replans); ``info["ant_steps"]`` repeats it. ``info["heuristic"]`` records the
``eta`` mode and ``info["rho"]`` the evaporation rate used.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from imipath.errors import ConfigError
from imipath.grid.core import Cell, move_allowed, validate_grid, validate_query
from imipath.grid.moves import MOVES, octile
from imipath.observe.window import FOV_MAX
from imipath.options import as_generator, option, validate
from imipath.planners.aco.fusion import FUSIONS, LazyWindowPhi, agent_phi
from imipath.planners.engine.online import (
    LocalContext,
    LocalDecision,
    OnlinePlanner,
    first_move_decision,
    nearest_unvisited,
)
from imipath.planners.engine.recovery import SeenRecovery
from imipath.planners.engine.result import PlanResult, Status, gave_up
from imipath.prior import Prior, model_label, resolve
from imipath.registry import registered_name
from imipath.search.colony import map_colony, run_colony
from imipath.search.colony_rules import (
    BUDGETS,
    DEFAULT_HEURISTIC,
    HEURISTIC_MODES,
    VARIANTS,
    VariantRules,
    budget_size,
    draw_rho,
    variant_rules,
    with_rho,
)
from imipath.search.dijkstra import distance_field

ESCAPES: tuple[str, ...] = ("auto", "seen", "unvisited", "prior", "learn", "none")
"""What an ant-colony agent does when the goal cue is stale (see the module docstring)."""

SHARED_ESCAPE = "seen"
"""What ``escape="auto"`` means for every colony, classical or fused: a prior-free rule."""

PRIOR_ESCAPE_VISITS = 1
"""``escape="prior"`` follows the prior only on cells visited at most this many times before."""


def planner_name(variant: str, budget: str, fusion: str) -> str:
    """The registry name of a combination, e.g. ``imipath_pfaco_light`` or ``imipath_as_v1``."""
    prefix = "" if fusion == "none" else "imipath_"
    suffix = "_v1" if fusion == "v1" else ""
    light = "_light" if budget == "light" else ""
    return f"{prefix}{variant}{suffix}{light}"


class ACOLocalPlanner:
    """One colony per replan inside the window (a
    :class:`~imipath.planners.engine.online.LocalPlanner`).

    Args:
        rules: the variant; a ``rho`` of ``None`` is drawn at every :meth:`reset`.
        ants: ants per iteration.
        iterations: iterations per colony.
        heuristic: ``eta`` mode, one of :data:`~imipath.search.colony_rules.HEURISTIC_MODES`.
        fusion: one of :data:`~imipath.planners.aco.fusion.FUSIONS`.
        prior: the decision prior (used when ``fusion != "none"``).
        escape: one of :data:`ESCAPES` (``"auto"`` = :data:`SHARED_ESCAPE`).
        prior_radius: Chebyshev radius around the agent of the cells whose phi is evaluated
            (``None`` = every window cell an ant can reach).

    Attributes:
        episode_rules: the rules of the current episode (``rho`` drawn).
    """

    def __init__(
        self,
        rules: VariantRules,
        *,
        ants: int,
        iterations: int,
        heuristic: str = DEFAULT_HEURISTIC,
        fusion: str = "none",
        prior: Prior | None = None,
        escape: str = "auto",
        prior_radius: int | None = None,
    ) -> None:
        if escape not in ESCAPES:
            raise ConfigError(f"escape must be one of {', '.join(ESCAPES)}; got {escape!r}")
        self.rules = rules
        self.episode_rules = rules
        self.prior_radius = prior_radius
        self.ants = ants
        self.iterations = iterations
        self.heuristic = heuristic
        self.fusion = fusion
        self.prior = prior
        self.escape = SHARED_ESCAPE if escape == "auto" else escape
        self.recovery = SeenRecovery() if self.escape == "seen" else None
        self._rng = np.random.default_rng(0)
        self._target: Cell | None = None
        self._h: dict[Cell, float] = {}
        self._goal: Cell = (0, 0)

    def reset(
        self, shape: tuple[int, int], start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> None:
        """Keep the episode's generator and draw the episode's ``rho`` from it (when drawn).

        Every replan's colony seed comes from the same generator afterwards.
        """
        del start
        self._rng = rng
        if self.recovery is not None:
            self.recovery.reset(goal)
        self.episode_rules = draw_rho(self.rules, rng)
        self._target = None
        self._h = {}
        self._goal = goal

    def decide(self, ctx: LocalContext) -> LocalDecision:
        """Run the colony from the agent to ``g_local``; take the first move of its best path.

        Under ``escape="seen"`` an active recovery decides instead (no colony runs)."""
        if self.recovery is not None and (rec := self.recovery.step(ctx)) is not None:
            return rec.as_local()
        src = ctx.center
        dst = ctx.to_window(ctx.g_local)
        own: np.ndarray | None = None  # phi at the agent's cell, once computed this replan
        if self.escape == "prior":  # the "unvisited" rule, with the prior's move first
            default = dst
            dst = self._escape_target(ctx, dst)
            visits = ctx.trajectory.count(ctx.position) - 1
            fused = self.fusion != "none" and dst != default and visits <= PRIOR_ESCAPE_VISITS
            if fused and self.prior is not None:
                own = agent_phi(ctx, self.prior)
                decision = self._prior_move(ctx, own)
                if decision.plan and decision.plan[-1] not in set(ctx.trajectory):
                    return decision  # into a new cell; otherwise the "unvisited" rule decides
        elif self.escape in _TARGETS:
            dst = _TARGETS[self.escape](self, ctx, dst)
        if dst == src:
            return LocalDecision(move=None)
        found = run_colony(
            ctx.window,
            src,
            dst,
            self.episode_rules,
            ants=self.ants,
            iterations=self.iterations,
            rng=self._rng,
            heuristic=self.heuristic,
            corner_cutting=ctx.corner_cutting,
            connectivity=ctx.connectivity,
            phi=self.window_phi(ctx, dst, own),
            fusion=self.fusion,
        )
        return first_move_decision(ctx, found.found, found.path, found.ant_steps)

    def window_phi(
        self, ctx: LocalContext, dst: Cell, own: np.ndarray | None
    ) -> np.ndarray | LazyWindowPhi | None:
        """The colony's phi over the window (None for a classical colony): evaluated lazily
        where the ants go, or only at the agent's cell with ``prior_radius=0`` (``own``: the
        escape's phi there, when it asked already)."""
        if self.fusion == "none" or self.prior is None:
            return None
        if own is not None and self.prior_radius == 0:  # reuse the escape's network call
            phi = np.full((ctx.fov, ctx.fov, own.shape[0]), 1.0 / own.shape[0])
            phi[ctx.center] = own
            return phi
        return LazyWindowPhi(ctx, self.prior, radius=self.prior_radius, target=dst)

    @staticmethod
    def _prior_move(ctx: LocalContext, phi: np.ndarray) -> LocalDecision:
        """The most likely legal move under ``phi`` (8,), the prior at the agent's cell."""
        best: int | None = None
        for k in np.argsort(-phi, kind="stable"):
            if move_allowed(ctx.window, ctx.center, int(k), corner_cutting=ctx.corner_cutting):
                best = int(k)
                break
        if best is None:
            return LocalDecision(move=None, explored=1)
        nxt = (ctx.position[0] + int(MOVES[best, 0]), ctx.position[1] + int(MOVES[best, 1]))
        return LocalDecision(move=best, explored=1, plan=(ctx.position, nxt))

    def _learned_target(self, ctx: LocalContext, default: Cell) -> Cell:
        """Window target under ``escape="learn"`` (``default`` = ``g_local``, window coords).

        Every replan updates the learned cost-to-go of the agent's cell, LRTA*-style with the
        window as lookahead: ``H(p) = max(H(p), min_c d(p, c) + H(c))`` over the reachable window
        cells ``c != p``, ``d`` the shortest in-window distance and ``H`` the learned value
        (initially the octile distance to the goal). When ``g_local`` was visited, or the agent
        stands on a cell it visited before, the target is the cell of that minimum (ties: the
        farther cell, then row-major) instead of ``g_local``.
        """
        d = distance_field(
            ctx.window,
            ctx.center,
            corner_cutting=ctx.corner_cutting,
            connectivity=ctx.connectivity,
        )
        cells = np.argwhere(np.isfinite(d) & ctx.reachable)
        gr, gc = self._goal
        best_value = np.inf
        best: Cell | None = None
        best_d = -1.0
        for i, j in cells:
            if d[i, j] == 0.0:
                continue
            cell = ctx.to_map((int(i), int(j)))
            h = self._h.get(cell)
            if h is None:
                h = octile(cell, (gr, gc))
            value = d[i, j] + h
            if value < best_value - 1e-9 or (abs(value - best_value) <= 1e-9 and d[i, j] > best_d):
                best_value, best, best_d = value, (int(i), int(j)), float(d[i, j])
        here = ctx.position
        h_here = self._h.get(here, octile(here, (gr, gc)))
        if best is not None:
            self._h[here] = max(h_here, best_value)
        looping = here in ctx.trajectory[:-1] or ctx.g_local in set(ctx.trajectory)
        if looping and best is not None:
            return best
        return default

    def _escape_target(self, ctx: LocalContext, default: Cell) -> Cell:
        """Window target under ``escape="unvisited"`` (``default`` = ``g_local``, window coords).

        A committed target is kept until the agent reaches it (or it leaves the window's reachable
        set); otherwise ``g_local`` unless it was visited, committed to when the agent stands on a
        cell it visited before; otherwise a new escape cell, committed to: the unvisited one
        closest to P'_g (:func:`~imipath.planners.engine.online.nearest_unvisited`), or when every
        reachable window cell was visited, the one visited longest ago
        (:func:`_stalest_target`). Committing keeps the agent from swinging between targets as
        P'_g moves with it.
        """
        visited = set(ctx.trajectory)
        if self._target is not None and self._target != ctx.position:
            i, j = ctx.to_window(self._target)
            if 0 <= i < ctx.fov and 0 <= j < ctx.fov and ctx.reachable[i, j]:
                return i, j
        self._target = None
        if ctx.g_local not in visited:
            if ctx.position in ctx.trajectory[:-1]:  # back on an old cell: commit to g_local
                self._target = ctx.g_local
            return default
        dst = nearest_unvisited(ctx)
        if dst is None:
            dst = _stalest_target(ctx)
        if dst is None:
            return default
        self._target = ctx.to_map(dst)
        return dst


_TARGETS = {
    "unvisited": ACOLocalPlanner._escape_target,
    "learn": ACOLocalPlanner._learned_target,
}
"""Escape rule -> the method that picks the colony's window target (``"none"``: ``g_local``).

A new prior-free rule plugs in here: a method ``(self, ctx, g_local window cell) -> cell``."""


def _stalest_target(ctx: LocalContext) -> Cell | None:
    """The reachable window cell visited longest ago (window coords); None if only the agent's."""
    last: dict[Cell, int] = {cell: t for t, cell in enumerate(ctx.trajectory)}
    best: Cell | None = None
    best_t = len(ctx.trajectory)
    for i, j in np.argwhere(ctx.reachable):
        cell = ctx.to_map((int(i), int(j)))
        t = last.get(cell, -1)
        if cell != ctx.position and t < best_t:
            best, best_t = (int(i), int(j)), t
    return best


@dataclass(frozen=True, kw_only=True)
class ACOOnline(OnlinePlanner):
    """An ant-colony planner under the ``fov x fov`` view (spec §7 and §8).

    Attributes:
        fov: window size, odd, 3..2047 (the paper: 11).
        memory: knowledge mode, ``"none"`` (the paper) or ``"seen"``; the colony searches the
            current window only, the prior's observations use the agent's belief.
        max_steps: move budget per episode; ``None`` = ``H * W``.
        corner_cutting: allow diagonal moves past one blocked corner (default off).
        variant: one of :data:`~imipath.search.colony_rules.VARIANTS`.
        budget: ``"full"`` (30 ants x 20 iterations per replan) or ``"light"`` (15 x 10).
        fusion: ``"none"`` (classical), ``"v2"`` (ImiPath Hybrid v2) or ``"v1"`` (Hybrid v1).
        model: the prior of the fused planners: ``None`` = the shipped default model,
            ``"uniform"``, the path of a checkpoint, or a :class:`~imipath.prior.Prior`
            object; ignored when ``fusion == "none"``.
        heuristic: ``"step"`` (default, the paper: ``eta_ij = 1 / d_ij``) or ``"goal"``
            (``eta = 1 / (octile(j, g_local) + 1)``).
        escape: ``"auto"`` (default: :data:`SHARED_ESCAPE`, the same prior-free rule for the
            classical and the fused planners: ``"seen"``), ``"unvisited"``, ``"prior"`` (beyond
            the paper), ``"learn"`` or ``"none"`` (the paper's loop; docs/aco.md).
        prior_radius: Chebyshev radius around the agent of the window cells whose phi is
            evaluated per replan; ``None`` (default, the paper) = every cell an ant can reach,
            0 = the agent's cell only (beyond the paper).
        rho: evaporation rate in ``(0, 1)``; ``None`` (default) = the variant's own rule (drawn
            per episode from ``[0.1, 0.4)`` for AS, EAS, MMAS).
    """

    variant: str = option("pfaco", choices=VARIANTS)
    budget: str = option("full", choices=tuple(BUDGETS))
    fusion: str = option("none", choices=FUSIONS)
    model: str | Prior | None = None
    heuristic: str = option(DEFAULT_HEURISTIC, choices=HEURISTIC_MODES)
    escape: str = option("auto", choices=ESCAPES)
    prior_radius: int | None = option(None, ge=0, le=FOV_MAX)
    rho: float | None = option(None, gt=0, lt=1)

    registry_name: ClassVar[str] = "pfaco"

    def runs_at(self, connectivity: int) -> bool:
        """The classical colonies (``fusion="none"``, no ``"prior"`` escape) run at 4 too; a
        fused colony's prior has 8 moves."""
        return connectivity == 8 or (self.fusion == "none" and self.recovery != "prior")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.model is not None and not isinstance(self.model, str | Prior):
            raise ConfigError(
                f"model must be None, 'uniform', a checkpoint path or a Prior; got {self.model!r}"
            )

    @property
    def name(self) -> str:
        """The spec this planner was made from (default: the registry name of this combination,
        e.g. ``imipath_pfaco_light``)."""
        return registered_name(self, planner_name(self.variant, self.budget, self.fusion))

    @property
    def recovery(self) -> str:
        """The recovery rule in force when the goal cue is stale (``"auto"`` resolved)."""
        return SHARED_ESCAPE if self.escape == "auto" else self.escape

    def make_local(self) -> ACOLocalPlanner:
        """A fresh per-step colony runner (the prior is loaded once per process)."""
        ants, iterations = budget_size(self.budget)
        prior: Prior | None = None
        if self.fusion != "none":
            prior = resolve(self.model)
        return ACOLocalPlanner(
            with_rho(variant_rules(self.variant), self.rho),
            ants=ants,
            iterations=iterations,
            heuristic=self.heuristic,
            fusion=self.fusion,
            prior=prior,
            escape=self.escape,
            prior_radius=self.prior_radius,
        )

    def options(self) -> dict[str, Any]:
        """Options, plus the colony size (recorded in ``PlanResult.info``); the model by name
        when the colony fuses the prior (:func:`model_label`)."""
        out = super().options()
        out["ants"], out["iterations"] = budget_size(self.budget)
        if self.fusion != "none":
            out["model"] = model_label(self.model)
        return out

    def plan(
        self, grid: np.ndarray, start: Cell, goal: Cell, *, rng: np.random.Generator | None = None
    ) -> PlanResult:
        """Run one episode (see :func:`~imipath.planners.engine.online.run_episode`).

        ``info["heuristic"]`` records the ``eta`` mode, ``info["rho"]`` the episode's
        evaporation rate (IHMACO: at the first iteration).
        """
        local = self.make_local()
        result = self.run_local(local, grid, start, goal, rng=rng)
        extra = {"heuristic": self.heuristic, "rho": local.episode_rules.rho}
        return dataclasses.replace(result, info={**result.info, **extra})


@dataclass(frozen=True, kw_only=True)
class ACOGlobal:
    """An ant colony on the full true map, start to goal (registry ``pfaco_global``).

    Attributes:
        variant: one of :data:`~imipath.search.colony_rules.VARIANTS`.
        budget: ``"full"`` or ``"light"``.
        heuristic: ``"step"`` (default) or ``"goal"``.
        corner_cutting: the corner rule.
        rho: evaporation rate; ``None`` = the variant's own rule (drawn from ``rng`` for AS,
            EAS, MMAS).
    """

    variant: str = option("pfaco", choices=VARIANTS)
    budget: str = option("full", choices=tuple(BUDGETS))
    heuristic: str = option(DEFAULT_HEURISTIC, choices=HEURISTIC_MODES)
    corner_cutting: bool = False
    rho: float | None = option(None, gt=0, lt=1)

    def __post_init__(self) -> None:
        validate(self)

    @property
    def name(self) -> str:
        """The spec this planner was made from (default ``<variant>_global``, ``_light``
        appended for the light budget)."""
        default = f"{self.variant}_global" + ("_light" if self.budget == "light" else "")
        return registered_name(self, default)

    def plan(
        self, grid: np.ndarray, start: Cell, goal: Cell, *, rng: np.random.Generator | None = None
    ) -> PlanResult:
        """One colony on the whole map; when no ant reached the goal, ``STALLED`` (a path exists)
        or ``NO_PATH``.

        Raises:
            MapError, QueryError: bad map or query.
        """
        t0 = time.perf_counter()
        arr = validate_grid(grid)
        start, goal = validate_query(arr, start, goal)
        rng = as_generator(rng)
        res = map_colony(
            arr,
            start,
            goal,
            variant=self.variant,
            budget=self.budget,
            heuristic=self.heuristic,
            corner_cutting=self.corner_cutting,
            rho=self.rho,
            rng=rng,
        )
        ants, iterations = budget_size(self.budget)
        path = res.path if res.found else (start,)
        return PlanResult(
            status=Status.SOLVED if res.found else gave_up(arr, start, goal),
            path=path,
            length=res.length if res.found else 0.0,
            explored=res.ant_steps,
            steps=len(path) - 1,
            time_s=time.perf_counter() - t0,
            planner=self.name,
            info={
                "ant_steps": res.ant_steps,
                "heuristic": self.heuristic,
                "rho": res.rho,
                "ants": ants,
                "iterations": iterations,
            },
        )


__all__ = [
    "ESCAPES",
    "PRIOR_ESCAPE_VISITS",
    "SHARED_ESCAPE",
    "ACOGlobal",
    "ACOLocalPlanner",
    "ACOOnline",
    "planner_name",
]
