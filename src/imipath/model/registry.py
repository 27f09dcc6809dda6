"""The model seam: one table of network kinds, each model file's kind read from its own metadata,
one lookup of a name or a path (no torch).

Every model file, a ``.safetensors`` checkpoint or an ``.onnx`` export, records its network kind
in the metadata entry :data:`KIND_KEY` and the network's description, a JSON object, in
:data:`META_KEY` (:func:`read_meta` also reads the files written before :data:`KIND_KEY`, by their
older keys). :data:`NETWORKS` maps a kind to its :class:`Network`: the loader of each prior kind
it gives (:data:`imipath.prior.registry.KINDS`) and its folder among the shipped models,
``imipath/model/pretrained/FOLDER/NAME.{onnx,safetensors,json}``. :func:`load_prior`, the
``network`` loader of :data:`imipath.prior.LOADERS`, turns a planner's ``model`` into a prior:

1. a bare name is looked up in the folders of the networks that give the kind, ONNX first;
2. the file's metadata names its kind; :data:`NETWORKS` names the loader.

Reading a kind parses the file's header (safetensors JSON, ONNX protobuf): nothing executes.
"""

from __future__ import annotations

import importlib
import json
import os
import struct
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from imipath.errors import CheckpointError, ConfigError
from imipath.extras import require_extra
from imipath.prior.registry import KINDS

KIND_KEY = "imipath_kind"
"""Metadata entry of every model file: its network kind, a key of :data:`NETWORKS`."""

META_KEY = "imipath"
"""Metadata entry of every model file: the network's description, a JSON object."""

SUFFIXES = (".onnx", ".safetensors")
"""Model files, in the order a shipped name is looked up (the export needs no torch)."""

PRETRAINED_PACKAGE = "imipath.model"
PRETRAINED_FOLDER = "pretrained"
"""Where shipped models live: ``imipath/model/pretrained/``."""

Loader = Callable[[Path], Any]


@dataclass(frozen=True)
class Network:
    """One network kind, as model files record it.

    Attributes:
        kind: the :data:`KIND_KEY` of its files (``"fieldnet"``).
        priors: prior kind -> its two loaders, ``(of an .onnx export, of a .safetensors
            checkpoint)``, each ``loader(path) -> prior`` or the ``"module:attribute"`` that
            names it (imported on first use; the checkpoint's needs ``imipath[train]``, and
            ``None`` means the network loads from its ONNX exports only).
        folder: its folder under :func:`pretrained_folder` (``""``: the folder itself).
        lists: the prior kinds a shipped file is listed under in the help, from its metadata
            object (``None``: every kind of ``priors``).
    """

    kind: str
    priors: Mapping[str, tuple[str | Loader, str | Loader | None]]
    folder: str = ""
    lists: Callable[[Mapping[str, Any]], Iterable[str]] | None = None


NETWORKS: dict[str, Network] = {}
"""Network kind -> :class:`Network`; :func:`register_network` adds one."""


def register_network(network: Network) -> Network:
    """Add ``network`` to :data:`NETWORKS`; returns it.

    Raises:
        ConfigError: another network of that kind, or a prior kind that no planner reads.
    """
    unknown = sorted(set(network.priors) - set(KINDS))
    if unknown:
        raise ConfigError(
            f"network {network.kind!r} gives prior kinds {unknown}; planners read "
            f"{', '.join(KINDS)}"
        )
    if NETWORKS.get(network.kind, network) != network:
        raise ConfigError(f"a network of kind {network.kind!r} is registered already")
    NETWORKS[network.kind] = network
    return network


def pretrained_folder() -> Path:
    """The folder of the shipped models."""
    with resources.as_file(resources.files(PRETRAINED_PACKAGE) / PRETRAINED_FOLDER) as folder:
        return Path(folder)


def pretrained_names() -> list[str]:
    """Names of the STAPNet checkpoints shipped in :func:`pretrained_folder` (``"default"``)."""
    return sorted(p.stem for p in pretrained_folder().glob("*.safetensors"))


def _folders(kind: str) -> list[Path]:
    """The shipped folders of the networks that give prior kind ``kind``."""
    return [pretrained_folder() / n.folder for n in NETWORKS.values() if kind in n.priors]


def shipped_models(kind: str) -> list[str]:
    """The shipped models listed for prior kind ``kind`` (a key of :data:`KINDS`), sorted."""
    names = set()
    for network in NETWORKS.values():
        if kind not in network.priors:
            continue
        for path in (pretrained_folder() / network.folder).glob("*.onnx"):
            lists = network.lists
            if lists is None or kind in lists(json.loads(_meta_text(path))):
                names.add(path.stem)
    return sorted(names)


