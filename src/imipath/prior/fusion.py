"""The fusion terms of ImiPath_A* (spec §7): how phi enters ``f'`` of the search.

``f'(n) = g(n) + weight * h(n) + term(a_n | state_m)``, ``term`` one of :data:`FUSIONS` applied
to phi, with ``mu`` (weight of the term) and ``eps`` (inside the log). The search that adds the
term is :func:`imipath.search.prior_astar.prior_astar`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from imipath.grid.moves import NUM_MOVES

FUSIONS: tuple[str, ...] = ("f1", "f2", "f3")
"""Prior-fusion rules of the paper's ablation; ``"f3"`` (the log term) is the default."""


def fusion_term(phi: np.ndarray, fusion: str, mu: float, eps: float) -> np.ndarray:
    """The per-move prior term added to ``f`` of a child reached by that move.

    Args:
        phi: ``(B, 8)`` move probabilities.
        fusion: one of :data:`FUSIONS`.
        mu: weight of the prior term (``f2``, ``f3``).
        eps: added to ``phi`` inside the log (``f3``).

    Returns:
        ``(B, 8)`` float64: ``-mu * log(phi + eps)`` (f3), ``mu * (1 - phi)`` (f2) or ``phi`` (f1).
    """
    p = np.asarray(phi, dtype=np.float64)
    if fusion == "f3":
        return -mu * np.log(p + eps)
    if fusion == "f2":
        return mu * (1.0 - p)
    return p


def shifted_term(fusion: str, mu: float, eps: float) -> Callable[[np.ndarray], np.ndarray]:
    """:func:`fusion_term` minus its value for the uniform prior (1/8), as a cache transform.

    Every node but the root carries the same shift, and the root is alone in the open list when it
    is popped, so the search order is that of the literal ``f'``. The shift makes the term of a
    uniform prior exactly 0, so ``f'`` then has the very floats of the classical A* (adding a
    constant can merge or split ties of octile ``f`` values that differ by rounding only).
    """
    base = uniform_term(fusion, mu, eps)
    return lambda phi: fusion_term(phi, fusion, mu, eps) - base


def uniform_term(fusion: str, mu: float, eps: float) -> float:
    """:func:`fusion_term` of the uniform prior (1/8): the shift of :func:`shifted_term`."""
    return float(fusion_term(np.full((1, 1), 1.0 / NUM_MOVES), fusion, mu, eps)[0, 0])


def heuristic_weight(fusion: str, rho: float) -> float:
    """Weight on ``h``: ``rho``, except 1 for ``f1`` (the paper's ``g + h_local + phi``)."""
    return 1.0 if fusion == "f1" else rho
