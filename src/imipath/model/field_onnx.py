"""FieldNet through ONNX Runtime, without torch: what the light install's ImiPath+ plans with.

An exported field prior is one ``.onnx`` file (protobuf: loading it never executes code) with
input ``features`` ``(1, 5, H, W)`` float32 and output ``logits`` ``(1, 8, H, W)``, the spatial
axes dynamic, and the metadata entries of :mod:`imipath.model.onnx` (``imipath``: the FieldNet
header; the source checkpoint's name and sha256, checked when it lies next to the export).
Written by :func:`imipath.model.fieldnet.export_fieldnet`.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from imipath.errors import CheckpointError
from imipath.model.onnx import META_KEY, check_source, open_session
from imipath.prior.field import FIELD_VERSION


class FieldOnnxPrior:
    """A FieldNet export as a :class:`~imipath.prior.field.FieldPrior` (no torch).

    Args:
        path: the ``.onnx`` file.
        num_threads: ONNX Runtime intra-op threads.

    Raises:
        CheckpointError: a missing, unreadable, foreign or stale file.
    """

    def __init__(self, path: str | Path, *, num_threads: int = 1) -> None:
        p = Path(path)
        self.session = open_session(p, num_threads)
        props = dict(self.session.get_modelmeta().custom_metadata_map)
        try:
            header = json.loads(props[META_KEY])
            version = int(json.loads(header["meta"])["field_version"])
        except (KeyError, ValueError, TypeError):
            raise CheckpointError(f"{p}: an ONNX file, but not a FieldNet export") from None
        if header.get("kind") != "fieldnet" or version != FIELD_VERSION:
            raise CheckpointError(
                f"{p}: not a FieldNet export of features v{FIELD_VERSION}; export it again "
                "with scripts/train_plus.py --ship"
            )
        check_source(p, props)
        self.source = str(p)
        self.calls = 0

    def field(self, features: np.ndarray) -> np.ndarray:
        """``(H, W, 8)`` float32 move probabilities for ``(5, H, W)`` features."""
        self.calls += 1
        x = np.ascontiguousarray(features, dtype=np.float32)[None]
        logits = self.session.run(None, {"features": x})[0][0]
        z = logits - logits.max(axis=0, keepdims=True)
        e = np.exp(z)
        return np.ascontiguousarray((e / e.sum(axis=0, keepdims=True)).transpose(1, 2, 0))


FIELD_FOLDER = "field"
"""Where shipped field priors live, under the shipped models' folder: ``field/NAME.*``."""


def field_folder() -> Path:
    """The folder of the shipped field priors (``imipath/model/pretrained/field``)."""
    from imipath.model.shipped import pretrained_folder

    return pretrained_folder() / FIELD_FOLDER


def load_field_prior(model: str) -> object:
    """The ``field_network`` loader of :data:`imipath.prior.LOADERS`: a shipped name (``plus``,
    in :func:`field_folder`: its ONNX export, no torch needed) or a file (``.onnx`` here;
    ``.safetensors`` through torch, :class:`~imipath.model.fieldnet.FieldNetPrior`).

    Raises:
        CheckpointError: no such shipped name or file, or not a field prior.
        MissingExtraError: a ``.safetensors`` file without torch installed.
    """
    path = Path(model)
    if path.name == model and "." not in model:
        path = field_folder() / f"{model}.onnx"
        if not path.is_file():
            from imipath.model.shipped import unknown_model

            raise unknown_model(model, "field")
    if path.suffix == ".onnx":
        return FieldOnnxPrior(path)
    from imipath.extras import require_extra

    require_extra("train")
    from imipath.model.fieldnet import FieldNetPrior

    return FieldNetPrior.load(path)


__all__ = ["FIELD_FOLDER", "FieldOnnxPrior", "field_folder", "load_field_prior"]
