"""Write an ONNX export with its metadata and its source's sha256 (needs ``imipath[train]``:
onnx), the last step of every family's export.
"""

from __future__ import annotations

import os
from pathlib import Path

from imipath.extras import needs
from imipath.files import atomic_write, file_sha256
from imipath.model.onnx import SOURCE_KEY, SOURCE_SHA256_KEY
from imipath.model.registry import KIND_KEY, META_KEY

with needs("train"):
    import onnx

OPSET = 17
"""ONNX operator set of every export."""


def write_export(
    graph: onnx.ModelProto,
    src: Path,
    kind: str,
    meta: str,
    out: str | os.PathLike[str] | None = None,
) -> Path:
    """Write ``graph`` with the metadata of every model file (:data:`KIND_KEY`: ``kind``,
    :data:`META_KEY`: ``meta``, the network's JSON description), the source checkpoint's name and
    its sha256, atomically, to ``out`` (default: ``src`` with the ``.onnx`` suffix).

    Returns:
        The path written.
    """
    for key, value in (
        (KIND_KEY, kind),
        (META_KEY, meta),
        (SOURCE_KEY, src.name),
        (SOURCE_SHA256_KEY, file_sha256(src)),
    ):
        graph.metadata_props.add(key=key, value=value)
    dest = Path(out) if out is not None else src.with_suffix(".onnx")
    with atomic_write(dest, "wb") as fh:
        fh.write(graph.SerializeToString())
    return dest


__all__ = ["OPSET", "write_export"]
