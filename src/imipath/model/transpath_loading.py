"""The TransPath network loader: a model name or path becomes a guidance map, with or without torch.

The ``guidance`` entry of :data:`imipath.prior.LOADERS`, so planners reach the networks without
importing :mod:`imipath.model`.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from imipath.model.shipped import is_shipped_name, load_model_file, unknown_model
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
            raise unknown_model(text, "guidance")
        return OnnxGuidance.load(onnx_file)
    return load_model_file(Path(text), OnnxGuidance.load, _torch_guidance)


def _torch_guidance() -> Callable[[Path], Any]:
    from imipath.model.transpath import TorchGuidance

    return TorchGuidance.load


__all__ = ["load_guidance"]
