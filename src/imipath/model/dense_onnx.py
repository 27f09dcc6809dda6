"""The dense seen-map networks without torch: their family records, their ONNX exports read
through ONNX Runtime, and the loader of a shipped name or a file (what planning reads).

An export is one ``.onnx`` file (protobuf: loading it never executes code) with input
``features`` ``(1, 5, H, W)`` float32 and output ``logits`` ``(1, outputs, H, W)``, the spatial
axes dynamic; its ``imipath`` metadata entry is the checkpoint's header, and the source
checkpoint's name and sha256 are checked when it lies next to the export
(:mod:`imipath.model.onnx`). Written by :func:`imipath.model.dense.export_dense`.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from imipath.errors import CheckpointError
from imipath.grid.moves import MOVES_VERSION
from imipath.model.onnx import META_KEY, check_source, open_session
from imipath.prior.field import FIELD_VERSION


@dataclass(frozen=True)
class DenseFamily:
    """One family of dense networks, as its files and messages name it.

    Attributes:
        kind: the ``kind`` of its headers (``"fieldnet"``).
        name: the network's name in messages (``"FieldNet"``).
        article: ``name`` with its article (``"a FieldNet"``).
        label: what it is as a prior (``"field prior"``, the export's doc string).
        versions: header field -> (what it versions, the version this code reads).
        script: the script that trains and ships it again.
        folder: its folder among the shipped models (``pretrained/FOLDER/NAME.onnx``).
        model_kind: its key in :data:`imipath.model.shipped.MODEL_KINDS`.
    """

    kind: str
    name: str
    article: str
    label: str
    versions: Mapping[str, tuple[str, int]]
    script: str
    folder: str
    model_kind: str

    def check_versions(self, path: Path, meta: Mapping[str, Any]) -> None:
        """Raise :class:`CheckpointError` unless every version in the header ``meta`` is this
        code's (the message names both and the command that retrains)."""
        got = {key: meta.get(key) for key in self.versions}
        if all(got[key] == want for key, (_, want) in self.versions.items()):
            return
        have = " / ".join(f"{what} v{got[key]}" for key, (what, _) in self.versions.items())
        want = " / ".join(f"v{version}" for _, version in self.versions.values())
        raise CheckpointError(
            f"{path}: {have}, this version reads {want}; retrain it with {self.script}"
        )


FIELDNET = DenseFamily(
    kind="fieldnet",
    name="FieldNet",
    article="a FieldNet",
    label="field prior",
    versions={
        "field_version": ("features", FIELD_VERSION),
        "moves_version": ("moves", MOVES_VERSION),
    },
    script="scripts/train_plus.py",
    folder="field",
    model_kind="field",
)
"""FieldNet, the move field of ImiPath+ (:mod:`imipath.model.fieldnet`)."""

OCCNET = DenseFamily(
    kind="occnet",
    name="OccNet",
    article="an OccNet",
    label="occupancy prior",
    versions={"field_version": ("features", FIELD_VERSION)},
    script="scripts/train_occupancy.py",
    folder="occupancy",
    model_kind="occupancy",
)
"""OccNet, the occupancy prior (:mod:`imipath.model.occupancy`)."""


def receptive_radius(dilations: object) -> int | None:
    """How far one input cell reaches the output of a :class:`~imipath.model.dense.DilatedResNet`
    with these ``dilations``: 1 (the 3x3 stem) plus each block's dilation (the 1x1 head adds
    none); ``None`` when ``dilations`` is not a list of positive integers."""
    if not isinstance(dilations, list | tuple) or not all(
        isinstance(d, int) and d > 0 for d in dilations
    ):
        return None
    return 1 + sum(dilations)


def open_export(path: str | Path, family: DenseFamily, num_threads: int = 1) -> tuple[Any, dict]:
    """An ONNX Runtime session of an export of ``family`` and its header's ``meta`` dict.

    Raises:
        CheckpointError: a missing, unreadable, foreign or stale file, or one whose source
            checkpoint beside it has changed.
    """
    p = Path(path)
    session = open_session(p, num_threads)
    props = dict(session.get_modelmeta().custom_metadata_map)
    try:
        header = json.loads(props[META_KEY])
        meta = json.loads(header["meta"])
        if not isinstance(meta, dict):
            raise TypeError(meta)
    except (KeyError, ValueError, TypeError):
        raise CheckpointError(f"{p}: an ONNX file, but not {family.article} export") from None
    if header.get("kind") != family.kind:
        raise CheckpointError(
            f"{p}: not {family.article} export (kind {header.get('kind')!r}); export it again "
            f"with {family.script} --ship"
        )
    family.check_versions(p, meta)
    check_source(p, props)
    return session, meta


def family_folder(family: DenseFamily) -> Path:
    """The folder of the shipped models of ``family`` (``imipath/model/pretrained/FOLDER``)."""
    from imipath.model.shipped import pretrained_folder

    return pretrained_folder() / family.folder


def load_prior(
    model: str,
    family: DenseFamily,
    onnx_prior: Callable[[Path], object],
    torch_prior: Callable[[Path], object],
) -> object:
    """The prior behind ``model``: a shipped name (its ONNX export in
    :func:`family_folder`, no torch needed) or a file (``.onnx`` through ``onnx_prior``;
    anything else, a ``.safetensors`` checkpoint, through torch and ``torch_prior``).

    Raises:
        CheckpointError: no such shipped name or file, or not a model of ``family``.
        MissingExtraError: a checkpoint without torch installed.
    """
    path = Path(model)
    if path.name == model and "." not in model:
        path = family_folder(family) / f"{model}.onnx"
        if not path.is_file():
            from imipath.model.shipped import unknown_model

            raise unknown_model(model, family.model_kind)
    if path.suffix == ".onnx":
        return onnx_prior(path)
    from imipath.extras import require_extra

    require_extra("train")
    return torch_prior(path)


__all__ = [
    "FIELDNET",
    "OCCNET",
    "DenseFamily",
    "family_folder",
    "load_prior",
    "open_export",
    "receptive_radius",
]
