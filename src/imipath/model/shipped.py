"""The models shipped inside the package, found by name, and model files by suffix (no torch).

``imipath/model/pretrained/`` holds ``NAME.safetensors`` (the checkpoint,
:mod:`imipath.model.checkpoint`) and its export ``NAME.onnx`` (:mod:`imipath.model.onnx`, written
by ``scripts/export_onnx.py``), with ``NAME.json``, the record of how it was trained. Field
priors live in ``pretrained/field/``, TransPath's networks in ``pretrained/transpath/``; each kind
of model fits one kind of planner (:data:`MODEL_KINDS`).
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TypeVar

from imipath.errors import CheckpointError
from imipath.extras import require_extra
from imipath.prior.guidance import DEFAULT_MODELS
from imipath.prior.occupancy import OCCUPANCY_MODEL
from imipath.prior.registry import DEFAULT_MODEL, DYNAMIC_MODEL, FIELD_MODEL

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


@dataclass(frozen=True)
class ModelKind:
    """One kind of shipped model and the planners that take it.

    Attributes:
        label: what the models are, for messages (``"move prior"``).
        planners: the planners whose ``model`` option takes them, in words.
        folder: their folder under :func:`pretrained_folder` (``""`` for the folder itself).
        outputs: for the move and 9-action networks (which share a folder), their number of
            outputs, read from ``NAME.json``; ``None`` for the others.
        default: the model these planners take by default.
        builtin: the name these planners take besides the shipped models and files.
    """

    label: str
    planners: str
    default: str
    folder: str = ""
    outputs: int | None = None
    builtin: str = "uniform"


MODEL_KINDS: dict[str, ModelKind] = {
    "move": ModelKind(
        "move prior",
        "imipath_astar_local, imipath_astar_global (and their variants), the imipath_<colony> "
        "planners and stapnet",
        DEFAULT_MODEL,
        outputs=8,
    ),
    "action": ModelKind(
        "9-action prior",
        "dynamic_imipath_astar_local and dynamic_stapnet",
        DYNAMIC_MODEL,
        outputs=9,
    ),
    "field": ModelKind(
        "field prior",
        "imipath_astar_local_plus@prior=moves and imipath_pfaco_plus",
        FIELD_MODEL,
        folder="field",
    ),
    "occupancy": ModelKind(
        "occupancy prior",
        "imipath_astar_local_plus (its default prior=occupancy)",
        OCCUPANCY_MODEL,
        folder="occupancy",
    ),
    "guidance": ModelKind(
        "TransPath model",
        "fs_ppm and wastar_cf",
        f"{DEFAULT_MODELS['ppm']} and {DEFAULT_MODELS['cf']}",
        folder="transpath",
        builtin="oracle",
    ),
}
"""Kinds of shipped models (the keys of :data:`imipath.prior.registry.KINDS`, and TransPath's
``guidance``), in the order the help lists them."""


def shipped_models(kind: str) -> list[str]:
    """The shipped models of ``kind`` (a key of :data:`MODEL_KINDS`), sorted."""
    spec = MODEL_KINDS[kind]
    folder = pretrained_folder() / spec.folder
    if spec.outputs is None:
        return sorted(p.stem for p in folder.glob("*.onnx"))
    return [n for n in pretrained_names() if _outputs(folder / f"{n}.json") == spec.outputs]


def _outputs(record: Path) -> int:
    """Outputs of a shipped network, from its training record (8 moves unless it lists more)."""
    actions = json.loads(record.read_text()).get("actions") if record.is_file() else None
    return len(actions) if actions else 8


def unknown_model(name: str, kind: str) -> CheckpointError:
    """The error for ``name``, which is no shipped model of ``kind`` nor a file: the models that
    fit the planner, and which planners take ``name`` when it is a model of another kind."""
    spec = MODEL_KINDS[kind]
    fit = ", ".join(shipped_models(kind)) or "none shipped"
    message = (
        f"no shipped {spec.label} named {name!r} and no file of that name; {spec.planners} take "
        f"{fit}, {spec.builtin}, or a model file (.onnx, .safetensors)"
    )
    other = [k for k in MODEL_KINDS if k != kind and name in shipped_models(k)]
    if other:
        owner = MODEL_KINDS[other[0]]
        message += f"; {name!r} is the {owner.label} of {owner.planners}"
    return CheckpointError(message)


def is_shipped_name(text: str) -> bool:
    """Whether ``text`` may name a shipped model: no path separator, no model-file suffix."""
    return os.sep not in text and "/" not in text and not text.endswith((".safetensors", ".onnx"))


def resolve_checkpoint(name_or_path: str | os.PathLike[str], kind: str = "move") -> Path:
    """The model file behind a shipped name or a path.

    A string without a path separator or model-file suffix that names a shipped model
    (``"default"``) resolves to its ``.safetensors`` file; anything else is a file path.

    Args:
        name_or_path: a shipped name or a model file.
        kind: the kind of model the caller needs (a key of :data:`MODEL_KINDS`), for the error.

    Raises:
        CheckpointError: neither a shipped name nor an existing file.
    """
    text = os.fspath(name_or_path)
    if is_shipped_name(text):
        candidate = pretrained_folder() / f"{text}.safetensors"
        if candidate.is_file():
            return candidate
        if not Path(text).is_file():
            raise unknown_model(text, kind)
    path = Path(text)
    if not path.is_file():
        raise CheckpointError(f"checkpoint not found: {path}")
    return path


__all__ = [
    "MODEL_KINDS",
    "ModelKind",
    "is_shipped_name",
    "load_model_file",
    "pretrained_folder",
    "pretrained_names",
    "resolve_checkpoint",
    "shipped_models",
    "unknown_model",
]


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
