"""What a checkpoint says about its network, read and checked without torch.

A checkpoint (:mod:`imipath.model.stapnet.checkpoint`) is a ``.safetensors`` file whose
``__metadata__`` entries are ``"imipath_kind": "stapnet"`` and ``"imipath"``, a JSON object:
``format_version``, ``arch``, ``model_config``, ``encoding``, ``actions``, ``training``,
``metrics``, ``package_version``, ``torch_version`` and ``weights_sha256``. An exported ONNX file
(:mod:`imipath.model.stapnet.onnx`) carries the same entries. :func:`parse_meta` checks the object
against the running code; the checks need no torch, so the light install validates an ONNX file
exactly as training validates a checkpoint.
"""

from __future__ import annotations

import json
import struct
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from imipath.errors import CheckpointError, ConfigError
from imipath.grid.moves import MOVE_NAMES, MOVES_VERSION, NUM_MOVES
from imipath.model.registry import expect_meta
from imipath.model.stapnet.config import ARCH_NAMES, STAPNetConfig
from imipath.observe.encode import CHANNELS, OBS_VERSION, ObservationEncoder

KIND = "stapnet"
"""The network kind of a STAPNet file (:data:`imipath.model.registry.KIND_KEY`)."""

FORMAT_VERSION = 1
"""Version of the checkpoint layout described in the module docstring."""


@dataclass(frozen=True, kw_only=True)
class CheckpointMeta:
    """What a checkpoint says about its network.

    Pass ``encoding`` (and optionally ``training``, ``metrics``) to
    :func:`imipath.model.stapnet.checkpoint.save_model`; the other
    fields are filled from the model when saving and from the file when loading.

    Attributes:
        encoding: the observation spec the network was trained on (``encoding_spec()``).
        training: the resolved training configuration (free JSON object).
        metrics: training / validation results (free JSON object).
        arch: architecture name (:data:`imipath.model.stapnet.config.ARCH_NAMES`).
        config: the architecture configuration.
        actions: output order, move names then ``"STOP"`` if present.
        package_version: imipath version that wrote the file.
        weights_sha256: :func:`imipath.model.stapnet.checkpoint.weights_sha256` of the saved
        tensors.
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


def read_header(data: bytes, path: Path | str) -> tuple[dict[str, Any], dict[str, Any]]:
    """The safetensors header and the parsed ``"imipath"`` metadata of a checkpoint's bytes.

    Raises:
        CheckpointError: truncated or corrupt bytes, a header of the wrong JSON types, or a
            safetensors file without imipath metadata.
    """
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
    except (UnicodeDecodeError, ValueError, RecursionError):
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
    raw = expect_meta(metadata, KIND, path, "a STAPNet checkpoint")
    if raw is None:
        raise CheckpointError(f"{path}: a safetensors file, but not an imipath checkpoint")
    return header, decode_meta(raw, str(path))


def decode_meta(raw: object, where: str) -> dict[str, Any]:
    """The imipath metadata object from its JSON text (a checkpoint's or an ONNX export's).

    Raises:
        CheckpointError: not a JSON string, not JSON, not an object, or a container field of
            the wrong JSON type.
    """
    if not isinstance(raw, str):
        raise CheckpointError(f"{where}: corrupt imipath metadata (not a JSON string)")
    try:
        meta = json.loads(raw)
    except (ValueError, RecursionError):
        raise CheckpointError(f"{where}: corrupt imipath metadata (not JSON)") from None
    if not isinstance(meta, dict):
        raise CheckpointError(f"{where}: corrupt imipath metadata (not a JSON object)")
    for key, kind in _META_TYPES.items():
        if meta.get(key) is not None and not isinstance(meta[key], kind):
            raise CheckpointError(
                f"{where}: corrupt imipath metadata ({key!r} is {type(meta[key]).__name__}, "
                f"expected {kind.__name__})"
            )
    return meta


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


def _check_actions(meta: Mapping[str, Any], config: STAPNetConfig, path: str) -> tuple[str, ...]:
    want = action_names(config.num_actions)
    got = tuple(meta.get("actions", ()))
    if got != want:
        raise CheckpointError(
            f"{path}: checkpoint action order {list(got)} != this code's {list(want)}"
        )
    return want


def parse_meta(meta: Mapping[str, Any], where: str) -> CheckpointMeta:
    """The :class:`CheckpointMeta` of a metadata object, checked against this code.

    Args:
        meta: the parsed ``"imipath"`` metadata object.
        where: the file it came from, for the error messages.

    Raises:
        CheckpointError: a format version, architecture, config, encoding (channels, versions,
            ``fov``) or action order that this code does not read.
    """
    if meta.get("format_version") != FORMAT_VERSION:
        raise CheckpointError(
            f"{where}: checkpoint format {meta.get('format_version')!r}, this code reads "
            f"{FORMAT_VERSION}"
        )
    arch = meta.get("arch")
    if arch not in ARCH_NAMES:
        raise CheckpointError(
            f"{where}: unknown architecture {arch!r}; this code knows {', '.join(ARCH_NAMES)}"
        )
    try:
        config = STAPNetConfig.from_dict(meta.get("model_config") or {})
    except (ConfigError, TypeError) as exc:
        raise CheckpointError(f"{where}: invalid model config: {exc}") from None
    encoding = meta.get("encoding") or {}
    try:
        check_encoding(encoding, config)
    except CheckpointError as exc:
        raise CheckpointError(f"{where}: {exc}") from None
    return CheckpointMeta(
        encoding=encoding,
        training=meta.get("training") or {},
        metrics=meta.get("metrics") or {},
        arch=str(arch),
        config=config,
        actions=_check_actions(meta, config, where),
        package_version=str(meta.get("package_version", "")),
        weights_sha256=str(meta.get("weights_sha256", "")),
    )


def encoder_of(encoding: Mapping[str, Any]) -> ObservationEncoder:
    """The :class:`ObservationEncoder` of a checkpoint's encoding spec.

    Raises:
        CheckpointError: a spec without a valid ``fov``, ``gamma`` or ``projection``.
    """
    try:
        return ObservationEncoder(
            fov=int(encoding["fov"]),
            gamma=float(encoding["gamma"]),
            projection=str(encoding["projection"]),
        )
    except (KeyError, TypeError, ValueError, ConfigError) as exc:
        raise CheckpointError(
            f"checkpoint encoding spec {dict(encoding)!r} is invalid: {exc}"
        ) from None
