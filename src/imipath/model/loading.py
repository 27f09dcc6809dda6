"""The network loader: a model name or path becomes a decision prior, with or without torch.

The ``network`` entry of :data:`imipath.prior.LOADERS`, so :func:`imipath.prior.resolve` reaches
the network without importing :mod:`imipath.model`. A shipped name and an ``.onnx``
path run through ONNX Runtime (no torch); a ``.safetensors`` path needs torch
(``imipath[train]``).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

from imipath.model.onnx import OnnxPrior
from imipath.model.shipped import (
    is_shipped_name,
    load_model_file,
    pretrained_folder,
    resolve_checkpoint,
)
from imipath.prior import Prior


def load_prior(name_or_path: str, kind: str = "move") -> Prior:
    """The network prior of a shipped name, an ``.onnx`` file or a ``.safetensors`` checkpoint.

    A shipped name loads its ONNX export when one is shipped, the checkpoint otherwise; ``kind``
    (``"move"`` or ``"action"``) is what the caller needs, for the error of an unknown name.

    Raises:
        CheckpointError: a missing, corrupt, stale or mismatched model file.
        MissingExtraError: a ``.safetensors`` checkpoint without torch installed.
    """
    text = os.fspath(name_or_path)
    if is_shipped_name(text) and (pretrained_folder() / f"{text}.onnx").is_file():
        return OnnxPrior.load(pretrained_folder() / f"{text}.onnx")
    return load_model_file(resolve_checkpoint(text, kind), OnnxPrior.load, _torch_prior)


def _torch_prior() -> Callable[[Path], Prior]:
    from imipath.model.prior import NetworkPrior

    return NetworkPrior.load


__all__ = ["load_prior"]
