"""Reading a demonstration dataset: :func:`open_dataset` and the memory-mapped :class:`Dataset`.

:func:`open_dataset` checks the manifest against this code (format, observation and move
versions, channels), that every shard exists with the recorded size and header, and (by default)
each shard's SHA-256; any failure raises :class:`~imipath.errors.DatasetError`. Samples are read
through ``np.memmap`` and decoded on access to float32 observations. The file format is
:mod:`imipath.data.shards`.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, overload

import numpy as np

from imipath.data.shards import (
    MANIFEST,
    MAP_COLUMNS,
    MoveArrays,
    ShardArrays,
    ShardRecord,
    check_manifest,
    read_json,
    read_shard,
    unpack_observations,
)
from imipath.errors import DatasetError
from imipath.files import file_sha256


@dataclass(frozen=True, kw_only=True, eq=False)
class Batch(MoveArrays):
    """Decoded samples.

    Attributes:
        obs: ``(B, 4, W, W)`` float32 observations.
        moves: ``(B,)`` int64 expert moves.
        masks: ``(B, 8)`` bool optimal moves (column ``j`` = move ``j``).
        mask_bits: ``(B,)`` uint8, the same masks as stored.
        map_ids: ``(B,)`` int64.
        steps: ``(B,)`` int32 positions along the trajectories.
    """

    obs: np.ndarray
    masks: np.ndarray
    mask_bits: np.ndarray
    map_ids: np.ndarray
    steps: np.ndarray

    def targets(self, kind: str = "soft") -> np.ndarray:
        """``(B, 8)`` float32 target distributions, ``"onehot"`` or ``"soft"``."""
        from imipath.data.demonstrations import targets

        return targets(self.moves, self.mask_bits, kind)


class Dataset:
    """One split of a demonstration dataset, memory-mapped.

    Use :func:`open_dataset` to build one. ``len(ds)`` samples; ``ds[i]`` is
    ``(obs (4, W, W) float32, move int, mask (8,) bool)``; ``ds[a:b]`` or ``ds[index_array]`` is a
    :class:`Batch`.

    Attributes:
        root: the dataset folder.
        split: the split name.
        manifest: the parsed manifest.
        fov: window size ``W``.
    """

    def __init__(self, root: Path, split: str, manifest: dict[str, Any], shards: list[ShardArrays]):
        self.root = root
        self.split = split
        self.manifest = manifest
        self.fov = int(manifest["encoding"]["fov"])
        self._shards = shards
        counts = np.array([len(s) for s in shards], dtype=np.int64)
        self._offsets = np.concatenate(([0], np.cumsum(counts)))

    def __len__(self) -> int:
        return int(self._offsets[-1])

    def __repr__(self) -> str:
        return f"Dataset({str(self.root)!r}, split={self.split!r}, samples={len(self)})"

    def __reduce__(self) -> tuple[Any, ...]:
        # Pickle by path (e.g. into DataLoader worker processes): the receiver re-maps the
        # shards instead of copying them; checksums were verified when this one was opened.
        return (_reopen, (str(self.root), self.split))

    @property
    def shards(self) -> tuple[ShardArrays, ...]:
        """The memory-mapped shards, in order."""
        return tuple(self._shards)

    @property
    def families(self) -> list[str]:
        """Map family names; the ``family`` column of :attr:`maps` indexes this list."""
        return list(self.manifest["config"]["families"])

    def _column(self, name: str) -> np.ndarray:
        parts = [np.asarray(getattr(s, name)) for s in self._shards]
        return np.concatenate(parts) if parts else np.zeros(0, dtype=np.int64)

    @property
    def moves(self) -> np.ndarray:
        """``(N,)`` uint8 expert moves of all samples."""
        return self._column("moves")

    @property
    def mask_bits(self) -> np.ndarray:
        """``(N,)`` uint8 optimal-move masks of all samples."""
        return self._column("masks")

    @property
    def map_ids(self) -> np.ndarray:
        """``(N,)`` int64 map id of every sample."""
        return self._column("map_ids")

    @property
    def maps(self) -> np.ndarray:
        """``(M, 9)`` int64 map table of the split, columns :data:`MAP_COLUMNS`."""
        parts = [np.asarray(s.maps) for s in self._shards]
        if not parts:
            return np.zeros((0, len(MAP_COLUMNS)), dtype=np.int64)
        return np.concatenate(parts)

    def _locate(self, index: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n = len(self)
        if index.size and (index.min() < -n or index.max() >= n):
            raise IndexError(f"sample index out of range for a dataset of {n} samples")
        index = np.where(index < 0, index + n, index)
        shard = np.searchsorted(self._offsets, index, side="right") - 1
        return shard, index - self._offsets[shard]

    def batch(self, indices: np.ndarray | list[int] | slice) -> Batch:
        """Decode the samples at ``indices`` (global, any order, repeats allowed).

        Raises:
            IndexError: an index outside ``[-len, len)``.
        """
        if isinstance(indices, slice):
            idx = np.arange(len(self))[indices]
        else:
            idx = np.asarray(indices, dtype=np.int64).reshape(-1)
        shard, local = self._locate(idx)
        b, fov = idx.shape[0], self.fov
        obs = np.empty((b, 4, fov, fov), dtype=np.float32)
        moves = np.empty(b, dtype=np.int64)
        bits = np.empty(b, dtype=np.uint8)
        map_ids = np.empty(b, dtype=np.int64)
        steps = np.empty(b, dtype=np.int32)
        for s in np.unique(shard):
            where = np.flatnonzero(shard == s)
            rows = local[where]
            arrays = self._shards[int(s)]
            obs[where] = unpack_observations(arrays.bits[rows], arrays.history[rows], fov)
            moves[where] = arrays.moves[rows]
            bits[where] = arrays.masks[rows]
            map_ids[where] = arrays.map_ids[rows]
            steps[where] = arrays.steps[rows]
        from imipath.data.demonstrations import unpack_masks

        return Batch(
            obs=obs,
            moves=moves,
            masks=unpack_masks(bits),
            mask_bits=bits,
            map_ids=map_ids,
            steps=steps,
        )

    @overload
    def __getitem__(self, key: int) -> tuple[np.ndarray, int, np.ndarray]: ...

    @overload
    def __getitem__(self, key: slice | np.ndarray | list[int]) -> Batch: ...

    def __getitem__(
        self, key: int | slice | np.ndarray | list[int]
    ) -> tuple[np.ndarray, int, np.ndarray] | Batch:
        if isinstance(key, (int, np.integer)):
            one = self.batch([int(key)])
            return one.obs[0], int(one.moves[0]), one.masks[0]
        return self.batch(key)

    def iter_batches(
        self, batch_size: int, *, rng: np.random.Generator | None = None
    ) -> Iterator[Batch]:
        """Batches over the whole split; shuffled when ``rng`` is given, else in order."""
        order = np.arange(len(self)) if rng is None else rng.permutation(len(self))
        for i in range(0, len(order), batch_size):
            yield self.batch(order[i : i + batch_size])


def _reopen(root: str, split: str) -> Dataset:
    return open_dataset(root, split, verify=False)


def open_dataset(
    root: str | os.PathLike[str], split: str = "train", *, verify: bool = True
) -> Dataset:
    """Open one split of a dataset written by :func:`imipath.data.generate.generate_dataset`.

    Args:
        root: the dataset folder (holding ``manifest.json``).
        split: ``"train"``, ``"val"`` or ``"test"``.
        verify: recompute each shard's SHA-256 and compare it with the manifest (reads every
            byte once; pass False to skip it on trusted data).

    Raises:
        DatasetError: missing manifest or shards, a format or version this code does not read,
            a split the dataset does not have, a size or checksum mismatch.
    """
    folder = Path(root)
    manifest = read_json(folder / MANIFEST)
    check_manifest(manifest, str(folder / MANIFEST))
    splits = manifest.get("splits", {})
    if split not in splits:
        raise DatasetError(
            f"dataset {folder} has no split {split!r}; it has: {', '.join(splits) or 'none'}"
        )
    fov = int(manifest["encoding"]["fov"])
    shards = []
    for raw in splits[split]["shards"]:
        record = ShardRecord.from_dict(raw)
        path = folder / record.file
        arrays = read_shard(path, fov=fov)
        if len(arrays) != record.samples or arrays.maps.shape[0] != record.maps:
            raise DatasetError(
                f"{path} holds {len(arrays)} samples, the manifest says {record.samples}"
            )
        if verify and file_sha256(path) != record.sha256:
            raise DatasetError(
                f"{path} fails its checksum (corrupt or modified); delete it and rerun "
                "imipath generate with the same arguments to rebuild it"
            )
        shards.append(arrays)
    return Dataset(folder, split, manifest, shards)


__all__ = ["Batch", "Dataset", "open_dataset"]
