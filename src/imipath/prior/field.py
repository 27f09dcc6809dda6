"""Dense decision priors: the agent's seen map in, phi at every cell of the map out.

A :class:`FieldPrior` answers in one call what a move prior (:class:`~imipath.prior.Prior`)
answers one state at a time: ``phi(a | m)`` for every cell ``m`` of the map, given what the agent
has seen so far (ImiPath+, beyond the paper; docs/imipath_astar.md). Its input
(:func:`field_features`) is built from the seen map alone, so it never peeks:

- channel 0: on the map (1 everywhere; a network's zero padding then marks the off-map cells);
- channel 1: seen blocked;
- channel 2: unknown (never inside any window the agent observed);
- channel 3: the optimistic cost-to-go to the goal over the seen map with unknown cells free
  (what A*_Local's recovery plans with), divided by ``H + W``, 0 on blocked and unreachable cells;
- channel 4: the goal cell.

Its target (:func:`optimal_move_masks`) is the oracle's: the moves that keep a shortest path to
the goal on the TRUE map, so a perfect field prior is the oracle of ``benchmarks/oracle_prior.py``.
"""

from __future__ import annotations

import weakref
from typing import Protocol, runtime_checkable

import numpy as np

from imipath.grid.core import Cell
from imipath.grid.moves import DIAGONAL, MOVE_COST, MOVES, NUM_MOVES
from imipath.search.dijkstra import GrowingDistance, distance_field

FIELD_CHANNELS = 5
"""Input channels of a field prior (the module docstring)."""

FIELD_VERSION = 1
"""Version of :func:`field_features`; stored in every field-prior checkpoint."""


@runtime_checkable
class FieldPrior(Protocol):
    """phi at every cell from the seen map (module docstring)."""

    def field(self, features: np.ndarray) -> np.ndarray:
        """``(H, W, 8)`` float32 move probabilities, rows summing to 1, for ``(5, H, W)``
        features of :func:`field_features`."""
        ...


def field_features(
    blocked: np.ndarray, known: np.ndarray, goal: Cell, distance: GrowingDistance | None = None
) -> np.ndarray:
    """The input of a field prior, ``(5, H, W)`` float32 (module docstring).

    Args:
        blocked: ``(H, W)`` bool, cells seen blocked.
        known: ``(H, W)`` bool, cells seen (blocked or free).
        goal: the goal cell (free in the belief: unknown or seen free).
        distance: the cost-to-go kept over the episode's seen maps (repaired where the new
            walls cut it, for large maps); ``None``: searched afresh.
    """
    h, w = blocked.shape
    out = np.zeros((FIELD_CHANNELS, h, w), dtype=np.float32)
    belief = blocked & known
    out[0] = 1.0
    out[1] = belief
    out[2] = ~known
    dist = distance_field(belief, goal) if distance is None else distance.update(belief, goal)
    finite = np.isfinite(dist)
    out[3][finite] = dist[finite] / (h + w)
    out[4][goal] = 1.0
    return out


def optimal_move_masks(grid: np.ndarray, goal: Cell, *, corner_cutting: bool = False) -> np.ndarray:
    """``(H, W, 8)`` bool: the moves from each cell that keep a shortest path to ``goal`` on
    ``grid`` (all False on blocked cells, at the goal and where the goal is unreachable)."""
    field = distance_field(grid, goal, corner_cutting=corner_cutting)
    h, w = grid.shape
    pad_f = np.pad(field, 1, constant_values=np.inf)
    pad_g = np.pad(grid, 1, constant_values=True)
    here = field
    slack = 1e-9 * np.maximum(1.0, np.where(np.isfinite(here), here, 1.0))
    out = np.zeros((h, w, NUM_MOVES), dtype=np.bool_)
    for k, (dr, dc) in enumerate(MOVES.tolist()):
        there = pad_f[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w]
        legal = ~pad_g[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w]
        if DIAGONAL[k]:
            side_a = pad_g[1 + dr : 1 + dr + h, 1 : 1 + w]
            side_b = pad_g[1 : 1 + h, 1 + dc : 1 + dc + w]
            legal &= ~(side_a & side_b) if corner_cutting else ~(side_a | side_b)
        with np.errstate(invalid="ignore"):
            out[..., k] = legal & (np.abs(MOVE_COST[k] + there - here) <= slack)
    out &= np.isfinite(here)[..., None]
    return out


def field_radius(prior: FieldPrior) -> int | None:
    """How far, in cells (Chebyshev), one input cell reaches into ``prior``'s output: its
    ``radius`` attribute where it states one (a network's receptive field), else ``None``
    (then only the whole map is exact)."""
    radius = getattr(prior, "radius", None)
    return radius if isinstance(radius, int) and radius >= 0 else None


TILE = 32
"""Output side of one tile of a :class:`TiledField` (cells)."""


