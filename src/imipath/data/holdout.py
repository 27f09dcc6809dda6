"""Splits held out by content: map keys, content buckets and an index of every window.

File names are not enough to hold maps out: the public datasets repeat maps across their splits,
max pooling makes more repeats, and a crop of a test map can equal a window of a training map.
This module is what the splits are built and checked with (``docs/data.md``):

- :func:`map_key`: the exact content of a map (its shape and its packed cells), the key two maps
  share if and only if they are equal.
- :func:`content_split`: the split a procedurally generated map belongs to, from its content
  alone, so equal maps always fall into the same split (train, val or test), whatever their seeds;
  training data and the generated benchmark suites draw only maps of their own split
  (:func:`generate_in_split`).
- :data:`HELDOUT_FAMILIES`: the families no training split ever holds.
- :class:`WindowIndex`: every ``side x side`` window of a set of maps, hashed, with an exact
  comparison behind every hit; ``index.find(grid)`` says where a grid occurs, if it does, and
  ``index.find(grid, dihedral=True)`` also finds it rotated or reflected (the 8 elements of D4,
  :mod:`imipath.data.augment`: a model trained with augmentation has seen all 8).
- :func:`dihedral_key`: the content of a map up to rotation and reflection.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Sequence

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from imipath.data.augment import D4_SIZE, transform_array
from imipath.errors import ConfigError, QueryError
from imipath.grid.sampling import Instance, generate_instance

HELDOUT_FAMILIES: tuple[str, ...] = ("alternating_gaps", "shifting_gaps")
"""Families with too few distinct maps to split by content (8-28 distinct maps in 300 draws at
sides 11-30; every test map of the public datasets' files equals a training map): never in a
training or validation split, procedural or public; tested as families never seen."""

MAX_SPLIT_DRAWS = 1000
"""Maps drawn by :func:`generate_in_split` before it gives up (a split holds 1 in 20 contents)."""

CONTENT_BUCKETS = 20
"""Buckets of :func:`content_bucket`; bucket 0 is the val split's, bucket 1 the test split's."""

_SPLIT_OF_BUCKET = {0: "val", 1: "test"}

MAX_WINDOW_SIDE = 64
"""Largest window side :func:`window_hashes` hashes exactly (a window row is one uint64)."""

_ROW_MULT = np.uint64(0x9E3779B97F4A7C15)
"""Odd multiplier of the polynomial that combines a window's row values (mod 2**64)."""

_CHUNK_CELLS = 1 << 22
"""Cells of window-row values hashed per batch of maps (bounds the temporary arrays)."""


def map_key(grid: np.ndarray) -> bytes:
    """The exact content of a bool map ``(H, W)``: its shape and its packed cells."""
    cells = np.ascontiguousarray(grid, dtype=bool)
    if cells.ndim != 2:
        raise ConfigError(f"a map key needs a 2-D map, got shape {cells.shape}")
    h, w = cells.shape
    return h.to_bytes(4, "little") + w.to_bytes(4, "little") + np.packbits(cells).tobytes()


def dihedral_key(grid: np.ndarray) -> bytes:
    """The smallest :func:`map_key` of the 8 rotations and reflections of ``grid``: two maps
    share it if and only if one is a rotation or reflection of the other."""
    return min(map_key(transform_array(np.asarray(grid, dtype=bool), g)) for g in range(D4_SIZE))


def content_bucket(key: bytes) -> int:
    """A bucket in ``0 .. CONTENT_BUCKETS - 1`` drawn from a map key by BLAKE2b."""
    digest = hashlib.blake2b(key, digest_size=8, person=b"imipath-split").digest()
    return int.from_bytes(digest, "little") % CONTENT_BUCKETS


def content_split(key: bytes) -> str:
    """The split of a procedurally generated map: ``"val"`` (1 in 20 of all contents),
    ``"test"`` (1 in 20) or ``"train"`` (the rest). Equal maps share a split."""
    return _SPLIT_OF_BUCKET.get(content_bucket(key), "train")


def check_trainable(families: Iterable[str]) -> None:
    """Refuse training families (or dataset groups ``SOURCE/FAMILY``) that are held out.

    Raises:
        ConfigError: naming the held-out ones.
    """
    held = [f for f in families if f.rpartition("/")[2] in HELDOUT_FAMILIES]
    if held:
        raise ConfigError(
            f"{', '.join(held)}: held out of training (too few distinct maps to split by "
            "content; see docs/data.md), so the shipped models never see these families"
        )


def generate_in_split(
    family: str,
    size: int,
    split: str,
    *,
    rng: np.random.Generator,
    min_distance: float = 0.0,
    corner_cutting: bool = False,
) -> Instance:
    """A generated instance whose map belongs to ``split`` by :func:`content_split`.

    Draws :func:`~imipath.grid.sampling.generate_instance` until the map's content falls into
    ``split`` (about 20 draws for val and test, 1.1 for train).

    Raises:
        QueryError: no map of ``MAX_SPLIT_DRAWS`` draws was in the split.
    """
    for _ in range(MAX_SPLIT_DRAWS):
        inst = generate_instance(
            family, size, rng=rng, min_distance=min_distance, corner_cutting=corner_cutting
        )
        if content_split(map_key(inst.grid)) == split:
            return inst
    raise QueryError(f"no {family} map of side {size} in {MAX_SPLIT_DRAWS} draws is a {split} map")


def _mix(h: np.ndarray) -> np.ndarray:
    """splitmix64's finaliser, elementwise on uint64 (wraps mod 2**64)."""
    with np.errstate(over="ignore"):
        h = h ^ (h >> np.uint64(30))
        h = h * np.uint64(0xBF58476D1CE4E5B9)
        h = h ^ (h >> np.uint64(27))
        h = h * np.uint64(0x94D049BB133111EB)
        return h ^ (h >> np.uint64(31))


def window_hashes(maps: np.ndarray, side: int) -> np.ndarray:
    """Hashes of every ``side x side`` window of a stack of equal-shape maps.

    A window's row values are exact (``side <= 64`` bits each); the rows are combined by a
    polynomial mod 2**64 and mixed, so equal windows always share a hash and unequal ones almost
    never do (:class:`WindowIndex` compares the cells behind every hit).

    Args:
        maps: ``(N, H, W)`` bool.
        side: window side, ``1 <= side <= min(H, W, MAX_WINDOW_SIDE)``.

    Returns:
        ``(N, H - side + 1, W - side + 1)`` uint64; entry ``[n, r, c]`` is the window of map ``n``
        with top-left cell ``(r, c)``.
    """
    n, h, w = maps.shape
    top = min(h, w, MAX_WINDOW_SIDE)
    if not 1 <= side <= top:
        raise ConfigError(f"window side must be in 1..{top}, got {side}")
    weights = np.left_shift(np.uint64(1), np.arange(side, dtype=np.uint64))
    powers = np.ones(side, dtype=np.uint64)
    with np.errstate(over="ignore"):
        for k in range(1, side):
            powers[k] = powers[k - 1] * _ROW_MULT
    out = np.empty((n, h - side + 1, w - side + 1), dtype=np.uint64)
    step = max(1, _CHUNK_CELLS // (h * w * side))
    for lo in range(0, n, step):
        chunk = maps[lo : lo + step].astype(np.uint64)
        rows = sliding_window_view(chunk, side, axis=2) @ weights  # (n, H, W - s + 1)
        with np.errstate(over="ignore"):
            combined = sliding_window_view(rows, side, axis=1) @ powers  # (n, H-s+1, W-s+1)
        out[lo : lo + step] = _mix(combined ^ np.uint64(side))
    return out


class WindowIndex:
    """Every ``side x side`` window of a set of maps, for exact membership queries.

    Args:
        maps: the maps, bool ``(H, W)`` each (any shapes; those smaller than ``side`` add no
            window).
        side: window side in cells, ``1 .. 64``.

    Attributes:
        side: the window side.
        windows: number of windows indexed (before removing repeats).
    """

    def __init__(self, maps: Sequence[np.ndarray], side: int) -> None:
        self.side = side
        self._maps = [np.asarray(m, dtype=bool) for m in maps]
        by_shape: dict[tuple[int, int], list[int]] = {}
        for i, grid in enumerate(self._maps):
            if min(grid.shape) >= side:
                by_shape.setdefault((int(grid.shape[0]), int(grid.shape[1])), []).append(i)
        hashes, where = [], []
        self.windows = 0
        for ids in by_shape.values():
            stack = np.stack([self._maps[i] for i in ids])
            hw = window_hashes(stack, side)
            n, rows, cols = hw.shape
            self.windows += hw.size
            order = np.argsort(hw.ravel())
            flat = hw.ravel()[order]
            first = np.ones(flat.size, dtype=bool)
            first[1:] = flat[1:] != flat[:-1]
            flat, k = flat[first], order[first]
            k, rc = np.divmod(k, rows * cols)
            r, c = np.divmod(rc, cols)
            hashes.append(flat)
            where.append(np.stack([np.asarray(ids)[k], r, c], axis=1))
        if hashes:
            self._hashes = np.concatenate(hashes)
            self._where = np.concatenate(where).astype(np.int32)
            if len(hashes) > 1:
                order = np.argsort(self._hashes)
                self._hashes, self._where = self._hashes[order], self._where[order]
        else:
            self._hashes = np.empty(0, dtype=np.uint64)
            self._where = np.empty((0, 3), dtype=np.int32)

    def find(self, grid: np.ndarray, *, dihedral: bool = False) -> tuple[int, int, int] | None:
        """Where ``grid`` (``side x side``) occurs: ``(map index, row, col)`` of its top-left
        cell, or None when no indexed window equals it. With ``dihedral``, a window equal to
        any rotation or reflection of ``grid`` counts (a window of a transformed map is the
        transformed window of the map)."""
        cells = np.asarray(grid, dtype=bool)
        if cells.shape != (self.side, self.side):
            return None
        for g in range(D4_SIZE if dihedral else 1):
            where = self._find(transform_array(cells, g))
            if where is not None:
                return where
        return None

    def _find(self, cells: np.ndarray) -> tuple[int, int, int] | None:
        h = window_hashes(cells[None], self.side).ravel()[0]
        lo = int(np.searchsorted(self._hashes, h, side="left"))
        hi = int(np.searchsorted(self._hashes, h, side="right"))
        for i in range(lo, hi):
            m, r, c = (int(v) for v in self._where[i])
            if np.array_equal(self._maps[m][r : r + self.side, c : c + self.side], cells):
                return m, r, c
        return None

    def __contains__(self, grid: object) -> bool:
        return isinstance(grid, np.ndarray) and self.find(grid) is not None


class ContentIndex:
    """A set of maps, for the question "is this grid inside them?": equal to one of them or
    to a window of one, rotated, reflected or not (:func:`dihedral_key`,
    ``WindowIndex.find(..., dihedral=True)``). Window indexes are built per side on first use.

    Args:
        maps: the maps, bool ``(H, W)`` each.
    """

    def __init__(self, maps: Sequence[np.ndarray]) -> None:
        self._maps = [np.asarray(m, dtype=bool) for m in maps]
        self._keys = frozenset(dihedral_key(m) for m in self._maps)
        self._windows: dict[int, WindowIndex] = {}

    def __len__(self) -> int:
        return len(self._maps)

    def holds(self, grid: np.ndarray) -> bool | None:
        """True when ``grid`` or one of its 8 transforms equals an indexed map or a window of
        one; False when not; None when only whole maps could be compared (a grid that is not
        square, or of side above :data:`MAX_WINDOW_SIDE`, equal to no map)."""
        cells = np.asarray(grid, dtype=bool)
        if dihedral_key(cells) in self._keys:
            return True
        side = cells.shape[0]
        if cells.shape != (side, side) or side > MAX_WINDOW_SIDE:
            return None
        if side not in self._windows:
            self._windows[side] = WindowIndex(self._maps, side)
        return self._windows[side].find(cells, dihedral=True) is not None


def keys_of(maps: Iterable[np.ndarray]) -> frozenset[bytes]:
    """The :func:`map_key` of every map."""
    return frozenset(map_key(m) for m in maps)


__all__ = [
    "CONTENT_BUCKETS",
    "ContentIndex",
    "HELDOUT_FAMILIES",
    "MAX_SPLIT_DRAWS",
    "MAX_WINDOW_SIDE",
    "WindowIndex",
    "check_trainable",
    "content_bucket",
    "content_split",
    "dihedral_key",
    "generate_in_split",
    "keys_of",
    "map_key",
    "window_hashes",
]
