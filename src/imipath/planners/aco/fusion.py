"""The ImiPath fusion of a decision prior into an ant colony (spec §8, the paper's Eq. for p_ij).

Per replan, the prior is asked once, in one batch, for every window cell an ant can reach (the
paper's rule; ``prior_radius=0`` of the planners asks for the agent's cell only, a
faster option beyond the paper): the observation at window cell ``i`` is what the agent would
observe standing at ``i``, built only from what it knows now
(:meth:`~imipath.observe.window.Knowledge.window_at`: its belief, unknown = free) with history =
the executed trajectory followed by ``i``. The answer ``phi(a | i)`` then

- ``"v2"`` (Hybrid v2, the default): multiplies every transition weight,
  ``p_ij ∝ phi_ij * tau_ij^alpha * eta_ij^beta``, at every step of every iteration;
- ``"v1"`` (Hybrid v1, the ablation): multiplies the initial pheromone only.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from imipath.errors import ConfigError
from imipath.grid.core import Cell
from imipath.grid.moves import NUM_MOVES
from imipath.observe.encode import (
    CH_GOAL,
    CH_HISTORY,
    CH_OBSTACLE,
    CH_START,
    ObservationEncoder,
    _history_core,
    project_offset,
)
from imipath.planners.engine.online import LocalContext
from imipath.prior import Prior, UniformPrior
from imipath.search.colony import COLONY_FUSIONS

FUSIONS: tuple[str, ...] = COLONY_FUSIONS
"""``"none"``: the classical variant; ``"v2"``: Hybrid v2 (default of ``imipath_*``); ``"v1"``."""


def window_phi(
    ctx: LocalContext, prior: Prior, *, radius: int | None = None, target: Cell | None = None
) -> np.ndarray:
    """The prior's move probabilities at every window cell an ant can reach.

    Evaluated, in one batched call: the reachable window cells within Chebyshev distance
    ``radius`` of the agent (``None`` = all), except ``target`` (the colony's goal, where ants
    stop and never choose). :class:`LazyWindowPhi` gives the colony the same values, evaluated
    only where its ants go.

    Args:
        ctx: the replan's context (window, knowledge, trajectory, start, goal).
        prior: the decision prior; its encoder's ``fov`` must equal the window's.
        radius: Chebyshev radius around the agent; 0 = the agent's cell alone (always evaluated);
            ``None`` = the whole window.
        target: window cell of the colony's goal, or None.

    Returns:
        ``(fov, fov, 8)`` float64; rows of cells not evaluated are ``1/8``.

    Raises:
        ConfigError: the prior's encoder was built for another window size.
    """
    fov = ctx.fov
    phi = np.full((fov, fov, NUM_MOVES), 1.0 / NUM_MOVES)
    if isinstance(prior, UniformPrior):
        return phi  # exact: the uniform prior needs no observations
    if radius == 0:
        phi[ctx.center] = agent_phi(ctx, prior)
        return phi
    cells = np.argwhere(evaluated_cells(ctx, radius, target))
    if cells.shape[0] == 0:
        return phi
    obs = window_observations(ctx, _checked_encoder(ctx, prior), cells)
    phi[cells[:, 0], cells[:, 1]] = np.asarray(prior.probs(obs), dtype=np.float64)
    return phi


def evaluated_cells(ctx: LocalContext, radius: int | None, target: Cell | None) -> np.ndarray:
    """``(fov, fov)`` bool: the window cells whose phi the paper's rule evaluates (see
    :func:`window_phi`; ``radius=0``: the agent's cell)."""
    mask = ctx.reachable.copy()
    if radius is not None:
        mask &= _box(mask.shape, ctx.center, radius)
    if target is not None:
        mask[target] = False
    return mask


def _box(shape: tuple[int, ...], cell: Cell, radius: int) -> np.ndarray:
    """``shape`` bool, True within Chebyshev distance ``radius`` of ``cell``."""
    (i, j), r = cell, radius
    box = np.zeros(shape, dtype=np.bool_)
    box[max(i - r, 0) : i + r + 1, max(j - r, 0) : j + r + 1] = True
    return box


FILL_RADIUS = 1
""":meth:`LazyWindowPhi.fill` evaluates the unknown cells within this Chebyshev radius of the
cell an ant stands on, in one call (measured on paper_large in docs/aco.md)."""


class LazyWindowPhi:
    """:func:`window_phi` evaluated where the colony's ants stand (an engine ``PhiSource``).

    The colony reads phi only at the cells its ants stand on: with ``paper_pfaco`` on
    paper_large this evaluates 39 of the 84 cells :func:`window_phi` does (docs/aco.md). At
    creation the agent's cell is evaluated; :func:`~imipath.search.colony.run_colony` calls
    :meth:`fill` when an ant stands on a cell not evaluated yet and reruns the colony from the
    same seed.
    Each value is the one :func:`window_phi` gives, so the colony's result is the same (tested).

    Attributes:
        values: ``(fov, fov, 8)`` float64, phi where :attr:`known`.
        known: ``(fov, fov)`` bool.
        calls: network calls made.
        evaluated: cells evaluated by them.
    """

    def __init__(
        self, ctx: LocalContext, prior: Prior, *, radius: int | None = None, target: Cell | None
    ) -> None:
        fov = ctx.fov
        self.values = np.full((fov, fov, NUM_MOVES), 1.0 / NUM_MOVES)
        self.calls = self.evaluated = 0
        self._ctx, self._prior = ctx, prior
        if isinstance(prior, UniformPrior):  # exact: the uniform prior needs no observations
            self.known = np.ones((fov, fov), dtype=np.bool_)
            return
        self._encoder = _checked_encoder(ctx, prior)
        self.known = ~evaluated_cells(ctx, radius, target)
        self.fill(ctx.center)

    def fill(self, cell: Cell) -> None:
        """Evaluate, in one call, the cells not known yet within :data:`FILL_RADIUS` of ``cell``
        (``cell`` is known afterwards; one no rule evaluates keeps ``1/8``)."""
        self._evaluate(_box(self.known.shape, cell, FILL_RADIUS))
        self.known[cell] = True

    def fill_all(self) -> None:
        """Evaluate every wanted cell not known yet, in one call (what :func:`window_phi` does)."""
        self._evaluate(np.ones_like(self.known))

    def _evaluate(self, region: np.ndarray) -> None:
        cells = np.argwhere(region & ~self.known)  # known already holds every unwanted cell
        if cells.shape[0] == 0:
            return
        obs = window_observations(self._ctx, self._encoder, cells)
        probs = np.asarray(self._prior.probs(obs), dtype=np.float64)
        self.values[cells[:, 0], cells[:, 1]] = probs
        self.known[cells[:, 0], cells[:, 1]] = True
        self.calls += 1
        self.evaluated += cells.shape[0]