def dirty_blocks(changed: np.ndarray, tile: int, radius: int) -> np.ndarray:
    """``(ceil(H / tile), ceil(W / tile))`` bool: the ``tile x tile`` blocks of the map whose
    input crop (the block grown by ``radius`` cells, clipped to the map) holds a True cell of
    ``changed`` ``(H, W)`` bool: those whose output a prior of receptive ``radius`` may change."""
    h, w = changed.shape
    t, r = tile, radius
    bi, bj = -(-h // t), -(-w // t)
    rows = np.flatnonzero(changed.any(axis=1))
    if rows.size == 0:
        return np.zeros((bi, bj), dtype=np.bool_)
    cols = np.flatnonzero(changed.any(axis=0))
    r0, r1, c0, c1 = int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1
    table = np.zeros((r1 - r0 + 1, c1 - c0 + 1), dtype=np.int64)  # summed-area table of the
    table[1:, 1:] = changed[r0:r1, c0:c1].cumsum(0).cumsum(1)  # changed cells' bounding box
    a0 = np.clip(np.arange(bi) * t - r - r0, 0, r1 - r0)[:, None]
    a1 = np.clip((np.arange(bi) + 1) * t + r - r0, 0, r1 - r0)[:, None]
    b0 = np.clip(np.arange(bj) * t - r - c0, 0, c1 - c0)[None, :]
    b1 = np.clip((np.arange(bj) + 1) * t + r - c0, 0, c1 - c0)[None, :]
    return (table[a1, b1] - table[a0, b1] - table[a1, b0] + table[a0, b0]) > 0


class TiledField:
    """phi of one seen map, evaluated tile by tile where it is read (never the whole map).

    A ``TILE x TILE`` tile is the prior's output on its input crop, the tile grown by the
    prior's radius on every side (clipped to the map, where the network's zero padding is the
    full map's own): the same phi as one pass over the whole map, up to float rounding
    (tested). The cost of a read is one pass over ``(TILE + 2 radius)^2`` cells for each tile
    not read before. Given the field of the previous seen map, a tile it evaluated whose input
    crop is unchanged keeps its phi (the same pass on the same input), so a refresh costs passes
    only near the cells whose features changed.

    Args:
        prior: the field prior.
        features: ``(5, H, W)`` of :func:`field_features` (kept, not copied).
        radius: :func:`field_radius` of ``prior``.
        tile: the tile side.
        previous: the field of the previous seen map: its tiles are kept where its prior,
            radius, tile and shape are these and the crop is unchanged; ``None``: none.

    Attributes:
        passes: forward passes so far (tiles evaluated).
        kept: tiles taken over from ``previous``.
        kept_tiles: ``(tiles high, tiles wide)`` bool, which (phi the same as ``previous``'s).
        previous: a weak reference to ``previous`` where tiles were taken over, else ``None``.
    """

    def __init__(
        self,
        prior: FieldPrior,
        features: np.ndarray,
        radius: int,
        tile: int = TILE,
        previous: TiledField | None = None,
    ) -> None:
        self.prior = prior
        self.features = features
        self.radius = radius
        self.tile = tile
        h, w = features.shape[1:]
        self.passes = self.kept = 0
        self.phi: np.ndarray
        self.done: np.ndarray
        same = previous is not None and (
            (previous.prior, previous.radius, previous.tile) == (prior, radius, tile)
            and previous.features.shape == features.shape
        )
        self.previous: weakref.ref[TiledField] | None = None
        if previous is not None and same:
            changed = (features != previous.features).any(axis=0)
            self.phi = previous.phi.copy()
            self.done = previous.done & ~dirty_blocks(changed, tile, radius)
            self.kept = int(self.done.sum())
            self.previous = weakref.ref(previous)
        else:
            self.phi = np.zeros((h, w, NUM_MOVES), dtype=np.float32)
            self.done = np.zeros((-(-h // tile), -(-w // tile)), dtype=np.bool_)
        self.kept_tiles = self.done.copy()

    def at(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """``(N, 8)`` phi at the map cells ``(rows[i], cols[i])``."""
        t = self.tile
        self._fill(set(zip((rows // t).tolist(), (cols // t).tolist(), strict=True)))
        return self.phi[rows, cols]

    def region(self, rows: slice, cols: slice) -> np.ndarray:
        """``(h, w, 8)`` phi over the map block ``[rows, cols]`` (non-empty, step 1)."""
        t = self.tile
        ti = range(rows.start // t, (rows.stop - 1) // t + 1)
        tj = range(cols.start // t, (cols.stop - 1) // t + 1)
        self._fill({(i, j) for i in ti for j in tj})
        return self.phi[rows, cols]

    def _fill(self, tiles: set[tuple[int, int]]) -> None:
        for i, j in sorted(tiles):
            if not self.done[i, j]:
                self._evaluate(i, j)

    def _evaluate(self, i: int, j: int) -> None:
        h, w = self.features.shape[1:]
        t, r = self.tile, self.radius
        r0, c0, r1, c1 = i * t, j * t, min((i + 1) * t, h), min((j + 1) * t, w)
        a0, b0, a1, b1 = max(r0 - r, 0), max(c0 - r, 0), min(r1 + r, h), min(c1 + r, w)
        out = self.prior.field(np.ascontiguousarray(self.features[:, a0:a1, b0:b1]))
        self.phi[r0:r1, c0:c1] = out[r0 - a0 : r1 - a0, c0 - b0 : c1 - b0]
        self.done[i, j] = True
        self.passes += 1


class UniformFieldPrior:
    """phi = 1/8 at every cell: the prior-free field."""

    radius = 0
    """An input cell reaches no other cell's output (phi does not read the map)."""

    def field(self, features: np.ndarray) -> np.ndarray:
        """``(H, W, 8)`` float32 of 1/8 for ``(5, H, W)`` features."""
        return np.full((*features.shape[1:], NUM_MOVES), 1.0 / NUM_MOVES, dtype=np.float32)


__all__ = [
    "FIELD_CHANNELS",
    "FIELD_VERSION",
    "FieldPrior",
    "TILE",
    "TiledField",
    "field_features",
    "field_radius",
    "optimal_move_masks",
    "UniformFieldPrior",
]
