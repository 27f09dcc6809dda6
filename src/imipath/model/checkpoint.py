"""Model checkpoints: one safetensors file, weights plus a JSON description.

A checkpoint is a standard ``.safetensors`` file (no pickle: loading never executes code). Its
``__metadata__`` holds one entry, ``"imipath"``, a JSON object with:

- ``format_version``: :data:`FORMAT_VERSION`;
- ``arch`` and ``model_config`` (:meth:`STAPNetConfig.to_dict`);
- ``encoding``: the observation spec (:func:`imipath.observe.encode.encoding_spec`: channels,
  ``obs_version``, ``moves_version``, ``fov``, ``gamma``, ``projection``);
- ``actions``: the output order (move names, then ``"STOP"`` when there are 9 actions);
- ``training`` and ``metrics``: free JSON objects (the resolved training config, results);
- ``package_version``, ``torch_version``;
- ``weights_sha256``: :func:`weights_sha256` of the tensors.

:func:`load_model` checks every one of these against the running code and raises
:class:`CheckpointError` saying what does not match. Files are written atomically.
"""

from __future__ import annotations

import hashlib
import json
import os
import struct
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import torch
from safetensors.torch import load as st_load
from safetensors.torch import save as st_save
from torch import nn

import imipath
from imipath.atomic import atomic_write
from imipath.errors import CheckpointError, ConfigError
from imipath.grid.moves import MOVE_NAMES, MOVES_VERSION, NUM_MOVES
from imipath.model.config import STAPNetConfig
from imipath.model.variants import ARCH_NAMES, build_model
from imipath.observe.encode import CHANNELS, OBS_VERSION

FORMAT_VERSION = 1
"""Version of the checkpoint layout described in the module docstring."""

METADATA_KEY = "imipath"


@dataclass(frozen=True, kw_only=True)
class CheckpointMeta:
    """What a checkpoint says about its network.

    Pass ``encoding`` (and optionally ``training``, ``metrics``) to :func:`save_model`; the other
    fields are filled from the model when saving and from the file when loading.

    Attributes:
        encoding: the observation spec the network was trained on (``encoding_spec()``).
        training: the resolved training configuration (free JSON object).
        metrics: training / validation results (free JSON object).
        arch: architecture name (:data:`imipath.model.variants.ARCH_NAMES`).
        config: the architecture configuration.
        actions: output order, move names then ``"STOP"`` if present.
        package_version: imipath version that wrote the file.
        weights_sha256: :func:`weights_sha256` of the saved tensors.
    """

    encoding: Mapping[str, Any]
    training: Mapping[str, Any] = field(default_factory=dict)
    metrics: Mapping[str, Any] = field(default_factory=dict)
    arch: str = ""
    config: STAPNetConfig | None = None
    actions: tuple[str, ...] = ()
    package_version: str = ""
    weights_sha256: str = ""


def action_names(num_actions: int) -> tuple[str, ...]:
    """The output order for ``num_actions`` (8 moves, or 8 moves + STOP)."""
    return MOVE_NAMES + (("STOP",) if num_actions == NUM_MOVES + 1 else ())


def weights_sha256(tensors: Mapping[str, torch.Tensor]) -> str:
    """SHA-256 over the tensors, sorted by name: name, dtype, shape and raw bytes of each."""
    digest = hashlib.sha256()
    for name in sorted(tensors):
        t = tensors[name].detach().cpu().contiguous()
        digest.update(f"{name}|{t.dtype}|{tuple(t.shape)}|".encode())
        digest.update(t.reshape(-1).view(torch.uint8).numpy().tobytes())
    return digest.hexdigest()


def check_encoding(encoding: Mapping[str, Any], config: STAPNetConfig) -> None:
    """Check an encoding spec against this code and against the network config.

    Raises:
        CheckpointError: wrong channel count or order, observation or move version, or ``fov``.
    """
    channels = encoding.get("channels", [])
    if not isinstance(channels, list | tuple):
        raise CheckpointError(f"checkpoint channels {channels!r} are not a list of names")
    channels = list(channels)
    if len(channels) != config.in_channels or channels != list(CHANNELS):
        raise CheckpointError(
            f"checkpoint channels {channels} do not match this code's observation channels "
            f"{list(CHANNELS)} (count and order must both match); retrain or convert the model"
        )
    if encoding.get("obs_version") != OBS_VERSION:
        raise CheckpointError(
            f"checkpoint observation version {encoding.get('obs_version')!r} != this code's "
            f"OBS_VERSION {OBS_VERSION}; the encoding changed, retrain the model"
        )
    if encoding.get("moves_version") != MOVES_VERSION:
        raise CheckpointError(
            f"checkpoint move order version {encoding.get('moves_version')!r} != this code's "
            f"MOVES_VERSION {MOVES_VERSION}; the move set changed, retrain the model"
        )
    if encoding.get("fov") != config.fov:
        raise CheckpointError(
            f"checkpoint encoding fov {encoding.get('fov')!r} != model config fov {config.fov}"
        )


