"""D4 data augmentation: the 8 rotations and reflections of the square window.

Element ``g`` in ``0..7`` is "rotate ``g % 4`` quarter turns counter-clockwise (``np.rot90``),
then, when ``g >= 4``, mirror left-right (reverse the columns)". It acts on

- arrays, over their last two axes: a window ``(W, W)``, an observation ``(4, W, W)``, a batch
  ``(B, 4, W, W)`` or a whole map ``(H, W)`` (:func:`transform_array`);
- map cells, given the map shape (:func:`transform_cell`);
- move labels in the order ``N=0, NE, E, SE, S, SW, W, NW=7`` (:func:`transform_moves`) and 8-bit
  optimal-move masks (:func:`transform_masks`).

Every channel of the observation is equivariant: transforming a map and a query (start, goal,
trajectory), then encoding at the transformed cell, gives the transformed observation. For
``M_O`` and ``M_T`` this is exact by construction, and so it is for cues inside the window and for
the ``"clamp"`` projection. The ``"polar"`` projection rounds with ``floor(v + 0.5)``, which is
not symmetric at exact half-integers, so it could break equivariance only where
``r_max cos(theta)`` (or ``r_max sin(theta)``) is a half-integer:
``cos(theta) = (2m + 1) / (2 r_max)``.
No integer offset has such an angle: its tangent would be rational, which needs
``4 r_max^2 - (2m + 1)^2`` to be a perfect square ``k^2``, impossible since an odd square plus
``k^2`` is ``1`` or ``2`` modulo 4, never ``0``. Rational angles stay far from these irrational
ones, so floating-point rounding does not reach them either; ``tests/test_augment.py`` checks
every offset up to 60 cells away (``W = 11``, both projections, all 8 elements). Augmentation is
therefore exact for every observation this encoder makes.
"""

from __future__ import annotations

import numpy as np

from imipath.errors import ConfigError
from imipath.grid.core import Cell
from imipath.grid.moves import MOVES, NUM_MOVES

D4_SIZE = 8
"""Number of symmetries of the square."""

D4_NAMES: tuple[str, ...] = (
    "identity",
    "rot90",
    "rot180",
    "rot270",
    "flip",
    "rot90_flip",
    "rot180_flip",
    "rot270_flip",
)
"""A name per element, in index order (rotations are counter-clockwise, flip is left-right)."""


def _check(g: object) -> int:
    if not isinstance(g, (int, np.integer)) or isinstance(g, bool) or not 0 <= g < D4_SIZE:
        raise ConfigError(f"a D4 element is an integer in [0, {D4_SIZE}), got {g!r}")
    return int(g)


def transform_array(a: np.ndarray, g: int) -> np.ndarray:
    """Apply element ``g`` to the last two axes of ``a``.

    Args:
        a: array ``(..., H, W)``.
        g: element index in ``0..7``.

    Returns:
        A C-contiguous copy ``(..., H', W')`` (``H' = W`` and ``W' = H`` for odd quarter turns).
    """
    g = _check(g)
    out = np.rot90(a, g % 4, axes=(-2, -1))
    if g >= 4:
        out = out[..., ::-1]
    return np.ascontiguousarray(out)


def transform_shape(shape: tuple[int, int], g: int) -> tuple[int, int]:
    """The shape ``(H', W')`` of a ``(H, W)`` array after element ``g``."""
    g = _check(g)
    h, w = int(shape[0]), int(shape[1])
    return (w, h) if g % 2 else (h, w)


def transform_cell(cell: Cell, shape: tuple[int, int], g: int) -> Cell:
    """Where cell ``(row, col)`` of a ``(H, W)`` array lands under element ``g``.

    ``transform_array(a, g)[transform_cell(cell, a.shape, g)] == a[cell]``.
    """
    g = _check(g)
    r, c = int(cell[0]), int(cell[1])
    h, w = int(shape[0]), int(shape[1])
    for _ in range(g % 4):  # np.rot90 once: (r, c) -> (w - 1 - c, r), shape (h, w) -> (w, h)
        r, c, h, w = w - 1 - c, r, w, h
    if g >= 4:
        c = w - 1 - c
    return r, c


