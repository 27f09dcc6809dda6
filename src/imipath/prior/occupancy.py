"""Occupancy priors: the agent's seen map in, ``P(blocked)`` at every cell out (ImiPath+,
beyond the paper; docs/occupancy.md).

An :class:`OccupancyPrior` predicts the map where the agent has not looked, from the features of
:func:`~imipath.prior.field.field_features` (the seen map alone, so it never peeks). The
expected-cost search (:mod:`imipath.search.expected_cost`) plans on what it says; the planner
(:mod:`imipath.planners.occupancy`) overwrites the seen cells with what was seen.

- :class:`FreespaceOccupancy`: ``p = 0`` (unknown = free), the prior-free twin's;
- :class:`OracleOccupancy`: the true map (peeks by design; a bound for benchmarks and tests);
- :class:`NoisyOracleOccupancy`: a calibrated noisy oracle, the bound at a given quality.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from imipath.errors import ConfigError

OCCUPANCY_MODEL = "occupancy"
"""Name of the shipped occupancy prior."""


@runtime_checkable
class OccupancyPrior(Protocol):
    """``P(blocked)`` at every cell from the seen map (module docstring)."""

    def occupancy(self, features: np.ndarray) -> np.ndarray:
        """``(H, W)`` float32 in ``[0, 1]`` for ``(5, H, W)`` features of
        :func:`~imipath.prior.field.field_features`."""
        ...


class FreespaceOccupancy:
    """``p = 0`` everywhere: unknown cells free (the freespace assumption)."""

    def occupancy(self, features: np.ndarray) -> np.ndarray:
        """``(H, W)`` float32 zeros."""
        return np.zeros(features.shape[1:], dtype=np.float32)


class OracleOccupancy:
    """The true map as the prior (it reads the map: for bounds and tests, never a planner of a
    suite).

    Args:
        grid: the true map ``(H, W)`` bool.
    """

    def __init__(self, grid: np.ndarray) -> None:
        self.grid = np.asarray(grid, dtype=np.bool_)

    def occupancy(self, features: np.ndarray) -> np.ndarray:
        """``(H, W)`` float32: 1 on blocked cells, 0 on free ones."""
        del features
        return self.grid.astype(np.float32)


class NoisyOracleOccupancy:
    """A calibrated noisy oracle: each cell's truth seen through a binary channel that reports
    it right with probability ``q``, and ``p`` the exact posterior ``P(blocked | report)`` under
    the prior ``rho`` (the map family's density). ``q = 1`` is the oracle, ``q = 0.5`` knows only
    ``rho``. The reports are drawn once per episode (a fixed map of them), so the prior is a
    function of the cell, as a network's is.

    Args:
        grid: the true map ``(H, W)`` bool.
        q: channel accuracy in ``[0.5, 1]``.
        rho: prior density in ``(0, 1)``.
        rng: draws the reports.
    """

    def __init__(self, grid: np.ndarray, q: float, rho: float, *, rng: np.random.Generator) -> None:
        if not (0.5 <= q <= 1.0) or not (0.0 < rho < 1.0):
            raise ConfigError(f"q must be in [0.5, 1] and rho in (0, 1); got q={q}, rho={rho}")
        truth = np.asarray(grid, dtype=np.bool_)
        report = truth ^ (rng.random(truth.shape) >= q)
        says_blocked = q * rho / (q * rho + (1 - q) * (1 - rho))
        says_free = (1 - q) * rho / ((1 - q) * rho + q * (1 - rho))
        self.p = np.where(report, says_blocked, says_free).astype(np.float32)

    def occupancy(self, features: np.ndarray) -> np.ndarray:
        """``(H, W)`` float32, the posterior of each cell's report."""
        del features
        return self.p


__all__ = [
    "OCCUPANCY_MODEL",
    "FreespaceOccupancy",
    "NoisyOracleOccupancy",
    "OccupancyPrior",
    "OracleOccupancy",
]
