"""ImiPath_A*: A* with the decision prior fused into node evaluation (spec §7, the paper).

ImiPath_A*_Local (registry ``imipath_astar_local``) runs the receding-horizon loop of A*_Local
(:func:`~imipath.planners.engine.online.run_episode`): at every step it searches the current
window from the agent to ``g_local`` and executes the first move of the path found. Nodes are
ranked by

    f'(n) = g(n) + rho * h_local(n) - mu * log(phi(a_n | state_m) + eps)        (fusion "f3")

with ``h_local`` the Manhattan distance to ``g_local``, ``m`` the parent of ``n`` in the search
tree, ``a_n`` the move ``m -> n`` and ``phi`` the decision prior (STAPNet); ``rho = mu = 0.5``,
``eps = 1e-6``. The fusion variants of the paper's ablation: ``"f1"``:
``g + h_local + phi(a_n)`` (``rho`` and ``mu`` unused) and ``"f2"``:
``g + rho * h_local + mu * (1 - phi(a_n))``. The start node has no parent and no prior term.

``state_m`` is the observation the agent would have at ``m``, built from what it knows now only:
the belief window at ``m`` (:meth:`~imipath.observe.window.Knowledge.window_at`, unknown cells
free) and the history ``p_0 .. p_t`` (the executed trajectory, ending at the agent's cell, which
is the root of the tree) followed by the tree path from the root to ``m`` without the root.
``phi(. | state_m)`` is needed when ``m`` is expanded and generates at least one child; it is
looked up in a per-episode :class:`~imipath.prior.PriorCache` keyed on the
observation bytes, so a state met again at a later replan costs no network call.

ImiPath_A*_Global (registry ``imipath_astar_global``, the paper's FoV-scale table) is A*_Global
on the full map with ``f' = g + rho * h_octile - mu * log(phi + eps)``, ``state_m`` the TRUE
window around ``m`` and history the tree path from the start to ``m`` (full knowledge).

The open list orders entries as the compiled A* of :mod:`imipath.search.astar` does: lower
``f``, then higher ``g``, then first in, first out; closed cells are never reopened and the pop of
the goal is not counted as an expansion. With a uniform prior and ``rho = 1`` the prior term is the
same constant ``c = -mu * log(1/8 + eps)`` on every node but the root, and the root is alone in
the open list when it is popped and is never pushed again, so every comparison the search makes
is between two entries that both carry ``c``: ImiPath_A*_Local then makes exactly the moves and
expansions of A*_Local (tested on random maps).

When the goal cue is stale (``escape``, beyond the paper, which is silent here):
``escape="seen"`` (the default) is A*_Local's default, the prior-free recovery of
:mod:`imipath.planners.engine.recovery` (follow an A* plan to the goal over every seen cell until
the agent is closer to the goal than ever before and the cue is fresh), so the default names
``astar_local`` and ``imipath_astar_local`` differ only in the search's evaluation ``f'``: the
prior never chooses a move directly. ``escape="none"`` is the paper's literal rule (registered
as ``imipath_astar_local_paper``); ``escape="unvisited"`` is A*_Local's other option (when
``g_local`` lies on the executed trajectory, head for the reachable unvisited window cell closest
to P'_g). ``escape="prior"`` (a labelled option beyond the paper: STAPNet steers): when the cue
is stale (:func:`~imipath.planners.engine.recovery.cue_stale`) the agent takes the legal move the
prior ranks best, one expansion and one lookup per step, until it is closer (octile) to the goal
than where the cue went stale (the Bug2 leaving rule), then searches again; in that mode each move's
prior term is raised by ``visit_weight`` (0.5) per earlier visit of the cell it enters, so the
agent does not circle. ``lookahead`` > 1 evaluates, on a cache miss, the best open entries along
with the node in one batched prior call.

Options beyond the paper (all off by default, so the default stays like for like with
A*_Local; docs/imipath_astar.md measures each): ``recovery_prior`` (the ``"seen"`` recovery's
A* over the seen map ranks its nodes with the same ``f'``, octile ``h``; the recovery's rule is
unchanged), ``local_goal="exit"`` (the window search targets the true goal and ends at the
first popped window-border cell; ``g_local`` when neither is reachable) and ``accumulate``
(each move's unshifted prior term ``-mu log(phi + eps) >= 0`` is added to the path cost, so
``f'`` carries the terms of the whole tree path). The prior still enters only the searches'
evaluation; it never picks a move.
"""

