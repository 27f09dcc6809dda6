"""Demonstration datasets on disk: memory-mappable shards, a manifest, and the reader.

A dataset is a folder::

    DIR/manifest.json          what the dataset is (config, seeds, versions, shards, checksums)
    DIR/train-00000.shard      samples of the train split, shard 0
    DIR/train-00000.json       the shard's record (written after the shard; used to resume)
    DIR/val-00000.shard ...

Shard file layout (:data:`SHARD_FORMAT` = 1), little-endian, every section starting at a multiple
of 64 bytes; ``n`` samples, ``m`` maps, window ``W``, ``P = ceil(3 W W / 8)``:

=========  ==================  ==========================================================
section    dtype, shape        content
=========  ==================  ==========================================================
header     64 bytes            magic ``IMIPSHRD``, u32 format, u32 W, u64 n, u64 m, zeros
bits       uint8 ``(n, P)``    ``M_S, M_O, M_G`` (C order) as bits, ``np.packbits`` (MSB first)
history    float16 ``(n,W,W)`` ``M_T``
moves      uint8 ``(n,)``      expert move index (``N=0 .. NW=7``)
masks      uint8 ``(n,)``      optimal-move mask, bit ``j`` (value ``1 << j``) = move ``j``
steps      int32 ``(n,)``      position ``k`` of the sample along its trajectory
map_ids    int64 ``(n,)``      the map (demonstration) the sample comes from
maps       int64 ``(m, 9)``    one row per map, columns :data:`MAP_COLUMNS`
=========  ==================  ==========================================================

:func:`open_dataset` checks the manifest against this code (format, observation and move
versions, channels), that every shard exists with the recorded size and header, and (by default)
each shard's SHA-256; any failure raises :class:`~imipath.errors.DatasetError`. Samples are read
through ``np.memmap`` and decoded on access to float32 observations.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterator
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any, overload

import numpy as np

from imipath import __version__
from imipath.atomic import atomic_write
from imipath.errors import DatasetError
from imipath.grid.moves import MOVE_NAMES, MOVES_VERSION
from imipath.observe.encode import CH_GOAL, CH_HISTORY, CH_OBSTACLE, CH_START, CHANNELS, OBS_VERSION

SHARD_FORMAT = 1
"""Version of the shard file layout."""

MANIFEST_FORMAT = 1
"""Version of ``manifest.json``."""

DATASET_KIND = "imipath-demonstrations"
"""The ``kind`` field of every manifest."""

MANIFEST = "manifest.json"
"""File name of the manifest inside a dataset folder."""

MAGIC = b"IMIPSHRD"
HEADER_BYTES = 64
ALIGN = 64

MAP_COLUMNS: tuple[str, ...] = (
    "map_id",
    "family",
    "height",
    "width",
    "start_row",
    "start_col",
    "goal_row",
    "goal_col",
    "samples",
)
"""Columns of a shard's map table; ``family`` indexes the manifest's ``families`` list."""

_BINARY = (CH_START, CH_OBSTACLE, CH_GOAL)  # stored as bits, in this order


def shard_name(split: str, index: int) -> str:
    """File name of shard ``index`` of ``split``, e.g. ``train-00003.shard``."""
    return f"{split}-{index:05d}.shard"


def record_name(split: str, index: int) -> str:
    """File name of the record of shard ``index`` of ``split``, e.g. ``train-00003.json``."""
    return f"{split}-{index:05d}.json"


def manifest_header() -> dict[str, Any]:
    """The manifest fields every dataset shares: kind, formats, package and move versions.

    A dataset writer adds its own ``config``, ``encoding``, ``seed_rule`` and ``splits``.
    """
    return {
        "kind": DATASET_KIND,
        "format": MANIFEST_FORMAT,
        "shard_format": SHARD_FORMAT,
        "package_version": __version__,
        "moves_version": MOVES_VERSION,
        "moves": list(MOVE_NAMES),
        "mask_bits": "bit j (value 1 << j) set = move j keeps an optimal path",
        "map_columns": list(MAP_COLUMNS),
    }


def _packed_width(fov: int) -> int:
    return (len(_BINARY) * fov * fov + 7) // 8


def shard_layout(
    n: int, n_maps: int, fov: int
) -> tuple[dict[str, tuple[int, str, tuple[int, ...]]], int]:
    """Byte layout of a shard.

    Returns:
        ``({section: (offset, dtype, shape)}, file size in bytes)``.
    """
    sections: list[tuple[str, str, tuple[int, ...]]] = [
        ("bits", "u1", (n, _packed_width(fov))),
        ("history", "<f2", (n, fov, fov)),
        ("moves", "u1", (n,)),
        ("masks", "u1", (n,)),
        ("steps", "<i4", (n,)),
        ("map_ids", "<i8", (n,)),
        ("maps", "<i8", (n_maps, len(MAP_COLUMNS))),
    ]
    layout: dict[str, tuple[int, str, tuple[int, ...]]] = {}
    offset = HEADER_BYTES
    for name, dtype, shape in sections:
        layout[name] = (offset, dtype, shape)
        size = int(np.dtype(dtype).itemsize * int(np.prod(shape)))
        offset += -(-size // ALIGN) * ALIGN
    return layout, offset


def pack_observations(obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split observations into stored form.

    Args:
        obs: ``(n, 4, W, W)`` float32, channels :data:`~imipath.observe.encode.CHANNELS`;
            ``M_S``, ``M_O``, ``M_G`` must be 0/1.

    Returns:
        ``(bits (n, P) uint8, history (n, W, W) float16)``.

    Raises:
        DatasetError: a binary channel holds a value other than 0 or 1.
    """
    binary = obs[:, list(_BINARY)]
    if not np.isin(binary, (0.0, 1.0)).all():
        raise DatasetError("observation channels M_S, M_O, M_G must hold only 0 and 1")
    bits = np.packbits(binary.astype(bool).reshape(obs.shape[0], -1), axis=1)
    return bits, obs[:, CH_HISTORY].astype(np.float16)