def inverse(g: int) -> int:
    """The element undoing ``g`` (reflections are their own inverse)."""
    g = _check(g)
    return (4 - g) % 4 if g < 4 else g


def _move_permutation(g: int) -> np.ndarray:
    perm = np.empty(NUM_MOVES, dtype=np.int64)
    for k in range(NUM_MOVES):
        r, c = transform_cell((1 + int(MOVES[k, 0]), 1 + int(MOVES[k, 1])), (3, 3), g)
        perm[k] = int(np.flatnonzero((MOVES[:, 0] == r - 1) & (MOVES[:, 1] == c - 1))[0])
    return perm


_MOVE_PERM = np.stack([_move_permutation(g) for g in range(D4_SIZE)])
_MOVE_PERM.setflags(write=False)
_BITS = (np.arange(256)[:, None] >> np.arange(NUM_MOVES)[None, :]) & 1
_MASK_TABLE = np.stack(
    [
        (_BITS << _MOVE_PERM[g][None, :]).sum(axis=1).astype(np.uint8)  # bit k -> bit perm[k]
        for g in range(D4_SIZE)
    ]
)
_MASK_TABLE.setflags(write=False)


def move_permutation(g: int) -> np.ndarray:
    """``(8,)`` int64: move ``k`` becomes move ``move_permutation(g)[k]`` under element ``g``."""
    return _MOVE_PERM[_check(g)].copy()


def transform_moves(moves: np.ndarray, g: int) -> np.ndarray:
    """Remap move indices ``(...,)`` under element ``g``; same shape and dtype."""
    moves = np.asarray(moves)
    return _MOVE_PERM[_check(g)][moves.astype(np.int64)].astype(moves.dtype)


def transform_masks(masks: np.ndarray, g: int) -> np.ndarray:
    """Remap uint8 optimal-move masks ``(...,)`` under ``g``: bit ``k`` goes to bit ``perm[k]``."""
    return _MASK_TABLE[_check(g)][np.asarray(masks, dtype=np.uint8)]


def augment(
    obs: np.ndarray, moves: np.ndarray, masks: np.ndarray, g: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One element applied to observations ``(..., 4, W, W)``, their moves and masks."""
    return transform_array(obs, g), transform_moves(moves, g), transform_masks(masks, g)


def augment_batch(
    obs: np.ndarray, moves: np.ndarray, masks: np.ndarray, *, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A uniformly drawn element per sample.

    Args:
        obs: ``(B, C, W, W)``.
        moves: ``(B,)`` move indices.
        masks: ``(B,)`` uint8 masks.
        rng: the random source.

    Returns:
        ``(obs, moves, masks, elements)``: transformed copies and the ``(B,)`` int64 elements used.
    """
    b = obs.shape[0]
    elements = np.asarray(rng.integers(D4_SIZE, size=b), dtype=np.int64)
    out_obs = np.empty_like(obs)
    out_moves = np.empty_like(np.asarray(moves))
    out_masks = np.empty(b, dtype=np.uint8)
    for g in range(D4_SIZE):
        idx = np.flatnonzero(elements == g)
        if idx.size:
            out_obs[idx], out_moves[idx], out_masks[idx] = augment(
                obs[idx], np.asarray(moves)[idx], np.asarray(masks)[idx], g
            )
    return out_obs, out_moves, out_masks, elements


__all__ = [
    "D4_NAMES",
    "D4_SIZE",
    "augment",
    "augment_batch",
    "inverse",
    "move_permutation",
    "transform_array",
    "transform_cell",
    "transform_masks",
    "transform_moves",
    "transform_shape",
]
