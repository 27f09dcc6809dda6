"""Occupancy priors: the agent's seen map in, ``P(blocked)`` at every cell out (ImiPath+,
beyond the paper; docs/occupancy.md).

An :class:`OccupancyPrior` predicts the map where the agent has not looked, from the features of
:func:`~imipath.prior.field.field_features` (the seen map alone, so it never peeks). The
expected-cost search (:mod:`imipath.search.expected_cost`) plans on what it says; the planner
(:mod:`imipath.planners.occupancy`) overwrites the seen cells with what was seen.

- :class:`FreespaceOccupancy`: ``p = 0`` (unknown = free), the prior-free twin's;
- :class:`OracleOccupancy`: the true map (peeks by design; a bound for benchmarks and tests);
- :class:`NoisyOracleOccupancy`: a calibrated noisy oracle, the bound at a given quality;
- :class:`ChangedTiles`: any of them (a network) over an episode's seen maps, recomputed only
  where its input changed (maps at MovingAI scale).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from imipath.errors import ConfigError
from imipath.prior.field import dirty_blocks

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


class ChangedTiles:
    """An occupancy prior over the successive seen maps of one episode, recomputed only where its
    input changed.

    The prior's output at a cell reads its input within ``radius`` cells (Chebyshev; a network's
    receptive radius), so a ``tile x tile`` block of the map whose input crop (the block grown by
    ``radius``, clipped to the map) is the same as at the previous call keeps its output. The
    blocks whose crop changed are computed again: on one crop around all of them when their
    bounding box holds at most twice their number of blocks (they are near each other, as after
    one step's view), else one crop each; a box wider than ``chunk`` blocks is cut into boxes of
    at most ``chunk x chunk``, so one pass never holds the network's activations over more than
    ``(chunk * tile + 2 * radius) ** 2`` cells (the first call covers the whole map; in one pass
    at 1024x1024 it set the episode's peak memory, docs/scale.md). Each crop is grown by
    ``radius``, so the output is the whole-map pass's up to float rounding (tested).

    Args:
        prior: the occupancy prior (``(5, H, W)`` features in, ``(H, W)`` out).
        radius: its receptive radius, cells.
        tile: the block side, cells.
        chunk: the most blocks a side of one pass covers.

    Attributes:
        passes: forward passes so far.
        cells: input cells put through the prior so far (what the whole-map passes would put is
            ``calls * H * W``).
        calls: calls of :meth:`occupancy`.
        written: the ``(rows, cols)`` slices of the blocks the last call computed again (the
            output is as before everywhere else).
    """

    def __init__(self, prior: OccupancyPrior, radius: int, tile: int = 32, chunk: int = 8) -> None:
        if radius < 0 or tile < 1 or chunk < 1:
            raise ConfigError(
                f"radius must be >= 0, tile and chunk >= 1; got {radius}, {tile} and {chunk}"
            )
        self.prior, self.radius, self.tile, self.chunk = prior, int(radius), int(tile), int(chunk)
        self.passes = self.cells = self.calls = 0
        self._features: np.ndarray | None = None
        self._p: np.ndarray = np.zeros((0, 0), dtype=np.float32)
        self.written: list[tuple[slice, slice]] = []

    def occupancy(self, features: np.ndarray) -> np.ndarray:
        """``(H, W)`` float32 ``P(blocked)`` for ``(5, H, W)`` features (a new array)."""
        feats = np.ascontiguousarray(features, dtype=np.float32)
        self.calls += 1
        if self._features is None or self._features.shape != feats.shape:
            self._p = np.zeros(feats.shape[1:], dtype=np.float32)
            dirty = np.ones(self._blocks(feats.shape[1:]), dtype=np.bool_)
        else:
            dirty = dirty_blocks((feats != self._features).any(axis=0), self.tile, self.radius)
        self._features = feats.copy()
        blocks = [(int(i), int(j)) for i, j in np.argwhere(dirty)]
        self.written = []
        if blocks:
            rows, cols = [b[0] for b in blocks], [b[1] for b in blocks]
            i0, i1, j0, j1 = min(rows), max(rows) + 1, min(cols), max(cols) + 1
            if (i1 - i0) * (j1 - j0) <= 2 * len(blocks):
                k = self.chunk
                for a in range(i0, i1, k):
                    for b in range(j0, j1, k):
                        part = [(i, j) for i, j in blocks if a <= i < a + k and b <= j < b + k]
                        if part:
                            box = (a, min(a + k, i1), b, min(b + k, j1))
                            self._compute(feats, box, part)
            else:
                for i, j in blocks:
                    self._compute(feats, (i, i + 1, j, j + 1), [(i, j)])
        return self._p.copy()

    def _blocks(self, shape: tuple[int, ...]) -> tuple[int, int]:
        return -(-shape[0] // self.tile), -(-shape[1] // self.tile)

    def _compute(
        self, feats: np.ndarray, box: tuple[int, int, int, int], blocks: list[tuple[int, int]]
    ) -> None:
        """One pass on the crop of the blocks ``box`` (half-open block rows and columns), grown by
        the radius; write the output of ``blocks``."""
        h, w = feats.shape[1:]
        t, r = self.tile, self.radius
        i0, i1, j0, j1 = box
        a0, b0 = max(i0 * t - r, 0), max(j0 * t - r, 0)
        a1, b1 = min(i1 * t + r, h), min(j1 * t + r, w)
        out = np.asarray(self.prior.occupancy(np.ascontiguousarray(feats[:, a0:a1, b0:b1])))
        self.passes += 1
        self.cells += (a1 - a0) * (b1 - b0)
        for i, j in blocks:
            r0, c0 = i * t, j * t
            r1, c1 = min(r0 + t, h), min(c0 + t, w)
            self._p[r0:r1, c0:c1] = out[r0 - a0 : r1 - a0, c0 - b0 : c1 - b0]
            self.written.append((slice(r0, r1), slice(c0, c1)))


__all__ = [
    "OCCUPANCY_MODEL",
    "ChangedTiles",
    "FreespaceOccupancy",
    "NoisyOracleOccupancy",
    "OccupancyPrior",
    "OracleOccupancy",
]