def window_observations(
    ctx: LocalContext, encoder: ObservationEncoder, cells: np.ndarray
) -> np.ndarray:
    """The observations the agent would have at window ``cells``, ``(B, 4, fov, fov)`` float32.

    Equal to :meth:`~imipath.observe.encode.ObservationEncoder.encode` of
    ``knowledge.window_at(cell)`` with history = the trajectory followed by the cell (the agent's
    own cell: the trajectory itself), built in one compiled pass.

    Args:
        ctx: the replan's context.
        encoder: the prior's encoder (``fov``, ``gamma``, ``projection``).
        cells: ``(B, 2)`` window cells.
    """
    fov = ctx.fov
    out = np.zeros((cells.shape[0], 4, fov, fov), dtype=np.float32)
    _encode_cells(
        np.ascontiguousarray(ctx.knowledge.belief),
        np.ascontiguousarray(cells, dtype=np.int64) + np.asarray(ctx.origin, dtype=np.int64),
        np.asarray(ctx.position, dtype=np.int64),
        np.asarray(ctx.start, dtype=np.int64),
        np.asarray(ctx.goal, dtype=np.int64),
        np.asarray(ctx.trajectory, dtype=np.int64).reshape(-1, 2),
        float(encoder.gamma),
        encoder.projection,
        out,
    )
    return out


_project = njit(cache=True)(project_offset)


@njit(cache=True)
def _encode_cells(
    belief: np.ndarray,
    cells: np.ndarray,
    position: np.ndarray,
    start: np.ndarray,
    goal: np.ndarray,
    traj: np.ndarray,
    gamma: float,
    projection: str,
    out: np.ndarray,
) -> None:
    """Fill ``out`` ``(B, 4, fov, fov)`` with the observations at map ``cells`` ``(B, 2)``.

    ``belief`` ``(H, W)`` bool (unknown = free, off-map blocked); the cue cells and the history
    come from the encoder's own :func:`~imipath.observe.encode.project_offset` and history kernel.
    """
    h, w = belief.shape
    fov = out.shape[2]
    r = (fov - 1) // 2
    extended = np.empty((traj.shape[0] + 1, 2), dtype=np.int64)
    extended[:-1] = traj
    for b in range(cells.shape[0]):
        cr, cc = cells[b, 0], cells[b, 1]
        for i in range(fov):
            for j in range(fov):
                mr, mc = cr - r + i, cc - r + j
                if mr < 0 or mr >= h or mc < 0 or mc >= w or belief[mr, mc]:
                    out[b, CH_OBSTACLE, i, j] = 1.0
        si, sj = _project(start[0] - cr, start[1] - cc, fov, projection)
        out[b, CH_START, si, sj] = 1.0
        gi, gj = _project(goal[0] - cr, goal[1] - cc, fov, projection)
        out[b, CH_GOAL, gi, gj] = 1.0
        if cr == position[0] and cc == position[1]:
            _history_core(traj, cr - r, cc - r, fov, gamma, out[b, CH_HISTORY])
        else:
            extended[-1, 0], extended[-1, 1] = cr, cc
            _history_core(extended, cr - r, cc - r, fov, gamma, out[b, CH_HISTORY])


def agent_phi(ctx: LocalContext, prior: Prior) -> np.ndarray:
    """The prior's move probabilities at the agent's own cell, ``(8,)`` float64 (one call).

    The observation is the agent's own: its window, its trajectory as history.

    Raises:
        ConfigError: the prior's encoder was built for another window size.
    """
    if isinstance(prior, UniformPrior):
        return np.full(NUM_MOVES, 1.0 / NUM_MOVES)
    encoder = _checked_encoder(ctx, prior)
    obs = encoder.encode(
        ctx.knowledge.window_at(ctx.position), ctx.position, ctx.start, ctx.goal, ctx.trajectory
    )
    return np.asarray(prior.probs(obs[None]), dtype=np.float64)[0]


def _checked_encoder(ctx: LocalContext, prior: Prior) -> ObservationEncoder:
    encoder = prior.encoder
    if encoder.fov != ctx.fov:
        fov = ctx.fov
        raise ConfigError(
            f"the prior expects {encoder.fov}x{encoder.fov} observations but the planner's "
            f"window is {fov}x{fov}; pass fov={encoder.fov} or a prior trained for fov={fov}"
        )
    return encoder


__all__ = [
    "FILL_RADIUS",
    "FUSIONS",
    "LazyWindowPhi",
    "agent_phi",
    "evaluated_cells",
    "window_observations",
    "window_phi",
]