def unpack_observations(
    bits: np.ndarray, history: np.ndarray, fov: int, *, out: np.ndarray | None = None
) -> np.ndarray:
    """Stored form back to ``(n, 4, W, W)`` float32 observations (see :func:`pack_observations`)."""
    n = bits.shape[0]
    obs = np.empty((n, 4, fov, fov), dtype=np.float32) if out is None else out
    flat = np.unpackbits(np.asarray(bits), axis=1, count=len(_BINARY) * fov * fov)
    obs[:, list(_BINARY)] = flat.reshape(n, len(_BINARY), fov, fov)
    obs[:, CH_HISTORY] = history
    return obs


@dataclass(frozen=True, kw_only=True)
class ShardRecord:
    """What the manifest records about one shard.

    Attributes:
        file: file name inside the dataset folder.
        split: ``"train"``, ``"val"`` or ``"test"``.
        index: shard index within its split.
        samples: number of samples.
        maps: number of maps (demonstrations).
        bytes: file size.
        sha256: hex digest of the whole file.
        fingerprint: the generation fingerprint the shard was made under (see
            :func:`imipath.data.generate.fingerprint`).
    """

    file: str
    split: str
    index: int
    samples: int
    maps: int
    bytes: int
    sha256: str
    fingerprint: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ShardRecord:
        """Inverse of :meth:`to_dict`.

        Raises:
            DatasetError: missing or extra fields, a field of the wrong type, or a ``file`` that
                is not a plain name inside the dataset folder.
        """
        try:
            record = cls(**data)
        except TypeError as exc:
            raise DatasetError(f"malformed shard record {data!r}: {exc}") from None
        for f in fields(cls):
            kind = int if f.type == "int" else str
            value = getattr(record, f.name)
            if not isinstance(value, kind) or isinstance(value, bool):
                raise DatasetError(
                    f"malformed shard record {data!r}: {f.name} must be {kind.__name__}"
                )
        if record.file in ("", ".", "..") or Path(record.file).name != record.file:
            raise DatasetError(f"malformed shard record: file {record.file!r} is not a plain name")
        return record