def _meta_text(path: Path) -> str:
    found = read_meta(model_metadata(path), path)
    return "{}" if found is None else found[1]


def unknown_model(name: str, kind: str) -> CheckpointError:
    """The error for ``name``, which is no shipped model of ``kind`` nor a file: the models that
    fit the planner, and which planners take ``name`` when it is a model of another kind."""
    spec = KINDS[kind]
    fit = ", ".join(shipped_models(kind)) or "none shipped"
    message = (
        f"no shipped {spec.label} named {name!r} and no file of that name; {spec.planners} take "
        f"{fit}, {spec.builtin}, or a model file (.onnx, .safetensors)"
    )
    other = [k for k in KINDS if k != kind and name in shipped_models(k)]
    if other:
        owner = KINDS[other[0]]
        message += f"; {name!r} is the {owner.label} of {owner.planners}"
    return CheckpointError(message)


def is_shipped_name(text: str) -> bool:
    """Whether ``text`` may name a shipped model: no path separator, no model-file suffix."""
    return os.sep not in text and "/" not in text and not text.endswith(SUFFIXES)


def find_model(
    name_or_path: str | os.PathLike[str], kind: str = "move", suffixes: tuple[str, ...] = SUFFIXES
) -> Path:
    """The model file behind a shipped name or a path: the one lookup of a ``model`` option.

    Args:
        name_or_path: a shipped name (``"default"``) or a model file.
        kind: the prior kind the caller needs (a key of :data:`KINDS`): a name is looked up in
            the folders of the networks that give it, and the error lists its models.
        suffixes: the files a name may be, in the order they are tried.

    Raises:
        CheckpointError: neither a shipped name nor an existing file.
    """
    text = os.fspath(name_or_path)
    if is_shipped_name(text):
        for folder in _folders(kind):
            for suffix in suffixes:
                if (folder / f"{text}{suffix}").is_file():
                    return folder / f"{text}{suffix}"
        if not Path(text).is_file():
            raise unknown_model(text, kind)
    path = Path(text)
    if not path.is_file():
        raise CheckpointError(f"model file not found: {path}")
    return path


def load_prior(name_or_path: str | os.PathLike[str], kind: str = "move") -> Any:
    """The prior of ``kind`` behind a shipped name or a model file (the ``network`` loader of
    :data:`imipath.prior.LOADERS`), by the network kind the file records.

    Raises:
        CheckpointError: no such name or file; a file of no known network kind, or of a network
            that gives no ``kind`` prior; a corrupt, stale or mismatched file.
        MissingExtraError: a ``.safetensors`` checkpoint without torch installed.
    """
    path = find_model(name_or_path, kind)
    if path.suffix != ".onnx":
        require_extra("train")  # a checkpoint loads through torch, whatever its kind
    network_kind = kind_of(path)
    network = NETWORKS.get(network_kind)
    if network is None:
        raise CheckpointError(
            f"{path}: a model of unknown kind {network_kind!r}; this code knows "
            f"{', '.join(NETWORKS)} (register another with imipath.model.register_network)"
        )
    loaders = network.priors.get(kind)
    if loaders is None:
        raise CheckpointError(
            f"{path}: a {network_kind} network, not a {KINDS[kind].label}; "
            f"{KINDS[kind].planners} take {', '.join(shipped_models(kind)) or 'none shipped'} "
            "or a model file of that kind"
        )
    loader = loaders[0] if path.suffix == ".onnx" else loaders[1]
    if loader is None:
        raise CheckpointError(f"{path}: a {network_kind} network loads from .onnx exports only")
    return (entry(loader) if isinstance(loader, str) else loader)(path)


def entry(text: str) -> Any:
    """The object a ``"module:attribute.attribute"`` entry names, its module imported."""
    module, _, attrs = text.partition(":")
    found: Any = importlib.import_module(module)
    for attr in attrs.split("."):
        found = getattr(found, attr)
    return found


def kind_of(path: Path) -> str:
    """The network kind a model file records.

    Raises:
        CheckpointError: an unreadable file, or one without imipath metadata.
    """
    found = read_meta(model_metadata(path), path)
    if found is None:
        raise CheckpointError(
            f"{path}: not an imipath model file (no {KIND_KEY!r} metadata); export it again with "
            "the script that trained it"
        )
    return found[0]


