"""The TransPath network loader: a model name or path becomes a guidance map, with or without torch.

The ``guidance`` entry of :data:`imipath.prior.LOADERS`, so planners reach the networks without
importing :mod:`imipath.model`.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from imipath.errors import CheckpointError
from imipath.extras import require_extra
from imipath.model.shipped import is_shipped_name
from imipath.model.transpath_onnx import OnnxGuidance, shipped_path


def load_guidance(name_or_path: str) -> Any:
    """A shipped TransPath network by name (its ONNX export), an ``.onnx`` file, or a
    ``.safetensors`` checkpoint (needs torch).

    Raises:
        CheckpointError: nothing of that name, or a bad file.
        MissingExtraError: a ``.safetensors`` checkpoint without torch installed.
    """
    text = os.fspath(name_or_path)
    if is_shipped_name(text):
        onnx_file = shipped_path(text, ".onnx")
        if not onnx_file.is_file():
            raise CheckpointError(
                f"no shipped TransPath model named {text!r} (looked for {onnx_file})"
            )
        return OnnxGuidance.load(onnx_file)
    path = Path(text)
    if path.suffix == ".onnx":
        return OnnxGuidance.load(path)
    require_extra("train")
    from imipath.model.transpath import TorchGuidance

    return TorchGuidance.load(path)


__all__ = ["load_guidance"]