@dataclass(frozen=True, kw_only=True, eq=False)
class ShardArrays:
    """The arrays of one shard, in stored form (see the module docstring for shapes)."""

    bits: np.ndarray
    history: np.ndarray
    moves: np.ndarray
    masks: np.ndarray
    steps: np.ndarray
    map_ids: np.ndarray
    maps: np.ndarray

    def __len__(self) -> int:
        return int(self.moves.shape[0])


def _header(fov: int, n: int, n_maps: int) -> bytes:
    head = MAGIC + np.array([SHARD_FORMAT, fov], "<u4").tobytes()
    head += np.array([n, n_maps], "<u8").tobytes()
    return head + bytes(HEADER_BYTES - len(head))


def write_shard(
    path: str | os.PathLike[str],
    arrays: ShardArrays,
    *,
    fov: int,
    split: str,
    index: int,
    fingerprint: str,
) -> ShardRecord:
    """Write one shard atomically and return its record (not yet written anywhere).

    Raises:
        DatasetError: arrays whose shapes disagree with each other or with ``fov``.
    """
    n, n_maps = len(arrays), int(arrays.maps.shape[0])
    layout, total = shard_layout(n, n_maps, fov)
    digest = hashlib.sha256()
    dest = Path(path)
    with atomic_write(dest, "wb") as fh:
        written = 0

        def put(data: bytes) -> None:
            nonlocal written
            fh.write(data)
            digest.update(data)
            written += len(data)

        put(_header(fov, n, n_maps))
        for name, (offset, dtype, shape) in layout.items():
            arr = np.ascontiguousarray(getattr(arrays, name), dtype=dtype)
            if arr.shape != shape:
                raise DatasetError(f"shard section {name} has shape {arr.shape}, expected {shape}")
            put(bytes(offset - written))
            put(arr.tobytes())
        put(bytes(total - written))
    return ShardRecord(
        file=dest.name,
        split=split,
        index=index,
        samples=n,
        maps=n_maps,
        bytes=total,
        sha256=digest.hexdigest(),
        fingerprint=fingerprint,
    )


def store_shard(
    folder: str | os.PathLike[str],
    arrays: ShardArrays,
    *,
    fov: int,
    split: str,
    index: int,
    fingerprint: str,
    stats: dict[str, Any],
) -> dict[str, Any]:
    """Write shard ``index`` of ``split`` into ``folder``, then its record beside it.

    The record file (:func:`record_name`) is written after the shard, so its presence says the
    shard is complete.

    Returns:
        The record file's content: ``{"record": ShardRecord.to_dict(), "stats": stats}``.

    Raises:
        DatasetError: arrays whose shapes disagree with each other or with ``fov``.
    """
    root = Path(folder)
    record = write_shard(
        root / shard_name(split, index),
        arrays,
        fov=fov,
        split=split,
        index=index,
        fingerprint=fingerprint,
    )
    info = {"record": record.to_dict(), "stats": stats}
    write_json(root / record_name(split, index), info)
    return info


