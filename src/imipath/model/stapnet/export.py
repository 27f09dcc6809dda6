"""Export a trained network to ONNX (needs ``imipath[train]``: torch and onnx).

:func:`onnx_bytes` serialises a network in memory (the ``"onnx"`` backend of
:class:`imipath.model.stapnet.inference.PolicyNet`); :func:`export_checkpoint` turns a
``.safetensors`` checkpoint into the ``.onnx`` file that
:class:`imipath.model.stapnet.onnx.OnnxPrior` loads without torch
(``scripts/export_onnx.py`` does it for every shipped model).
"""

from __future__ import annotations

import io
import os
import warnings
from pathlib import Path

from imipath.extras import needs
from imipath.model.export import OPSET, write_export
from imipath.model.registry import META_KEY
from imipath.model.stapnet.checkpoint import load_model
from imipath.model.stapnet.meta import KIND, read_header
from imipath.model.stapnet.network import config_of

with needs("train"):
    import onnx
    import torch
    from torch import nn


def onnx_bytes(model: nn.Module) -> bytes:
    """The network as a serialised ONNX graph: input ``obs`` ``(B, C, W, W)`` float32, output
    ``logits`` ``(B, A)``, the batch axis dynamic."""
    config = config_of(model)
    example = torch.zeros(2, config.in_channels, config.fov, config.fov)
    buffer = io.BytesIO()
    with warnings.catch_warnings(), torch.no_grad():
        warnings.simplefilter("ignore")
        torch.onnx.export(
            model.eval(),
            (example,),
            buffer,  # type: ignore[arg-type]
            input_names=["obs"],
            output_names=["logits"],
            dynamic_axes={"obs": {0: "batch"}, "logits": {0: "batch"}},
            opset_version=OPSET,
            dynamo=False,
        )
    return buffer.getvalue()


def export_checkpoint(
    checkpoint: str | os.PathLike[str], out: str | os.PathLike[str] | None = None
) -> Path:
    """Write the ONNX export of a checkpoint, with its metadata and source sha256, atomically.

    Args:
        checkpoint: a ``.safetensors`` file written by :func:`imipath.model.save_model`.
        out: the ``.onnx`` path; next to the checkpoint, same stem, when omitted.

    Returns:
        The path written.

    Raises:
        CheckpointError: the checkpoint is missing, corrupt or does not match this code.
    """
    src = Path(checkpoint)
    model, _ = load_model(src)
    header, _ = read_header(src.read_bytes(), src)
    graph = onnx.load_from_string(onnx_bytes(model))
    graph.doc_string = f"imipath decision prior exported from {src.name}"
    return write_export(graph, src, KIND, header["__metadata__"][META_KEY], out)
