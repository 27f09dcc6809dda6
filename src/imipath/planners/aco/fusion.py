"""The ImiPath fusion of a decision prior into an ant colony (spec §8, the paper's Eq. for p_ij).

Per replan, the prior is asked once, in one batch, for every window cell an ant can reach: the
observation at window cell ``i`` is what the agent would observe standing at ``i``, built only
from what it knows now (:meth:`~imipath.observe.window.Knowledge.window_at`: its belief, unknown
= free) with history = the executed trajectory followed by ``i``. The answer ``phi(a | i)`` then

- ``"v2"`` (Hybrid v2, the default): multiplies every transition weight,
  ``p_ij ∝ phi_ij * tau_ij^alpha * eta_ij^beta``, at every step of every iteration;
- ``"v1"`` (Hybrid v1, the ablation): multiplies the initial pheromone only.
"""

from __future__ import annotations

import numpy as np

from imipath.errors import ConfigError
from imipath.grid.moves import NUM_MOVES
from imipath.observe.encode import ObservationEncoder
from imipath.planners.online import LocalContext
from imipath.planners.prior import Prior, UniformPrior

FUSIONS: tuple[str, ...] = ("none", "v2", "v1")
"""``"none"``: the classical variant; ``"v2"``: Hybrid v2 (default of ``imipath_*``); ``"v1"``."""


def window_phi(ctx: LocalContext, prior: Prior, *, radius: int | None = None) -> np.ndarray:
    """The prior's move probabilities at every reachable window cell (or those near the agent).

    Args:
        ctx: the replan's context (window, knowledge, trajectory, start, goal).
        prior: the decision prior; its encoder's ``fov`` must equal the window's.
        radius: evaluate only the reachable cells within this Chebyshev distance of the agent
            (0 = the agent's cell alone); ``None`` = every reachable cell.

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
    encoder = _checked_encoder(ctx, prior)
    mask = ctx.reachable
    if radius is not None:
        c = (fov - 1) // 2
        lo, hi = max(c - radius, 0), min(c + radius + 1, fov)
        mask = np.zeros_like(ctx.reachable)
        mask[lo:hi, lo:hi] = ctx.reachable[lo:hi, lo:hi]
    cells = np.argwhere(mask)
    history = np.asarray(ctx.trajectory, dtype=np.int64).reshape(-1, 2)
    extended = np.empty((history.shape[0] + 1, 2), dtype=np.int64)
    extended[:-1] = history
    obs = np.empty((cells.shape[0], 4, fov, fov), dtype=np.float32)
    for b, (i, j) in enumerate(cells):
        cell = ctx.to_map((int(i), int(j)))
        if cell == ctx.position:
            hist = history
        else:
            extended[-1] = cell
            hist = extended
        encoder.encode(ctx.knowledge.window_at(cell), cell, ctx.start, ctx.goal, hist, out=obs[b])
    probs = np.asarray(prior.probs(obs), dtype=np.float64)
    phi[cells[:, 0], cells[:, 1]] = probs
    return phi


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


__all__ = ["FUSIONS", "agent_phi", "window_phi"]