def file_sha256(path: str | os.PathLike[str]) -> str:
    """Hex SHA-256 of a file, read in 4 MiB blocks."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 22), b""):
            digest.update(block)
    return digest.hexdigest()


def read_shard(path: str | os.PathLike[str], *, fov: int | None = None) -> ShardArrays:
    """Memory-map a shard (read-only) after checking its header and size.

    Args:
        path: the shard file.
        fov: expected window size (None: take the header's).

    Raises:
        DatasetError: missing file, bad magic or format, wrong window size, truncated file.
    """
    p = Path(path)
    if not p.is_file():
        raise DatasetError(f"shard {p} is missing; regenerate the dataset (imipath generate)")
    with open(p, "rb") as fh:
        head = fh.read(HEADER_BYTES)
    if len(head) < HEADER_BYTES or head[:8] != MAGIC:
        raise DatasetError(f"{p} is not an imipath shard (bad header)")
    version, w = (int(v) for v in np.frombuffer(head, "<u4", 2, 8))
    n, n_maps = (int(v) for v in np.frombuffer(head, "<u8", 2, 16))
    if version != SHARD_FORMAT:
        raise DatasetError(f"{p} has shard format {version}; this code reads {SHARD_FORMAT}")
    if fov is not None and w != fov:
        raise DatasetError(f"{p} holds {w}x{w} windows, the manifest says {fov}x{fov}")
    layout, total = shard_layout(n, n_maps, w)
    size = p.stat().st_size
    if size != total:
        raise DatasetError(f"{p} has {size} bytes, expected {total} (truncated or corrupt)")
    mapped = {}
    for name, (offset, dtype, shape) in layout.items():
        if int(np.prod(shape)) == 0:
            mapped[name] = np.zeros(shape, dtype=dtype)
        else:
            mapped[name] = np.memmap(p, dtype=dtype, mode="r", offset=offset, shape=shape)
    return ShardArrays(**mapped)


def write_json(path: str | os.PathLike[str], data: dict[str, Any]) -> None:
    """Write ``data`` as indented, key-sorted JSON, atomically."""
    with atomic_write(path, "w", encoding="utf-8") as fh:
        json.dump(data, fh, indent=1, sort_keys=True)
        fh.write("\n")


def read_json(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read a JSON object.

    Raises:
        DatasetError: missing file or not a JSON object.
    """
    p = Path(path)
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DatasetError(f"{p} is missing") from None
    except (OSError, json.JSONDecodeError) as exc:
        raise DatasetError(f"{p} is not valid JSON: {exc}") from None
    if not isinstance(data, dict):
        raise DatasetError(f"{p} does not hold a JSON object")
    return data


def check_manifest(manifest: dict[str, Any], source: str = "manifest") -> None:
    """Check that a manifest describes a dataset this code can read.

    Raises:
        DatasetError: wrong kind or format, or observation/move versions or channels that differ
            from this code's.
    """
    if manifest.get("kind") != DATASET_KIND:
        raise DatasetError(f"{source} is not an imipath demonstration dataset")
    if manifest.get("format") != MANIFEST_FORMAT or manifest.get("shard_format") != SHARD_FORMAT:
        raise DatasetError(
            f"{source} has format {manifest.get('format')}/{manifest.get('shard_format')}; "
            f"this code reads {MANIFEST_FORMAT}/{SHARD_FORMAT}: regenerate the dataset"
        )
    enc = manifest.get("encoding", {})
    if not isinstance(enc, dict) or not isinstance(manifest.get("splits", {}), dict):
        raise DatasetError(f"{source} is malformed (encoding and splits must be JSON objects)")
    fov = enc.get("fov")
    if isinstance(fov, bool) or not isinstance(fov, int) or fov < 3 or fov % 2 == 0:
        raise DatasetError(f"{source} is malformed (encoding.fov {fov!r} is not an odd int >= 3)")
    for name, info in manifest.get("splits", {}).items():
        if not isinstance(info, dict) or not isinstance(info.get("shards"), list):
            raise DatasetError(f"{source} is malformed (split {name!r} has no list of shards)")
    want = {"obs_version": OBS_VERSION, "moves_version": MOVES_VERSION, "channels": list(CHANNELS)}
    for key, value in want.items():
        if enc.get(key) != value:
            raise DatasetError(
                f"{source} was encoded with {key} = {enc.get(key)!r}, this code uses {value!r}: "
                "regenerate the dataset"
            )


@dataclass(frozen=True, kw_only=True, eq=False)
class Batch:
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
    moves: np.ndarray
    masks: np.ndarray
    mask_bits: np.ndarray
    map_ids: np.ndarray
    steps: np.ndarray

    def __len__(self) -> int:
        return int(self.moves.shape[0])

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


__all__ = [
    "DATASET_KIND",
    "MANIFEST",
    "MANIFEST_FORMAT",
    "MAP_COLUMNS",
    "SHARD_FORMAT",
    "Batch",
    "Dataset",
    "ShardArrays",
    "ShardRecord",
    "check_manifest",
    "file_sha256",
    "manifest_header",
    "open_dataset",
    "pack_observations",
    "read_json",
    "read_shard",
    "record_name",
    "shard_layout",
    "shard_name",
    "store_shard",
    "unpack_observations",
    "write_json",
    "write_shard",
]
