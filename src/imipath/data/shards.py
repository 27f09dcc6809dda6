"""The demonstration storage format: memory-mappable shards and the manifest that lists them.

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

The reader is :mod:`imipath.data.dataset`; generic file I/O (atomic writes, JSON, SHA-256) is
:mod:`imipath.files`.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from imipath import __version__, files
from imipath.errors import DatasetError
from imipath.files import atomic_write, write_json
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
class MoveArrays:
    """Arrays with one row per sample; the expert moves ``(N,)`` give the count ``len()``."""

    moves: np.ndarray

    def __len__(self) -> int:
        return int(self.moves.shape[0])


@dataclass(frozen=True, kw_only=True, eq=False)
class ShardArrays(MoveArrays):
    """The arrays of one shard, in stored form (see the module docstring for shapes)."""

    bits: np.ndarray
    history: np.ndarray
    masks: np.ndarray
    steps: np.ndarray
    map_ids: np.ndarray
    maps: np.ndarray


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


def read_json(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read a JSON object of a dataset (manifest, shard record).

    Raises:
        DatasetError: missing file, invalid JSON, or not a JSON object.
    """
    return files.read_json(path, error=DatasetError)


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


__all__ = [
    "DATASET_KIND",
    "MANIFEST",
    "MANIFEST_FORMAT",
    "MAP_COLUMNS",
    "SHARD_FORMAT",
    "ShardArrays",
    "ShardRecord",
    "check_manifest",
    "manifest_header",
    "pack_observations",
    "read_json",
    "read_shard",
    "record_name",
    "shard_layout",
    "shard_name",
    "store_shard",
    "unpack_observations",
    "write_shard",
]
