"""The models shipped inside the package, found by name, and model files by suffix (no torch).

``imipath/model/pretrained/`` holds ``NAME.safetensors`` (the checkpoint,
:mod:`imipath.model.checkpoint`) and its export ``NAME.onnx`` (:mod:`imipath.model.onnx`, written
by ``scripts/export_onnx.py``), with ``NAME.json``, the record of how it was trained.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from importlib import resources
from pathlib import Path
from typing import TypeVar

from imipath.errors import CheckpointError
from imipath.extras import require_extra

T = TypeVar("T")

PRETRAINED_PACKAGE = "imipath.model"
PRETRAINED_FOLDER = "pretrained"
"""Where shipped models live: ``imipath/model/pretrained/NAME.safetensors`` (+ ``NAME.onnx``)."""


def pretrained_folder() -> Path:
    """The folder of the shipped models."""
    with resources.as_file(resources.files(PRETRAINED_PACKAGE) / PRETRAINED_FOLDER) as folder:
        return Path(folder)


def pretrained_names() -> list[str]:
    """Names of the checkpoints shipped with the package (``"default"``, ...)."""
    folder = pretrained_folder()
    if not folder.is_dir():
        return []
    return sorted(p.stem for p in folder.glob("*.safetensors"))


def is_shipped_name(text: str) -> bool:
    """Whether ``text`` may name a shipped model: no path separator, no model-file suffix."""
    return os.sep not in text and "/" not in text and not text.endswith((".safetensors", ".onnx"))


def resolve_checkpoint(name_or_path: str | os.PathLike[str]) -> Path:
    """The model file behind a shipped name or a path.

    A string without a path separator or model-file suffix that names a shipped model
    (``"default"``) resolves to its ``.safetensors`` file; anything else is a file path.

    Raises:
        CheckpointError: neither a shipped name nor an existing file.
    """
    text = os.fspath(name_or_path)
    if is_shipped_name(text):
        candidate = pretrained_folder() / f"{text}.safetensors"
        if candidate.is_file():
            return candidate
        if not Path(text).is_file():
            names = ", ".join(pretrained_names()) or "none installed"
            raise CheckpointError(
                f"no shipped model named {text!r} (shipped: {names}) and no file of that name; "
                "pass a model file (.onnx or .safetensors)"
            )
    path = Path(text)
    if not path.is_file():
        raise CheckpointError(f"checkpoint not found: {path}")
    return path


__all__ = ["is_shipped_name", "pretrained_folder", "pretrained_names", "resolve_checkpoint"]


def load_model_file(
    path: Path, onnx_load: Callable[[Path], T], torch_load: Callable[[], Callable[[Path], T]]
) -> T:
    """``onnx_load(path)`` for an ``.onnx`` file; else the loader ``torch_load()`` returns (it
    imports torch, so it needs ``imipath[train]``).

    Raises:
        MissingExtraError: a checkpoint without torch installed.
    """
    if path.suffix == ".onnx":
        return onnx_load(path)
    require_extra("train")
    return torch_load()(path)