def save_model(
    path: str | os.PathLike[str], model: nn.Module, meta: CheckpointMeta
) -> CheckpointMeta:
    """Write ``model`` and ``meta`` to one safetensors file, atomically.

    Args:
        path: destination (``.safetensors`` by convention); its folder is created.
        model: a network built by :func:`imipath.model.variants.build_model`.
        meta: at least ``encoding``; ``training`` and ``metrics`` are stored as given.

    Returns:
        ``meta`` completed with ``arch``, ``config``, ``actions``, versions and checksum.

    Raises:
        CheckpointError: an unknown network, an encoding that does not fit the network, or
            ``training`` / ``metrics`` that are not JSON-serialisable.
    """
    arch = getattr(model, "arch", None)
    config = getattr(model, "config", None)
    if arch not in ARCH_NAMES or not isinstance(config, STAPNetConfig):
        raise CheckpointError(
            f"save_model needs a network from build_model (arch in {', '.join(ARCH_NAMES)}), "
            f"got {type(model).__name__}"
        )
    check_encoding(meta.encoding, config)
    tensors = {k: v.detach().cpu().contiguous() for k, v in model.state_dict().items()}
    full = replace(
        meta,
        arch=str(arch),
        config=config,
        actions=action_names(config.num_actions),
        package_version=imipath.__version__,
        weights_sha256=weights_sha256(tensors),
    )
    header = {
        "format_version": FORMAT_VERSION,
        "arch": full.arch,
        "model_config": config.to_dict(),
        "encoding": dict(full.encoding),
        "actions": list(full.actions),
        "training": dict(full.training),
        "metrics": dict(full.metrics),
        "package_version": full.package_version,
        "torch_version": torch.__version__,
        "weights_sha256": full.weights_sha256,
    }
    try:
        text = json.dumps(header, sort_keys=True, allow_nan=True)
    except (TypeError, ValueError) as exc:
        raise CheckpointError(f"checkpoint metadata must be JSON-serialisable: {exc}") from None
    data = st_save(tensors, metadata={METADATA_KEY: text})
    with atomic_write(path, "wb") as fh:
        fh.write(data)
    return full


