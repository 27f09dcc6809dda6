"""Model checkpoints: one safetensors file, weights plus a JSON description.

A checkpoint is a standard ``.safetensors`` file (no pickle: loading never executes code). Its
``__metadata__`` holds two entries (the scheme of every model file, :mod:`imipath.model.registry`):
``"imipath_kind"``, the network kind ``"stapnet"``, and ``"imipath"``, a JSON object with:

- ``format_version``: :data:`FORMAT_VERSION`;
- ``arch`` and ``model_config`` (:meth:`STAPNetConfig.to_dict`);
- ``encoding``: the observation spec (:func:`imipath.observe.encode.encoding_spec`: channels,
  ``obs_version``, ``moves_version``, ``fov``, ``gamma``, ``projection``);
- ``actions``: the output order (move names, then ``"STOP"`` when there are 9 actions);
- ``training`` and ``metrics``: free JSON objects (the resolved training config, results);
- ``package_version``, ``torch_version``;
- ``weights_sha256``: :func:`weights_sha256` of the tensors.

:func:`load_model` checks every one of these against the running code
(:func:`imipath.model.stapnet.meta.parse_meta`, which needs no torch) and raises
:class:`CheckpointError` saying what does not match. Files are written atomically.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path

import imipath
from imipath.errors import CheckpointError
from imipath.extras import needs
from imipath.files import atomic_write
from imipath.model.registry import KIND_KEY, META_KEY
from imipath.model.stapnet.config import ARCH_NAMES, STAPNetConfig
from imipath.model.stapnet.meta import (
    FORMAT_VERSION,
    KIND,
    CheckpointMeta,
    action_names,
    check_encoding,
    parse_meta,
    read_header,
)
from imipath.model.stapnet.variants import build_model

with needs("train"):
    import torch
    from safetensors.torch import load as st_load
    from safetensors.torch import save as st_save
    from torch import nn


def weights_sha256(tensors: Mapping[str, torch.Tensor]) -> str:
    """SHA-256 over the tensors, sorted by name: name, dtype, shape and raw bytes of each."""
    digest = hashlib.sha256()
    for name in sorted(tensors):
        t = tensors[name].detach().cpu().contiguous()
        digest.update(f"{name}|{t.dtype}|{tuple(t.shape)}|".encode())
        digest.update(t.reshape(-1).view(torch.uint8).numpy().tobytes())
    return digest.hexdigest()


def save_model(
    path: str | os.PathLike[str], model: nn.Module, meta: CheckpointMeta
) -> CheckpointMeta:
    """Write ``model`` and ``meta`` to one safetensors file, atomically.

    Args:
        path: destination (``.safetensors`` by convention); its folder is created.
        model: a network built by :func:`imipath.model.stapnet.variants.build_model`.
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
    data = st_save(tensors, metadata={KIND_KEY: KIND, META_KEY: text})
    with atomic_write(path, "wb") as fh:
        fh.write(data)
    return full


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
    _, raw = read_header(data, p)
    meta = parse_meta(raw, str(p))
    try:
        tensors = st_load(data)
    except Exception as exc:  # safetensors raises its own error type on bad bytes
        raise CheckpointError(f"{p}: corrupt tensor data ({exc})") from None
    digest = weights_sha256(tensors)
    if digest != meta.weights_sha256:
        raise CheckpointError(
            f"{p}: weight checksum mismatch (file says {meta.weights_sha256!r}, "
            f"tensors hash to {digest!r}); the file is corrupt"
        )
    model = build_model(meta.arch, meta.config)
    _load_state(model, tensors, p)
    return model.eval(), meta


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


__all__ = [
    "FORMAT_VERSION",
    "META_KEY",
    "CheckpointMeta",
    "action_names",
    "check_encoding",
    "load_model",
    "save_model",
    "weights_sha256",
]