from __future__ import annotations

import dataclasses
import time
from abc import ABC, abstractmethod
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from imipath.errors import ConfigError
from imipath.grid.core import Cell, move_allowed, validate_grid, validate_query
from imipath.grid.moves import MOVES, NUM_MOVES, octile
from imipath.grid.paths import path_length
from imipath.observe.window import WindowView, check_fov
from imipath.options import WEIGHT_MAX, as_generator, option, validate
from imipath.planners.astar_local import ESCAPES, make_recovery
from imipath.planners.engine.online.context import (
    LocalContext,
    LocalDecision,
    LocalPlanner,
    first_move_decision,
    nearest_unvisited,
)
from imipath.planners.engine.online.planner import OnlinePlanner
from imipath.planners.engine.recovery import cue_stale
from imipath.planners.engine.result import PlanResult, Status
from imipath.prior import CacheStats, Prior, PriorCache, check_model, model_label, resolve
from imipath.prior.fusion import FUSIONS, heuristic_weight, shifted_term, uniform_term
from imipath.registry import registered_name
from imipath.search.prior_astar import PriorSearchResult, StateFn, prior_astar

ESCAPE_OPTIONS: tuple[str, ...] = (*ESCAPES, "prior")
"""Stale-cue handling: A*_Local's three rules, or ``"prior"`` (follow phi while it is stale)."""

LOCAL_GOALS: tuple[str, ...] = ("paper", "exit")
"""Target of the window search: ``"paper"`` (``g_local``) or ``"exit"`` (the true goal, ending at
the first popped window-border cell; beyond the paper)."""


_DR = [int(v) for v in MOVES[:, 0]]
_DC = [int(v) for v in MOVES[:, 1]]