def _read_header(data: bytes, path: Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """The safetensors header and the imipath metadata of ``data``."""
    if len(data) < 8:
        raise CheckpointError(f"{path}: truncated checkpoint ({len(data)} bytes, no header)")
    (size,) = struct.unpack("<Q", data[:8])
    if 8 + size > len(data):
        raise CheckpointError(
            f"{path}: truncated, or not a safetensors checkpoint (header of {size} bytes, "
            f"file {len(data)})"
        )
    try:
        header = json.loads(data[8 : 8 + size])
    except (UnicodeDecodeError, ValueError):
        raise CheckpointError(f"{path}: corrupt checkpoint header (not JSON)") from None
    if not isinstance(header, dict):
        raise CheckpointError(f"{path}: corrupt checkpoint header (not a JSON object)")
    body = len(data) - 8 - size
    for name, entry in header.items():
        if name == "__metadata__":
            continue
        offsets = entry.get("data_offsets") if isinstance(entry, dict) else None
        if not _valid_offsets(offsets, body):
            raise CheckpointError(
                f"{path}: truncated or corrupt checkpoint (tensor {name!r} has data offsets "
                f"{offsets!r}, the data section holds {body} bytes)"
            )
    metadata = header.get("__metadata__") or {}
    if not isinstance(metadata, dict):
        raise CheckpointError(f"{path}: corrupt checkpoint header (__metadata__ is not an object)")
    raw = metadata.get(METADATA_KEY)
    if raw is None:
        raise CheckpointError(f"{path}: a safetensors file, but not an imipath checkpoint")
    if not isinstance(raw, str):
        raise CheckpointError(f"{path}: corrupt imipath metadata (not a JSON string)")
    try:
        meta = json.loads(raw)
    except ValueError:
        raise CheckpointError(f"{path}: corrupt imipath metadata (not JSON)") from None
    if not isinstance(meta, dict):
        raise CheckpointError(f"{path}: corrupt imipath metadata (not a JSON object)")
    for key, kind in _META_TYPES.items():
        if meta.get(key) is not None and not isinstance(meta[key], kind):
            raise CheckpointError(
                f"{path}: corrupt imipath metadata ({key!r} is {type(meta[key]).__name__}, "
                f"expected {kind.__name__})"
            )
    return header, meta


_META_TYPES: dict[str, type] = {
    "encoding": dict,
    "training": dict,
    "metrics": dict,
    "model_config": dict,
    "actions": list,
}
"""JSON types of the metadata fields that are read as containers."""


def _valid_offsets(offsets: object, body: int) -> bool:
    """True for ``[begin, end]`` integers with ``0 <= begin <= end <= body``."""
    if not isinstance(offsets, list) or len(offsets) != 2:
        return False
    begin, end = offsets
    ints = all(isinstance(v, int) and not isinstance(v, bool) for v in offsets)
    return ints and 0 <= begin <= end <= body


def _check_actions(meta: Mapping[str, Any], config: STAPNetConfig, path: Path) -> tuple[str, ...]:
    want = action_names(config.num_actions)
    got = tuple(meta.get("actions", ()))
    if got != want:
        raise CheckpointError(
            f"{path}: checkpoint action order {list(got)} != this code's {list(want)}"
        )
    return want


def load_model(path: str | os.PathLike[str]) -> tuple[nn.Module, CheckpointMeta]:
    """Read a checkpoint written by :func:`save_model`.

    Returns:
        ``(model, meta)``: the network in eval mode, and its :class:`CheckpointMeta`.

    Raises:
        CheckpointError: a missing, truncated or corrupt file; a checksum mismatch; channels,
            observation version, move set or ``fov`` that do not match this code; an unknown
            architecture or config; a missing, extra or wrongly shaped tensor.
    """
    p = Path(path)
    if not p.is_file():
        raise CheckpointError(f"checkpoint not found: {p}")
    data = p.read_bytes()
    _, meta = _read_header(data, p)
    if meta.get("format_version") != FORMAT_VERSION:
        raise CheckpointError(
            f"{p}: checkpoint format {meta.get('format_version')!r}, this code reads "
            f"{FORMAT_VERSION}"
        )
    arch = meta.get("arch")
    if arch not in ARCH_NAMES:
        raise CheckpointError(
            f"{p}: unknown architecture {arch!r}; this code knows {', '.join(ARCH_NAMES)}"
        )
    try:
        config = STAPNetConfig.from_dict(meta.get("model_config") or {})
    except (ConfigError, TypeError) as exc:
        raise CheckpointError(f"{p}: invalid model config: {exc}") from None
    encoding = meta.get("encoding") or {}
    try:
        check_encoding(encoding, config)
    except CheckpointError as exc:
        raise CheckpointError(f"{p}: {exc}") from None
    actions = _check_actions(meta, config, p)
    try:
        tensors = st_load(data)
    except Exception as exc:  # safetensors raises its own error type on bad bytes
        raise CheckpointError(f"{p}: corrupt tensor data ({exc})") from None
    digest = weights_sha256(tensors)
    if digest != meta.get("weights_sha256"):
        raise CheckpointError(
            f"{p}: weight checksum mismatch (file says {meta.get('weights_sha256')!r}, "
            f"tensors hash to {digest!r}); the file is corrupt"
        )
    model = build_model(str(arch), config)
    _load_state(model, tensors, p)
    return model.eval(), CheckpointMeta(
        encoding=encoding,
        training=meta.get("training") or {},
        metrics=meta.get("metrics") or {},
        arch=str(arch),
        config=config,
        actions=actions,
        package_version=str(meta.get("package_version", "")),
        weights_sha256=digest,
    )


def _load_state(model: nn.Module, tensors: Mapping[str, torch.Tensor], path: Path) -> None:
    expected = model.state_dict()
    missing = sorted(set(expected) - set(tensors))
    extra = sorted(set(tensors) - set(expected))
    if missing or extra:
        raise CheckpointError(
            f"{path}: tensors do not match the architecture (missing {missing}, extra {extra})"
        )
    for name, want in expected.items():
        got = tensors[name]
        if tuple(got.shape) != tuple(want.shape) or got.dtype != want.dtype:
            raise CheckpointError(
                f"{path}: tensor {name!r} has shape {tuple(got.shape)} {got.dtype}, the "
                f"architecture needs {tuple(want.shape)} {want.dtype}"
            )
    model.load_state_dict(dict(tensors), strict=True)
