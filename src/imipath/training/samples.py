"""Training samples in memory: the stored (packed) form of one or more datasets, batched.

A dataset written by ``imipath generate`` (and the DAgger folders of :mod:`imipath.training.dagger`)
is read once through :func:`imipath.data.open_dataset` into :class:`SampleArrays`, still packed
(3 bits per binary cell, float16 history: about 290 bytes per 11x11 sample), and decoded batch by
batch. The validation samples are the dataset's ``val`` split (its own maps); a dataset without
one is split by map id (never by sample).
"""

from __future__ import annotations

import hashlib
import logging
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from imipath.data import open_dataset
from imipath.data.augment import augment_batch
from imipath.data.dataset import Dataset
from imipath.data.demonstrations import targets, unpack_masks
from imipath.data.shards import MoveArrays, unpack_observations
from imipath.errors import ConfigError, DatasetError

logger = logging.getLogger(__name__)

ENCODING_KEYS: tuple[str, ...] = (
    "channels",
    "obs_version",
    "moves_version",
    "fov",
    "gamma",
    "projection",
)
"""Fields of an encoding spec that must agree between datasets trained together."""


@dataclass(frozen=True, kw_only=True, eq=False)
class SampleArrays(MoveArrays):
    """Samples in stored form, in memory.

    Attributes:
        fov: window size ``W``.
        bits: ``(n, P)`` uint8 packed ``M_S, M_O, M_G``.
        history: ``(n, W, W)`` float16 ``M_T``.
        moves: ``(n,)`` uint8 expert moves.
        masks: ``(n,)`` uint8 optimal-move masks (bit ``j`` = move ``j``).
        map_ids: ``(n,)`` int64 map of each sample.
    """

    fov: int
    bits: np.ndarray
    history: np.ndarray
    masks: np.ndarray
    map_ids: np.ndarray

    def take(self, index: np.ndarray) -> SampleArrays:
        """The samples at ``index`` (a new in-memory copy)."""
        return SampleArrays(
            fov=self.fov,
            bits=self.bits[index],
            history=self.history[index],
            moves=self.moves[index],
            masks=self.masks[index],
            map_ids=self.map_ids[index],
        )

    def decode(
        self,
        index: np.ndarray,
        *,
        target: str,
        rng: np.random.Generator | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Observations and targets of the samples at ``index``.

        Args:
            index: ``(B,)`` sample indices.
            target: ``"soft"`` or ``"onehot"``.
            rng: when given, one random D4 element per sample is applied (augmentation).

        Returns:
            ``(obs (B, 4, W, W) float32, pi (B, 8) float32, moves (B,) int64,
            optimal (B, 8) bool)``.
        """
        obs = unpack_observations(self.bits[index], self.history[index], self.fov)
        moves = self.moves[index]
        masks = self.masks[index]
        if rng is not None:
            obs, moves, masks, _ = augment_batch(obs, moves, masks, rng=rng)
        return (
            obs,
            targets(moves, masks, target),
            moves.astype(np.int64),
            unpack_masks(masks),
        )


def concat(parts: Sequence[SampleArrays]) -> SampleArrays:
    """One :class:`SampleArrays` holding ``parts`` in order (all of the same ``fov``)."""
    if not parts:
        raise DatasetError("no samples to concatenate")
    fovs = {p.fov for p in parts}
    if len(fovs) != 1:
        raise DatasetError(f"datasets with different window sizes {sorted(fovs)} cannot be mixed")
    return SampleArrays(
        fov=parts[0].fov,
        bits=np.concatenate([p.bits for p in parts]),
        history=np.concatenate([p.history for p in parts]),
        moves=np.concatenate([p.moves for p in parts]),
        masks=np.concatenate([p.masks for p in parts]),
        map_ids=np.concatenate([p.map_ids for p in parts]),
    )


def from_dataset(ds: Dataset, *, limit: int = 0) -> SampleArrays:
    """Read a split into memory (the first ``limit`` samples when ``limit > 0``)."""
    parts = []
    left = len(ds) if limit <= 0 else min(limit, len(ds))
    for shard in ds.shards:
        if left <= 0:
            break
        k = min(left, len(shard))
        parts.append(
            SampleArrays(
                fov=ds.fov,
                bits=np.array(shard.bits[:k]),
                history=np.array(shard.history[:k]),
                moves=np.array(shard.moves[:k]),
                masks=np.array(shard.masks[:k]),
                map_ids=np.array(shard.map_ids[:k]),
            )
        )
        left -= k
    if not parts:
        raise DatasetError(f"{ds.root} has no {ds.split} samples")
    return concat(parts)


def held_out_maps(map_ids: np.ndarray, fraction: float, seed: int) -> np.ndarray:
    """``(n,)`` bool: samples whose map falls in the held-out ``fraction`` (a hash of the id)."""
    unique = np.unique(map_ids)
    salt = f"{seed}:".encode()
    scores = (
        np.array(
            [
                int.from_bytes(
                    hashlib.sha256(salt + int(m).to_bytes(8, "little")).digest()[:8], "little"
                )
                for m in unique
            ],
            dtype=np.float64,
        )
        / 2.0**64
    )
    held = set(unique[scores < fraction].tolist())
    if not held:  # keep at least one map aside
        held = {int(unique[np.argmin(scores)])}
    return np.isin(map_ids, np.array(sorted(held), dtype=np.int64))


def check_same_encoding(specs: Sequence[Mapping[str, Any]], names: Sequence[str]) -> None:
    """Datasets trained together must share every :data:`ENCODING_KEYS` field.

    Raises:
        ConfigError: naming the first field that differs.
    """
    for key in ENCODING_KEYS:
        values = [spec.get(key) for spec in specs]
        if any(v != values[0] for v in values):
            pairs = ", ".join(f"{n}: {v!r}" for n, v in zip(names, values, strict=True))
            raise ConfigError(f"datasets disagree on the encoding field {key!r} ({pairs})")


@dataclass(frozen=True, kw_only=True, eq=False)
class TrainingData:
    """The train and validation samples of a run.

    Attributes:
        train: training samples (demonstrations, then any extra folders such as DAgger rounds).
        val: validation samples (held-out maps).
        encoding: the shared encoding spec.
        manifest: the manifest of the primary dataset.
        sources: ``{folder: samples}`` of the training samples.
        val_maps: ``(M, 9)`` int64 map table of the validation maps
            (:data:`imipath.data.shards.MAP_COLUMNS`).
    """

    train: SampleArrays
    val: SampleArrays
    encoding: dict[str, Any]
    manifest: dict[str, Any]
    sources: dict[str, int]
    val_maps: np.ndarray


def load_training_data(
    data: str | os.PathLike[str],
    *,
    extra: Sequence[str | os.PathLike[str]] = (),
    val_fraction: float = 0.05,
    seed: int = 0,
    max_train_samples: int = 0,
) -> TrainingData:
    """Read the primary dataset (train + val) and extra training folders into memory.

    Args:
        data: the dataset folder of ``imipath generate``.
        extra: more folders with a ``train`` split (DAgger aggregates), appended to training.
        val_fraction: used only when ``data`` has no ``val`` split (held out by map).
        seed: salt of the map hash of that fallback split.
        max_train_samples: cap on the primary training samples (0: all).

    Raises:
        DatasetError: a missing or corrupt dataset.
        ConfigError: datasets with different encodings.
    """
    root = Path(data)
    train_ds = open_dataset(root, "train")
    manifest = train_ds.manifest
    train = from_dataset(train_ds, limit=max_train_samples)
    if "val" in manifest.get("splits", {}) and manifest["splits"]["val"].get("samples", 0) > 0:
        val_ds = open_dataset(root, "val")
        val = from_dataset(val_ds)
        val_maps = val_ds.maps
    else:
        held = held_out_maps(train.map_ids, val_fraction, seed)
        if held.all():
            raise DatasetError(f"{root}: too few maps to hold out a validation split")
        val, train = train.take(np.flatnonzero(held)), train.take(np.flatnonzero(~held))
        table = train_ds.maps
        val_maps = table[np.isin(table[:, 0], np.unique(val.map_ids))]
        logger.info("no val split in %s: %d samples of held-out maps", root, len(val))
    sources = {str(root): len(train)}
    parts = [train]
    specs, names = [manifest["encoding"]], [str(root)]
    for folder in extra:
        ds = open_dataset(folder, "train")
        specs.append(ds.manifest["encoding"])
        names.append(str(folder))
        if len(ds):
            parts.append(from_dataset(ds))
            sources[str(folder)] = len(ds)
    check_same_encoding(specs, names)
    return TrainingData(
        train=concat(parts),
        val=val,
        encoding=dict(manifest["encoding"]),
        manifest=manifest,
        sources=sources,
        val_maps=val_maps,
    )


__all__ = [
    "ENCODING_KEYS",
    "SampleArrays",
    "TrainingData",
    "check_same_encoding",
    "concat",
    "from_dataset",
    "held_out_maps",
    "load_training_data",
]
