"""ONNX Runtime sessions of model exports, without torch, shared by every network family.

An export is one ``.onnx`` file (protobuf: loading it never executes code) whose metadata holds
the network's description (:data:`imipath.model.registry.KIND_KEY`, :data:`META_KEY`) and, when
it was exported from a checkpoint, the checkpoint's file name and sha256: :func:`check_source`
refuses a stale export when that checkpoint lies beside it.
"""

from __future__ import annotations

import logging
import os
from pathlib import Path
from typing import Any

from imipath.errors import CheckpointError
from imipath.files import file_sha256
from imipath.options import short_repr

logger = logging.getLogger(__name__)

SOURCE_KEY = "imipath_source"
SOURCE_SHA256_KEY = "imipath_source_sha256"
"""Metadata keys of an export: its source checkpoint's file name and sha256."""


def onnx_session(model: bytes | str | os.PathLike[str], num_threads: int = 1) -> Any:
    """An ONNX Runtime session on one CPU execution provider.

    Args:
        model: the serialised graph, or the path of an ``.onnx`` file.
        num_threads: intra-op threads (1: the latency setting of ``docs/model.md``, and what a
            benchmark worker should use).
    """
    import onnxruntime as ort

    options = ort.SessionOptions()
    options.intra_op_num_threads = int(num_threads)
    options.inter_op_num_threads = 1
    options.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
    logger.debug("ONNX Runtime session with %d thread(s)", num_threads)
    source = model if isinstance(model, bytes) else os.fspath(model)
    return ort.InferenceSession(source, options, providers=["CPUExecutionProvider"])


def open_session(path: Path, num_threads: int = 1) -> Any:
    """:func:`onnx_session` on an ``.onnx`` file that must exist and parse.

    Raises:
        CheckpointError: a missing or unreadable file.
    """
    if not path.is_file():
        raise CheckpointError(f"ONNX model not found: {path}")
    try:
        return onnx_session(path, num_threads)
    except Exception as exc:  # onnxruntime raises its own error types on bad files
        raise CheckpointError(f"{path}: not a readable ONNX model ({exc})") from None


def check_source(path: Path, props: dict[str, str]) -> None:
    """Refuse an export whose source checkpoint, when it lies next to it, has changed since.

    Raises:
        CheckpointError: the sibling ``.safetensors`` file's sha256 differs from the recorded one.
    """
    name = props.get(SOURCE_KEY)
    if not name:
        return
    if name in (".", "..") or Path(name).name != name:
        raise CheckpointError(
            f"{path}: its {SOURCE_KEY!r} metadata must be a file name beside it, got "
            f"{short_repr(name)}; export it again: python scripts/export_onnx.py"
        )
    source = path.with_name(name)
    if source.is_file() and file_sha256(source) != props.get(SOURCE_SHA256_KEY):
        raise CheckpointError(
            f"{path} was exported from another version of {source.name} (sha256 mismatch); "
            "export it again: python scripts/export_onnx.py"
        )


__all__ = [
    "SOURCE_KEY",
    "SOURCE_SHA256_KEY",
    "check_source",
    "onnx_session",
    "open_session",
]