class WindowRule(ABC):
    """ImiPath_A*_Local's per-step rule, whatever ranks the searches' nodes (a
    :class:`LocalPlanner`): the recovery while the goal cue is stale, else a search of the window
    from the agent to the true goal (``local_goal="exit"``) or to ``g_local``, and the first move
    of its path. Subclasses give the two searches.

    Args:
        escape: one of :data:`ESCAPE_OPTIONS` (docs/imipath_astar.md).
        recovery_prior: ``escape="seen"``: the recovery's belief search is
            :meth:`_belief_search` instead of the prior-free A*.
        local_goal: one of :data:`LOCAL_GOALS`.
    """

    def __init__(self, *, escape: str, recovery_prior: bool, local_goal: str) -> None:
        self.escape = escape
        self.local_goal = local_goal
        self.recovery = make_recovery(escape)
        if self.recovery is not None and recovery_prior:
            self.recovery.search = self._belief_search

    def reset(
        self, shape: tuple[int, int], start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> None:
        """New episode (a fresh recovery state)."""
        del shape, start, rng
        if self.recovery is not None:
            self.recovery.reset(goal)

    def decide(self, ctx: LocalContext) -> LocalDecision:
        """Prior-guided search of the window from the agent to ``g_local``; the first move."""
        if self.recovery is not None and (rec := self.recovery.step(ctx)) is not None:
            return rec.as_local()
        if (stale := self._stale_move(ctx)) is not None:
            return stale
        src = ctx.center
        dst = ctx.to_window(ctx.g_local)
        spent = 0
        if self.escape == "unvisited" and ctx.g_local in set(ctx.trajectory):
            dst = nearest_unvisited(ctx) or dst
        if self.local_goal == "exit":
            goal_w = ctx.to_window(ctx.goal)
            outside = not (0 <= goal_w[0] < ctx.fov and 0 <= goal_w[1] < ctx.fov)
            found = self._search(ctx, goal_w, "octile", border_exit=outside)
            if found.found:
                return first_move_decision(ctx, True, found.path, found.explored)
            spent = found.explored  # neither the goal nor a border cell reachable: g_local
        if dst == src:
            return LocalDecision(move=None, explored=spent)
        found = self._search(ctx, dst, "manhattan")
        return first_move_decision(ctx, found.found, found.path, spent + found.explored)

    def _stale_move(self, ctx: LocalContext) -> LocalDecision | None:
        """A move made without searching while the cue is stale (``escape="prior"``); ``None``:
        search as usual."""
        del ctx
        return None

    @abstractmethod
    def _search(
        self, ctx: LocalContext, dst: Cell, heuristic: str, *, border_exit: bool = False
    ) -> PriorSearchResult:
        """The prior-guided search of the window from the agent to ``dst`` (window coords)."""

    @abstractmethod
    def _belief_search(self, belief: np.ndarray, ctx: LocalContext) -> tuple[tuple[Cell, ...], int]:
        """The recovery's plan with the prior: ``(path, explored)`` over the belief map ``(H, W)``
        from the agent to the goal (octile ``h``, map coords)."""


class ImiPathAStarLocalPlanner(WindowRule):
    """The per-step decision of ImiPath_A*_Local (a :class:`LocalPlanner`): :class:`WindowRule`
    with the paper's per-state prior term (:func:`prior_astar`).

    The options are those of :class:`ImiPathAStarLocal`, which checks them.

    Args:
        prior: the decision prior; its encoder builds ``state_m`` (its fov must be the view's).
        rho: weight on ``h_local``.
        mu: weight on the prior term.
        eps: inside the log of ``f3``.
        fusion: one of :data:`FUSIONS`.
        escape: one of :data:`ESCAPE_OPTIONS` (docs/imipath_astar.md).
        lookahead: states per prior call on a cache miss (1 = no speculation).
        cache: keep the per-episode memo (False only to measure what it saves).
        visit_weight: ``escape="prior"``: added to a move's prior term per earlier visit of the
            cell it enters (0 = the prior alone).
        recovery_prior: ``escape="seen"``: the recovery's belief search is :func:`prior_astar`
            (octile, the same ``rho``, ``mu`` and fusion) instead of the prior-free A*.
        local_goal: one of :data:`LOCAL_GOALS`.
        accumulate: add each move's (unshifted) prior term to the path cost (see
            :func:`prior_astar`).
    """

    def __init__(
        self,
        prior: Prior,
        *,
        rho: float = 0.5,
        mu: float = 0.5,
        eps: float = 1e-6,
        fusion: str = "f3",
        escape: str = "seen",
        lookahead: int = 1,
        cache: bool = True,
        visit_weight: float = 0.5,
        recovery_prior: bool = False,
        local_goal: str = "paper",
        accumulate: bool = False,
    ) -> None:
        super().__init__(escape=escape, recovery_prior=recovery_prior, local_goal=local_goal)
        self._accumulate = uniform_term(fusion, mu, eps) if accumulate else None
        self.visit_weight = float(visit_weight)
        self.prior = prior
        self.encoder = prior.encoder
        self.rho, self.mu, self.eps, self.fusion = float(rho), float(mu), float(eps), fusion
        self.lookahead = lookahead
        self.use_cache = cache
        self.cache = self._new_cache()
        self._hit: float | None = None  # escape="prior": octile distance where the cue went stale
        self._start: Cell = (0, 0)
        self._goal: Cell = (0, 0)

    def _new_cache(self) -> PriorCache:
        return PriorCache(
            self.prior, shifted_term(self.fusion, self.mu, self.eps), enabled=self.use_cache
        )

    def reset(
        self, shape: tuple[int, int], start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> None:
        """New episode: a fresh prior cache (and a fresh recovery state)."""
        super().reset(shape, start, goal, rng=rng)
        self._start, self._goal = start, goal
        self._hit = None
        self.cache = self._new_cache()

    def decide(self, ctx: LocalContext) -> LocalDecision:
        """Check the view against the prior's, then :meth:`WindowRule.decide`."""
        if ctx.fov != self.encoder.fov:
            raise ConfigError(
                f"the prior expects fov {self.encoder.fov}, the episode runs with {ctx.fov}"
            )
        return super().decide(ctx)

    def _stale_move(self, ctx: LocalContext) -> LocalDecision | None:
        """``escape="prior"``: the prior's move while the cue is stale (see the class docs)."""
        if self.escape != "prior":
            return None
        here = octile(ctx.position, ctx.goal)
        if self._hit is not None and here < self._hit:
            self._hit = None  # closer to the goal than where the cue went stale: resume
        if self._hit is None and cue_stale(ctx):
            self._hit = here
        return None if self._hit is None else self._prior_move(ctx, self._state_fn(ctx))

    def _search(
        self, ctx: LocalContext, dst: Cell, heuristic: str, *, border_exit: bool = False
    ) -> PriorSearchResult:
        """:func:`prior_astar` over the window from the agent to ``dst`` (window coords)."""
        return prior_astar(
            ctx.window,
            ctx.center,
            dst,
            state=self._state_fn(ctx),
            cache=self.cache,
            heuristic=heuristic,
            weight=heuristic_weight(self.fusion, self.rho),
            corner_cutting=ctx.corner_cutting,
            lookahead=self.lookahead,
            border_exit=border_exit,
            accumulate=self._accumulate,
        )

    def _prior_move(self, ctx: LocalContext, state: StateFn) -> LocalDecision:
        """The legal move with the lowest prior term at the agent's own state (one expansion)."""
        src = ctx.center
        legal = [
            k
            for k in range(NUM_MOVES)
            if move_allowed(ctx.window, src, k, corner_cutting=ctx.corner_cutting)
        ]
        if not legal:
            return LocalDecision(move=None, explored=1)
        obs = state(src, [src])
        term = self.cache.get(obs)
        if term is None:
            term = self.cache.evaluate([obs])[0]
        visits = Counter(ctx.trajectory) if self.visit_weight > 0 else Counter()
        pr, pc = ctx.position
        weight = self.visit_weight

        def score(k: int) -> tuple[float, int]:
            return term[k] + weight * visits[(pr + _DR[k], pc + _DC[k])], k

        move = min(legal, key=score)
        nxt = (ctx.position[0] + _DR[move], ctx.position[1] + _DC[move])
        return LocalDecision(move=move, explored=1, plan=(ctx.position, nxt))

    def _belief_search(self, belief: np.ndarray, ctx: LocalContext) -> tuple[tuple[Cell, ...], int]:
        """The recovery's plan with the prior in ``f'``: :func:`prior_astar` over the belief map
        ``(H, W)`` from the agent to the goal (octile ``h``, map coords); ``state_m`` crops the
        recovery's belief (every seen cell) around ``m``, history as in the window search."""
        r = ctx.fov // 2
        padded = np.pad(belief, r, constant_values=True)  # off-map blocked
        fov = ctx.fov

        def window_at(m: Cell) -> np.ndarray:
            return padded[m[0] : m[0] + fov, m[1] : m[1] + fov]

        found = prior_astar(
            belief,
            ctx.position,
            ctx.goal,
            state=self._state_fn(ctx, (0, 0), belief.size, window_at),
            cache=self.cache,
            heuristic="octile",
            weight=heuristic_weight(self.fusion, self.rho),
            corner_cutting=ctx.corner_cutting,
            lookahead=self.lookahead,
            accumulate=self._accumulate,
        )
        return found.path, found.explored

    def _state_fn(
        self,
        ctx: LocalContext,
        origin: Cell | None = None,
        cells: int | None = None,
        window_at: Callable[[Cell], np.ndarray] | None = None,
    ) -> StateFn:
        """``state_m`` from the agent's knowledge: belief window at m, trajectory + tree path.

        ``origin``: map coords of the searched grid's cell (0, 0) (default the window's);
        ``cells``: the searched grid's size (the longest tree path; default ``fov * fov``);
        ``window_at``: the ``(fov, fov)`` obstacle window at a map cell (default
        :meth:`~imipath.observe.window.Knowledge.window_at`).
        """
        t = len(ctx.trajectory)
        hist = np.empty((t + (cells or ctx.fov * ctx.fov), 2), dtype=np.int64)
        hist[:t] = ctx.trajectory
        oi, oj = ctx.origin if origin is None else origin
        crop = ctx.knowledge.window_at if window_at is None else window_at
        encode = self.encoder.encode
        start, goal = self._start, self._goal

        def state(cell: Cell, path: list[Cell]) -> np.ndarray:
            m = (cell[0] + oi, cell[1] + oj)
            n = t
            for i, j in path[1:]:  # the root is the agent's cell, already last in the trajectory
                hist[n, 0] = i + oi
                hist[n, 1] = j + oj
                n += 1
            return encode(crop(m), m, start, goal, hist[:n])

        return state


@dataclass(frozen=True, kw_only=True)
class ImiPathAStarLocal(OnlinePlanner):
    """ImiPath_A*_Local under the ``fov x fov`` view (registry name ``imipath_astar_local``).

    Attributes:
        fov: window size, odd, 3..2047 (the paper: 11; must match the model's).
        memory: knowledge mode (``"none"``, the paper, or ``"seen"``); it changes ``state_m``'s
            obstacle channel (the belief window at ``m``), not the searched window.
        max_steps: move budget per episode; ``None`` = ``H * W``.
        corner_cutting: allow diagonal moves past one blocked corner (default off).
        model: the decision prior: ``None`` (the model shipped with the package), ``"uniform"``,
            a checkpoint path, or a :class:`~imipath.prior.Prior` object.
        rho: weight on ``h_local`` (the paper: 0.5).
        mu: weight on the prior term (the paper: 0.5).
        eps: inside the log of ``f3`` (1e-6).
        fusion: ``"f3"`` (default, ``-mu log(phi + eps)``), ``"f2"`` (``mu (1 - phi)``) or
            ``"f1"`` (``g + h_local + phi``).
        escape: ``"seen"`` (default, A*_Local's: the prior-free recovery that plans over every
            seen cell while the goal cue is stale), ``"none"`` (the paper; registered as
            ``imipath_astar_local_paper``), ``"unvisited"`` (A*_Local's option: when ``g_local``
            was visited, head for the closest reachable unvisited window cell) or ``"prior"``
            (beyond the paper: the prior's best move while the cue is stale; see
            docs/imipath_astar.md).
        lookahead: states per prior call on a cache miss (1 = evaluate only the expanded node).
        visit_weight: with ``escape="prior"``, the prior's choice of move adds this much per
            earlier visit of the cell the move enters (beyond the paper; 0 = the prior alone).
        recovery_prior: with ``escape="seen"``, the recovery's A* over the seen map ranks its
            nodes with the same ``f'`` (octile ``h``), so the prior acts in the recovery's search
            too; the shared rule (when to enter, follow, re-search, leave) is unchanged. Beyond
            the paper (which has no recovery); default False (the prior-free search).
        local_goal: ``"paper"`` (default: the window search targets ``g_local``) or ``"exit"``
            (beyond the paper: it targets the true goal with the octile heuristic and ends at the
            first popped window-border cell when the goal is outside the window; with
            ``model="uniform", rho=1`` this is the prior-free baseline of the same rule).
        accumulate: beyond the paper: each move's prior term ``-mu log(phi + eps)`` (unshifted,
            so >= 0) is added to the path cost, so a node's ``f'`` carries the terms of its whole
            tree path, not of its last move only (the paper); default False.
    """

    model: str | Prior | None = None
    rho: float = option(0.5, ge=0, le=WEIGHT_MAX)
    mu: float = option(0.5, ge=0, le=WEIGHT_MAX)
    eps: float = option(1e-6, gt=0, lt=1)
    fusion: str = option("f3", choices=FUSIONS)
    escape: str = option("seen", choices=ESCAPE_OPTIONS)
    lookahead: int = option(1, ge=1, le=64)
    visit_weight: float = option(0.5, ge=0, le=WEIGHT_MAX)
    recovery_prior: bool = False
    local_goal: str = option("paper", choices=LOCAL_GOALS)
    accumulate: bool = False

    registry_name: ClassVar[str] = "imipath_astar_local"

    def __post_init__(self) -> None:
        super().__post_init__()
        check_model(self.model)

    def prior(self) -> Prior:
        """The decision prior (loaded once per process)."""
        return resolve(self.model, self.fov)

    def make_local(self) -> LocalPlanner:
        """A fresh per-step decision maker with its own per-episode cache."""
        return ImiPathAStarLocalPlanner(
            self.prior(),
            rho=self.rho,
            mu=self.mu,
            eps=self.eps,
            fusion=self.fusion,
            escape=self.escape,
            lookahead=self.lookahead,
            visit_weight=self.visit_weight,
            recovery_prior=self.recovery_prior,
            local_goal=self.local_goal,
            accumulate=self.accumulate,
        )

    def options(self) -> dict[str, Any]:
        """Options as a JSON-ready dict, the model by name (:func:`model_label`)."""
        return {**super().options(), "model": model_label(self.model)}

    def plan(
        self, grid: np.ndarray, start: Cell, goal: Cell, *, rng: np.random.Generator | None = None
    ) -> PlanResult:
        """One episode (see :func:`~imipath.planners.engine.online.run_episode`).

        ``info["prior"]`` holds the cache counters of :class:`~imipath.prior.
        CacheStats` (lookups, hits, network calls, states evaluated, hit rate).
        """
        local = self.make_local()
        assert isinstance(local, ImiPathAStarLocalPlanner)
        result = self.run_local(local, grid, start, goal, rng=rng)
        return _with_stats(result, local.cache.stats())


def _with_stats(result: PlanResult, stats: CacheStats) -> PlanResult:
    return dataclasses.replace(result, info={**result.info, "prior": stats.as_dict()})


@dataclass(frozen=True, kw_only=True)
class ImiPathAStarGlobal:
    """ImiPath_A*_Global: A*_Global plus the f3 prior term, full knowledge (spec §7).

    Registry name ``imipath_astar_global``. ``state_m`` is the true ``fov x fov`` window around
    ``m`` with the history = tree path from the start to ``m``.

    Attributes:
        fov: window of the prior's observations (must match the model's; 11).
        corner_cutting: the corner rule (default off).
        model: as for :class:`ImiPathAStarLocal`.
        rho: weight on the octile heuristic (0.5).
        mu: weight on the prior term (0.5).
        eps: inside the log (1e-6).
        fusion: one of :data:`FUSIONS` (``f1`` uses the octile heuristic unweighted).
        lookahead: states per prior call on a cache miss.
    """

    fov: int = 11
    corner_cutting: bool = False
    model: str | Prior | None = None
    rho: float = option(0.5, ge=0, le=WEIGHT_MAX)
    mu: float = option(0.5, ge=0, le=WEIGHT_MAX)
    eps: float = option(1e-6, gt=0, lt=1)
    fusion: str = option("f3", choices=FUSIONS)
    lookahead: int = option(1, ge=1, le=64)

    def __post_init__(self) -> None:
        validate(self)
        check_fov(self.fov)
        check_model(self.model)

    @property
    def name(self) -> str:
        """The spec this planner was made from (default ``"imipath_astar_global"``)."""
        return registered_name(self, "imipath_astar_global")

    def plan(
        self, grid: np.ndarray, start: Cell, goal: Cell, *, rng: np.random.Generator | None = None
    ) -> PlanResult:
        """One prior-guided search over the whole map (no view limit, true windows as states).

        Args:
            grid: the map ``(H, W)``, bool, blocked cells True.
            start: first cell, ``(row, col)``, free.
            goal: target cell, ``(row, col)``, free.
            rng: unused; the search has no randomness.

        Returns:
            ``SOLVED`` and the path when the goal was reached, else ``NO_PATH`` with the path
            ``(start,)``; the cache counters are in ``info["prior"]``.

        Raises:
            MapError, QueryError: bad map or query.
            ConfigError: the model cannot be loaded or does not fit ``fov``.
        """
        t0 = time.perf_counter()
        arr = validate_grid(grid)
        start, goal = validate_query(arr, start, goal)
        as_generator(rng)  # checked, unused
        prior = resolve(self.model, self.fov)
        cache = PriorCache(prior, shifted_term(self.fusion, float(self.mu), float(self.eps)))
        view = WindowView(arr, self.fov)
        encode = prior.encoder.encode

        def state(cell: Cell, path: list[Cell]) -> np.ndarray:
            return encode(view.crop(cell), cell, start, goal, np.asarray(path, dtype=np.int64))

        found = prior_astar(
            arr,
            start,
            goal,
            state=state,
            cache=cache,
            heuristic="octile",
            weight=heuristic_weight(self.fusion, float(self.rho)),
            corner_cutting=bool(self.corner_cutting),
            lookahead=self.lookahead,
        )
        cells = found.path if found.found else (start,)
        return PlanResult(
            status=Status.SOLVED if found.found else Status.NO_PATH,
            path=cells,
            length=path_length(cells) if found.found else 0.0,
            explored=found.explored,
            steps=len(cells) - 1,
            time_s=time.perf_counter() - t0,
            planner=self.name,
            replans=0,
            info={"prior": cache.stats().as_dict()},
        )


__all__ = [
    "ESCAPE_OPTIONS",
    "LOCAL_GOALS",
    "ImiPathAStarGlobal",
    "ImiPathAStarLocal",
    "ImiPathAStarLocalPlanner",
    "WindowRule",
]