def expect_meta(props: Mapping[str, str], kind: str, where: str | Path, what: str) -> str | None:
    """The description (JSON text) of a model file of network ``kind``; ``None`` without imipath
    metadata (the caller says what the file should have been).

    Raises:
        CheckpointError: a file of another kind (``what`` names the one expected, ``"a FieldNet
            export"``).
    """
    found = read_meta(props, where)
    if found is not None and found[0] != kind:
        raise CheckpointError(f"{where}: not {what} (kind {found[0]!r})")
    return None if found is None else found[1]


def read_meta(props: Mapping[str, str], where: str | Path) -> tuple[str, str] | None:
    """The network kind and the description (JSON text) of a model file's metadata entries;
    ``None`` for a file without imipath metadata.

    A file without :data:`KIND_KEY` is read by the keys it was written with: ``imipath_transpath``
    (TransPath), ``kind`` and ``meta`` (a dense checkpoint), ``imipath`` holding ``kind`` and
    ``meta`` (a dense export), ``imipath`` alone (STAPNet).

    Raises:
        CheckpointError: a description that is not JSON.
    """
    if KIND_KEY in props:
        return props[KIND_KEY], props.get(META_KEY, "{}")
    if "imipath_transpath" in props:
        return "transpath", props["imipath_transpath"]
    if "kind" in props:
        return props["kind"], props.get("meta", "{}")
    if META_KEY not in props:
        return None
    try:
        meta = json.loads(props[META_KEY])
    except (TypeError, ValueError, RecursionError):
        raise CheckpointError(f"{where}: corrupt imipath metadata (not JSON text)") from None
    if isinstance(meta, dict) and {"kind", "meta"} <= set(meta):
        return str(meta["kind"]), str(meta["meta"])
    return "stapnet", props[META_KEY]


def model_metadata(path: Path) -> dict[str, str]:
    """The metadata entries of a model file: a safetensors header's ``__metadata__``, an ONNX
    model's ``metadata_props``; read from the bytes, nothing executed.

    Raises:
        CheckpointError: an unreadable file, or one that is neither format.
    """
    data = path.read_bytes()
    try:
        return _onnx_props(data) if path.suffix == ".onnx" else _safetensors_props(data)
    except (ValueError, IndexError, struct.error, UnicodeDecodeError, RecursionError):
        what = "ONNX model" if path.suffix == ".onnx" else "safetensors checkpoint"
        raise CheckpointError(f"{path}: not a readable {what}") from None


def _safetensors_props(data: bytes) -> dict[str, str]:
    (size,) = struct.unpack("<Q", data[:8])
    header = json.loads(data[8 : 8 + size])
    metadata = header.get("__metadata__") or {}
    if not isinstance(metadata, dict):
        raise ValueError(metadata)
    return {str(k): str(v) for k, v in metadata.items()}


def _varint(data: bytes, at: int) -> tuple[int, int]:
    """A protobuf varint at ``at``: ``(value, next offset)``."""
    value = shift = 0
    while True:
        byte = data[at]
        value |= (byte & 0x7F) << shift
        at += 1
        if byte < 0x80:
            return value, at
        shift += 7


def _fields(data: bytes) -> Iterable[tuple[int, bytes | int]]:
    """``(field number, value)`` of a protobuf message: bytes for length-delimited fields."""
    at = 0
    while at < len(data):
        tag, at = _varint(data, at)
        number, wire = tag >> 3, tag & 7
        if wire == 0:
            value, at = _varint(data, at)
            yield number, value
        elif wire == 2:
            size, at = _varint(data, at)
            if at + size > len(data):
                raise ValueError("truncated")
            yield number, data[at : at + size]
            at += size
        elif wire in (1, 5):
            at += 8 if wire == 1 else 4
        else:
            raise ValueError(f"wire type {wire}")


ONNX_METADATA_PROPS = 14
"""Field number of ``ModelProto.metadata_props`` (key 1, value 2) in ``onnx.proto``."""


def _onnx_props(data: bytes) -> dict[str, str]:
    props = {}
    for number, value in _fields(data):
        if number == ONNX_METADATA_PROPS and isinstance(value, bytes):
            entry_fields = {n: v for n, v in _fields(value) if isinstance(v, bytes)}
            props[entry_fields.get(1, b"").decode()] = entry_fields.get(2, b"").decode()
    return props


__all__ = [
    "KIND_KEY",
    "META_KEY",
    "NETWORKS",
    "Network",
    "entry",
    "expect_meta",
    "find_model",
    "is_shipped_name",
    "kind_of",
    "load_prior",
    "model_metadata",
    "pretrained_folder",
    "pretrained_names",
    "read_meta",
    "register_network",
    "shipped_models",
    "unknown_model",
]
