"""The compiled ant-colony engine shared by the six variants (spec §8).

One colony: ``m`` ants in each of ``NC`` iterations walk from ``start`` to ``goal`` on a flat copy
of the grid padded with a blocked border (:func:`imipath.search.astar.pad_grid`). Pheromone
``tau`` sits on directed edges, ``(N, 8)``: row = cell, column = move index of
:data:`imipath.grid.moves.MOVES`.

An ant at cell ``i`` weighs every allowed move ``k`` to ``j = i + MOVES[k]`` with
``w = static[i, k] * tau[i, k]^alpha * eta_beta[j]`` (times ``straight_bonus`` when ``k`` repeats
the ant's previous move). ``static`` carries the parts that do not change during a colony: the
prior ``phi`` (Hybrid v2), IHMACO's direction factor, ``(1 / step_length)^beta`` in the ``"step"``
heuristic mode. Allowed = legal under the corner rule and not yet on the ant's own path (tabu).
An ant with no allowed move backtracks one cell (the cell it leaves stays tabu); an ant that
backtracks to the start has failed. Backtracking pops the dead end off the path, which is the
loop deletion: the path an ant reports is always simple.

Counting: ``ant_steps`` counts every forward step and every backtrack step of every ant; the
planners report it as their ``explored`` (each forward step generates the neighbours of one
cell).

Randomness: the engine seeds numba's generator with the ``seed`` argument at entry, so the same
seed gives the same colony (:func:`run_colony` draws it from a ``numpy.random.Generator``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numba import njit

from imipath.errors import ConfigError
from imipath.grid.core import Cell, diagonal_need
from imipath.grid.moves import DIAGONAL, MOVE_COST, MOVES
from imipath.search.astar import pad_grid
from imipath.search.colony_rules import (
    DEFAULT_HEURISTIC,
    HEURISTIC_MODES,
    VariantRules,
    budget_size,
    draw_rho,
    variant_rules,
    with_rho,
)

_DR = np.ascontiguousarray(MOVES[:, 0])
_DC = np.ascontiguousarray(MOVES[:, 1])
_COST = np.ascontiguousarray(MOVE_COST)
_DIAG = np.ascontiguousarray(DIAGONAL)
_SQRT2_M1 = math.sqrt(2.0) - 1.0
_TAU_FLOOR = 1e-12
_MEAN_BRANCHING = 4.0  # MMAS tau_min: average number of choices per decision on an 8-grid


@dataclass(frozen=True, kw_only=True, slots=True)
class ColonyResult:
    """The best path of one colony.

    Attributes:
        found: True when some ant reached the goal.
        path: cells ``(row, col)`` of the best path, start to goal; empty when not found.
        length: its length (1 straight, sqrt(2) diagonal); ``inf`` when not found.
        ant_steps: forward and backtrack steps of all ants of all iterations.
        deposits: pheromone deposits of whole paths, all iterations (PFACO: the ants' plus 50
            elite deposits per iteration).
        rho: the evaporation rate used (IHMACO: at the first iteration).
    """

    found: bool
    path: tuple[Cell, ...]
    length: float
    ant_steps: int
    deposits: int
    rho: float


class PhiSource(Protocol):
    """A decision prior evaluated on demand over a colony's grid (``fusion.LazyWindowPhi``).

    The colony reads phi only at the cells its ants stand on; :func:`run_colony` runs the colony,
    and when an ant stands on a cell whose phi is not known yet it calls :meth:`fill` and runs the
    colony again from the same seed. The last run reads known values only, so its result equals
    that of a colony given every value up front.
    """

    values: np.ndarray
    """``(H, W, 8)`` float64: phi where :attr:`known`, anything elsewhere."""
    known: np.ndarray
    """``(H, W)`` bool: where :attr:`values` is final."""

    def fill(self, cell: Cell) -> None:
        """Evaluate phi at ``cell`` (and at any other cells worth the same network call)."""


@njit(cache=True, inline="always")
def _legal(blocked: np.ndarray, wp: int, cur: int, k: int, need: int) -> bool:
    """Is move ``k`` from padded cell ``cur`` legal (target free, the move rule ``need`` of
    :func:`~imipath.grid.core.diagonal_need`)?"""
    if blocked[cur + _DR[k] * wp + _DC[k]]:
        return False
    if _DIAG[k]:
        return int(blocked[cur + _DR[k] * wp]) + int(blocked[cur + _DC[k]]) < need
    return True


@njit(cache=True)
def _move_of(wp: int, a: int, b: int) -> int:
    """Index of the move from padded cell ``a`` to ``b``; -1 when they are not neighbours."""
    d = b - a
    for k in range(8):
        if _DR[k] * wp + _DC[k] == d:
            return k
    return -1


@njit(cache=True)
def _smooth(blocked: np.ndarray, wp: int, path: np.ndarray, n: int, need: int) -> int:
    """Drop every middle cell ``b`` of ``a, b, c`` when ``a -> c`` is one legal move; new length."""
    changed = True
    while changed:
        changed = False
        i = 0
        while i + 2 < n:
            k = _move_of(wp, path[i], path[i + 2])
            if k >= 0 and _legal(blocked, wp, path[i], k, need):
                for t in range(i + 1, n - 1):
                    path[t] = path[t + 1]
                n -= 1
                changed = True
                if i > 0:
                    i -= 1
            else:
                i += 1
    return n


@njit(cache=True)
def _cost_and_turns(wp: int, path: np.ndarray, n: int) -> tuple[float, int]:
    cost = 0.0
    turns = 0
    prev = -1
    for t in range(n - 1):
        k = _move_of(wp, path[t], path[t + 1])
        cost += _COST[k]
        if prev >= 0 and k != prev:
            turns += 1
        prev = k
    return cost, turns


@njit(cache=True)
def _deposit(wp: int, tau: np.ndarray, path: np.ndarray, n: int, amount: float) -> None:
    for t in range(n - 1):
        tau[path[t], _move_of(wp, path[t], path[t + 1])] += amount


@njit(cache=True)
def _elite_insert(
    paths: np.ndarray,
    lengths: np.ndarray,
    cost: np.ndarray,
    score: np.ndarray,
    used: int,
    best: np.ndarray,
    best_n: int,
    best_cost: float,
    best_turns: int,
) -> int:
    """PFACO's elite list: the best-so-far path enters; a full list drops its longest entry.

    The path enters a free slot, or replaces the longest entry when that one is longer (the
    authors' rule: duplicates allowed). ``score`` = length + turns. Returns the new fill count.
    """
    slot = used
    if used == paths.shape[0]:
        slot = 0
        for e in range(used):
            if cost[e] > cost[slot]:
                slot = e
        if cost[slot] <= best_cost:
            return used
    else:
        used += 1
    paths[slot, :best_n] = best[:best_n]
    lengths[slot] = best_n
    cost[slot] = best_cost
    score[slot] = best_cost + best_turns
    return used


@njit(cache=True)
def colony_core(
    blocked: np.ndarray,
    wp: int,
    start: int,
    goal: int,
    n_ants: int,
    n_iter: int,
    params: np.ndarray,
    tau0: np.ndarray,
    static: np.ndarray,
    eta_beta: np.ndarray,
    smooth: bool,
    need: int,
    seed: int,
    known: np.ndarray,
) -> tuple[bool, np.ndarray, float, int, int, int]:
    """Run one colony on a padded flat grid.

    Args:
        blocked: ``(N,)`` bool from :func:`~imipath.search.astar.pad_grid`, True = blocked.
        wp: padded width.
        start: padded index of the start cell.
        goal: padded index of the goal cell.
        n_ants: ants per iteration ``m``.
        n_iter: iterations ``NC``.
        params: ``(12,)`` from :meth:`~imipath.search.colony_rules.VariantRules.packed`.
        tau0: ``(N, 8)`` float64 initial pheromone (not modified).
        static: ``(N, 8)`` float64 constant factor of every weight (prior, direction, step eta).
        eta_beta: ``(N,)`` float64, ``eta(j)^beta`` of every cell.
        smooth: shorten every ant's path by removing zig-zag corners (PFACO).
        need: the move rule, :func:`~imipath.grid.core.diagonal_need` (0: 4-connected).
        seed: seed of numba's generator.
        known: ``(N,)`` bool, False where ``static`` and ``tau0`` are not final yet (a prior
            evaluated lazily): the run stops when an ant stands on such a cell.

    Returns:
        ``(found, best path (L,) padded indices, its length, ant steps, path deposits,
        missing)``; ``missing`` is the first cell met whose ``known`` is False (the run stopped
        there, the other outputs are void), else -1.
    """
    np.random.seed(seed)  # noqa: NPY002 (numba's per-thread generator, seeded per colony)
    alpha = params[0]
    rho0 = params[1]
    rho1 = params[2]
    q = params[3]
    q0_a = params[4]
    q0_b = params[5]
    elite = params[6]
    p_best = params[7]
    best_every = int(params[8])
    bonus = params[9]
    choice = int(params[10])
    deposit = int(params[11])
    n_cells = blocked.shape[0]
    tau = tau0.copy()
    stamp = np.zeros(n_cells, dtype=np.int64)
    paths = np.empty((n_ants, n_cells), dtype=np.int64)
    kstack = np.empty(n_cells, dtype=np.int64)
    plen = np.zeros(n_ants, dtype=np.int64)
    pcost = np.zeros(n_ants)
    pturns = np.zeros(n_ants, dtype=np.int64)
    best = np.empty(n_cells, dtype=np.int64)
    best_n = 0
    best_cost = np.inf
    best_turns = 0
    n_elite = int(elite) if deposit == 4 else 0
    elite_paths = np.empty((max(n_elite, 1), n_cells), dtype=np.int64)
    elite_n = np.zeros(max(n_elite, 1), dtype=np.int64)
    elite_cost = np.full(max(n_elite, 1), np.inf)
    elite_score = np.full(max(n_elite, 1), np.inf)
    elite_used = 0
    deposits = 0
    weights = np.zeros(8)
    ant_steps = 0
    tag = 0
    for it in range(n_iter):
        frac = it / (n_iter - 1) if n_iter > 1 else 0.0
        q0 = q0_a + (q0_b - q0_a) * frac
        rho = rho0 + (rho1 - rho0) * frac
        for a in range(n_ants):
            tag += 1
            path = paths[a]
            path[0] = start
            n = 1
            stamp[start] = tag
            prev = -1
            reached = start == goal
            while not reached:
                cur = path[n - 1]
                if not known[cur]:
                    return False, best[:0].copy(), np.inf, ant_steps, deposits, cur
                total = 0.0
                heaviest = -1
                for k in range(8):
                    weights[k] = 0.0
                    nb = cur + _DR[k] * wp + _DC[k]
                    if stamp[nb] == tag or not _legal(blocked, wp, cur, k, need):
                        continue
                    t = tau[cur, k]
                    w = static[cur, k] * eta_beta[nb] * (t if alpha == 1.0 else t**alpha)
                    if k == prev:
                        w *= bonus
                    weights[k] = w
                    total += w
                    if heaviest < 0 or w > weights[heaviest]:
                        heaviest = k
                if total <= 0.0:  # dead end: step back, the dead end stays tabu
                    n -= 1
                    ant_steps += 1
                    if n == 0:
                        break
                    prev = kstack[n - 1] if n > 1 else -1
                    continue
                pick = -1
                if choice == 1 and np.random.random() < q0:  # noqa: NPY002
                    pick = heaviest
                elif choice == 2:  # weighted reservoir sampling: the largest log(u) / w wins
                    best_key = -np.inf
                    for k in range(8):
                        if weights[k] > 0.0:
                            key = math.log(1.0 - np.random.random()) / weights[k]  # noqa: NPY002
                            if key > best_key:
                                best_key = key
                                pick = k
                else:
                    u = np.random.random() * total  # noqa: NPY002
                    acc = 0.0
                    for k in range(8):
                        if weights[k] > 0.0:
                            acc += weights[k]
                            pick = k
                            if u < acc:
                                break
                nb = cur + _DR[pick] * wp + _DC[pick]
                stamp[nb] = tag
                path[n] = nb
                kstack[n] = pick
                n += 1
                prev = pick
                ant_steps += 1
                reached = nb == goal
            if not reached:
                plen[a] = 0
                continue
            if smooth:
                n = _smooth(blocked, wp, path, n, need)
            plen[a] = n
            pcost[a], pturns[a] = _cost_and_turns(wp, path, n)
        # The iteration-best ant, then the best so far.
        ib = -1
        for a in range(n_ants):
            if plen[a] > 0 and (ib < 0 or pcost[a] < pcost[ib]):
                ib = a
        if ib >= 0 and pcost[ib] < best_cost:
            best_cost = pcost[ib]
            best_turns = pturns[ib]
            best_n = plen[ib]
            best[:best_n] = paths[ib, :best_n]
        # Evaporation on every edge.
        keep = 1.0 - rho
        for i in range(n_cells):
            for k in range(8):
                tau[i, k] *= keep
        if ib < 0:
            continue
        if deposit == 0 or deposit == 1:  # AS, and EAS's elitist extra
            for a in range(n_ants):
                if plen[a] > 0:
                    _deposit(wp, tau, paths[a], plen[a], q / pcost[a])
                    deposits += 1
            if deposit == 1:
                _deposit(wp, tau, best, best_n, elite * q / best_cost)
                deposits += 1
        elif deposit == 2:  # MMAS: one path, then clamp
            if best_every > 0 and (it + 1) % best_every == 0:
                _deposit(wp, tau, best, best_n, q / best_cost)
            else:
                _deposit(wp, tau, paths[ib], plen[ib], q / pcost[ib])
            deposits += 1
            # The bounds depend on the best so far only: they change exactly at a new best.
            tau_max = q / (rho * best_cost)
            p_dec = p_best ** (1.0 / max(best_n - 1, 1))
            tau_min = tau_max * (1.0 - p_dec) / ((_MEAN_BRANCHING - 1.0) * p_dec)
            tau_min = min(tau_min, tau_max)
            for i in range(n_cells):
                for k in range(8):
                    if tau[i, k] > tau_max:
                        tau[i, k] = tau_max
                    elif tau[i, k] < tau_min:
                        tau[i, k] = tau_min
        elif deposit == 3:  # IHMACO
            for a in range(n_ants):
                if plen[a] > 0:
                    _deposit(wp, tau, paths[a], plen[a], q / (0.5 * pcost[a] + pturns[a]))
                    deposits += 1
        else:  # PFACO: every ant, then the elite list of best-so-far paths
            for a in range(n_ants):
                if plen[a] > 0:
                    _deposit(wp, tau, paths[a], plen[a], q * best_cost / (pcost[a] + pturns[a]))
                    deposits += 1
            elite_used = _elite_insert(elite_paths, elite_n, elite_cost, elite_score, elite_used,
                                       best, best_n, best_cost, best_turns)  # fmt: skip
            longest = 0
            for e in range(elite_used):
                if elite_cost[e] > elite_cost[longest]:
                    longest = e
            for e in range(n_elite):  # each entry twice; the longest one fills up the rest
                pick_e = e if e < elite_used else longest
                amount = q * best_cost / elite_score[pick_e]
                for _ in range(2):
                    _deposit(wp, tau, elite_paths[pick_e], elite_n[pick_e], amount)
                    deposits += 1
        for i in range(n_cells):
            for k in range(8):
                if tau[i, k] < _TAU_FLOOR:
                    tau[i, k] = _TAU_FLOOR
    return best_n > 0, best[:best_n].copy(), best_cost, ant_steps, deposits, -1


def _padded_coords(shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray, int]:
    """Row and column (map coords, may be -1 or H / W on the border) of every padded cell."""
    wp = shape[1] + 2
    idx = np.arange((shape[0] + 2) * wp)
    return idx // wp - 1, idx % wp - 1, wp


def _neighbour_index(n_cells: int, wp: int) -> np.ndarray:
    """``(N, 8)`` padded index of each cell's neighbour by each move (clipped at the border)."""
    off = _DR * wp + _DC
    return np.clip(np.arange(n_cells)[:, None] + off[None, :], 0, n_cells - 1)


def initial_pheromone(
    rules: VariantRules, shape: tuple[int, int], start: Cell, goal: Cell
) -> np.ndarray:
    """The variant's initial pheromone on every directed edge of the padded grid, ``(N, 8)``.

    - ``"uniform"`` (AS, EAS): 1 everywhere.
    - ``"tau_max"`` (MMAS, MMAS2020): ``Q / (rho * L0)`` with ``L0`` the octile distance from
      start to goal (a lower bound of the best length, so the first bound is an upper one).
    - ``"ellipse"`` (IHMACO): ``d_SG / (d_Sj + d_jG)`` (Euclidean), 1 on the segment ``SG`` and
      decreasing across ellipses with foci ``S`` and ``G``; halved on edges that lead away from
      the goal (``d_jG > d_iG``).
    - ``"pfaco"``: ``a * (d_ST / (d_Si + d_iT) + d_ST / (d_Sj + d_jT))``, ``a = 2`` when ``j`` is
      closer to the goal than ``i``, else 1.
    """
    rows, cols, wp = _padded_coords(shape)
    n_cells = rows.shape[0]
    if rules.init == "uniform":
        return np.ones((n_cells, 8))
    if rules.init == "tau_max":
        dr, dc = abs(start[0] - goal[0]), abs(start[1] - goal[1])
        l0 = max(max(dr, dc) + _SQRT2_M1 * min(dr, dc), 1.0)
        return np.full((n_cells, 8), rules.q / (rules.rho_value * l0))
    d_s = np.hypot(rows - start[0], cols - start[1])
    d_t = np.hypot(rows - goal[0], cols - goal[1])
    d_st = max(float(np.hypot(start[0] - goal[0], start[1] - goal[1])), 1.0)
    ratio = d_st / np.maximum(d_s + d_t, 1e-9)
    nb = _neighbour_index(n_cells, wp)
    closer = d_t[nb] < d_t[:, None]
    if rules.init == "ellipse":
        return ratio[nb] * np.where(d_t[nb] > d_t[:, None], 0.5, 1.0)
    return np.where(closer, 2.0, 1.0) * (ratio[:, None] + ratio[nb])


def heuristic_field(
    rules: VariantRules, shape: tuple[int, int], goal: Cell, heuristic: str
) -> tuple[np.ndarray, np.ndarray]:
    """``(eta_beta (N,), static (N, 8))`` of a heuristic mode.

    ``"step"`` (the paper): ``eta_ij = 1 / d_ij``, ``d_ij`` the step length (1 or sqrt 2), folded
    into ``static``; ``"goal"``: ``eta(j) = 1 / (octile(j, goal) + 1)``. IHMACO's direction
    factor ``(2 + cos theta) / 3`` goes into ``static`` too.

    Raises:
        ConfigError: an unknown heuristic mode.
    """
    if heuristic not in HEURISTIC_MODES:
        raise ConfigError(
            f"heuristic must be one of {', '.join(HEURISTIC_MODES)}; got {heuristic!r}"
        )
    rows, cols, wp = _padded_coords(shape)
    n_cells = rows.shape[0]
    static = np.ones((n_cells, 8))
    if heuristic == "goal":
        dr = np.abs(rows - goal[0])
        dc = np.abs(cols - goal[1])
        octile = np.maximum(dr, dc) + _SQRT2_M1 * np.minimum(dr, dc)
        eta_beta = (1.0 / (octile + 1.0)) ** rules.beta
    else:
        eta_beta = np.ones(n_cells)
        static *= (1.0 / _COST[None, :]) ** rules.beta
    if rules.direction:
        vr = (goal[0] - rows).astype(np.float64)
        vc = (goal[1] - cols).astype(np.float64)
        norm = np.hypot(vr, vc)
        move_norm = np.hypot(_DR, _DC)
        with np.errstate(invalid="ignore", divide="ignore"):
            cos = (vr[:, None] * _DR[None, :] + vc[:, None] * _DC[None, :]) / (
                norm[:, None] * move_norm[None, :]
            )
        cos = np.where(norm[:, None] > 0, cos, 1.0)
        static *= (2.0 + cos) / 3.0
    return eta_beta, static


def run_colony(
    grid: np.ndarray,
    start: Cell,
    goal: Cell,
    rules: VariantRules,
    *,
    ants: int,
    iterations: int,
    rng: np.random.Generator,
    heuristic: str = DEFAULT_HEURISTIC,
    corner_cutting: bool = False,
    connectivity: int = 8,
    phi: np.ndarray | PhiSource | None = None,
    fusion: str = "none",
) -> ColonyResult:
    """Run one colony from ``start`` to ``goal`` on ``grid``.

    Args:
        grid: ``(H, W)`` bool, True = blocked (a window or a full map), C-contiguous.
        start: free cell ``(row, col)``.
        goal: free cell ``(row, col)``.
        rules: the variant; a ``rho`` of ``None`` is drawn from ``rng`` first (:func:`draw_rho`).
        ants: ants per iteration, >= 1.
        iterations: iterations, >= 1.
        rng: the colony's seed is one ``uint32`` drawn from it.
        heuristic: ``"step"`` (default) or ``"goal"`` (see :func:`heuristic_field`).
        corner_cutting: the corner rule.
        connectivity: 8 (default) or 4 (the ants take straight moves only).
        phi: ``(H, W, 8)`` prior move probabilities per cell, a :class:`PhiSource` that
            evaluates them where the ants go (same result), or None (no prior).
        fusion: ``"none"``, ``"v2"`` (``phi`` multiplies every transition weight) or ``"v1"``
            (``phi`` multiplies the initial pheromone, scaled by 8 so that a uniform prior leaves
            it unchanged).

    Returns:
        The colony's best path (:class:`ColonyResult`).
    """
    if ants < 1 or iterations < 1:
        raise ConfigError(f"ants and iterations must be >= 1, got {ants} and {iterations}")
    if fusion not in COLONY_FUSIONS:
        raise ConfigError(f"fusion must be one of {', '.join(COLONY_FUSIONS)}; got {fusion!r}")
    need = diagonal_need(corner_cutting, connectivity)
    rules = draw_rho(rules, rng)
    if tuple(start) == tuple(goal):  # no ant needs to move (the compiled core divides by 0)
        return ColonyResult(
            found=True,
            path=((start[0], start[1]),),
            length=0.0,
            ant_steps=0,
            deposits=0,
            rho=rules.rho_value,
        )
    shape = (int(grid.shape[0]), int(grid.shape[1]))
    wp = shape[1] + 2
    blocked = pad_grid(np.ascontiguousarray(grid, dtype=np.bool_))
    tau0 = initial_pheromone(rules, shape, start, goal)
    eta_beta, static = heuristic_field(rules, shape, goal, heuristic)
    lazy = None if phi is None or isinstance(phi, np.ndarray) or fusion == "none" else phi
    known = np.ones(blocked.shape[0], dtype=np.bool_)
    seed = int(rng.integers(0, 2**32))
    while True:
        values = lazy.values if lazy is not None else phi
        fused_static, fused_tau0 = static, tau0
        if isinstance(values, np.ndarray) and fusion != "none":
            padded = np.ones((shape[0] + 2, shape[1] + 2, 8))
            padded[1:-1, 1:-1] = np.maximum(values, PHI_FLOOR)
            flat = padded.reshape(-1, 8)
            if fusion == "v2":
                fused_static = static * flat
            else:
                fused_tau0 = tau0 * (8.0 * flat)
        if lazy is not None:
            known[:] = True
            known.reshape(shape[0] + 2, wp)[1:-1, 1:-1] = lazy.known
        found, best, length, steps, deposits, missing = colony_core(
            blocked,
            wp,
            (start[0] + 1) * wp + start[1] + 1,
            (goal[0] + 1) * wp + goal[1] + 1,
            int(ants),
            int(iterations),
            rules.packed(),
            fused_tau0,
            fused_static,
            eta_beta,
            bool(rules.smooth),
            need,
            seed,
            known,
        )
        if missing < 0 or lazy is None:
            break
        cell = (int(missing // wp) - 1, int(missing % wp) - 1)
        lazy.fill(cell)
        if not lazy.known[cell]:
            raise RuntimeError(f"the prior source left cell {cell} unknown after fill()")
    path = tuple((int(i // wp) - 1, int(i % wp) - 1) for i in best)
    return ColonyResult(
        found=bool(found),
        path=path,
        length=float(length),
        ant_steps=int(steps),
        deposits=int(deposits),
        rho=rules.rho_value,
    )


def map_colony(
    grid: np.ndarray,
    start: Cell,
    goal: Cell,
    *,
    variant: str,
    budget: str = "full",
    heuristic: str = DEFAULT_HEURISTIC,
    corner_cutting: bool = False,
    rho: float | None = None,
    rng: np.random.Generator | None = None,
) -> ColonyResult:
    """One colony of ``variant`` (its own rules, ``rho`` fixed when given) from ``start`` to
    ``goal`` on a whole map already validated by the caller: what the planner ``pfaco_global``
    and the colony experts run, so the same ``rng`` gives the same path (``None``: seed 0)."""
    ants, iterations = budget_size(budget)
    return run_colony(
        grid,
        start,
        goal,
        with_rho(variant_rules(variant), rho),
        ants=ants,
        iterations=iterations,
        rng=np.random.default_rng(0 if rng is None else rng),
        heuristic=heuristic,
        corner_cutting=corner_cutting,
    )


PHI_FLOOR = 1e-6
"""Smallest prior probability used in a weight, so a legal move never gets weight 0."""

COLONY_FUSIONS: tuple[str, ...] = ("none", "v2", "v1")
"""How :func:`run_colony` uses ``phi``: ``"none"`` (not at all), ``"v2"`` (Hybrid v2: every
transition weight) or ``"v1"`` (Hybrid v1: the initial pheromone)."""


__all__ = [
    "COLONY_FUSIONS",
    "PHI_FLOOR",
    "ColonyResult",
    "PhiSource",
    "colony_core",
    "heuristic_field",
    "initial_pheromone",
    "map_colony",
    "run_colony",
]
