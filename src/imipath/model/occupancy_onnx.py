"""OccNet through ONNX Runtime, without torch: what planning with the occupancy prior reads.

An exported occupancy prior is one ``.onnx`` file (input ``features`` ``(1, 5, H, W)`` float32,
output ``logits`` ``(1, 1, H, W)``, spatial axes dynamic) whose ``imipath`` metadata entry is the
OccNet header (with the calibration's temperature and bias). Written by
:func:`imipath.model.occupancy.export_occnet`.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from imipath.errors import CheckpointError
from imipath.model.onnx import META_KEY, check_source, open_session
from imipath.prior.field import FIELD_VERSION
from imipath.prior.occupancy import OCCUPANCY_MODEL


class OccupancyOnnxPrior:
    """An OccNet export as an :class:`~imipath.prior.occupancy.OccupancyPrior` (no torch).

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
            meta = json.loads(header["meta"])
            version = int(meta["field_version"])
            self.temperature = float(meta["temperature"])
            self.bias = float(meta.get("bias", 0.0))
        except (KeyError, ValueError, TypeError):
            raise CheckpointError(f"{p}: an ONNX file, but not an OccNet export") from None
        if header.get("kind") != "occnet" or version != FIELD_VERSION:
            raise CheckpointError(
                f"{p}: not an OccNet export of features v{FIELD_VERSION}; export it again with "
                "scripts/train_occupancy.py --ship"
            )
        check_source(p, props)
        self.source = str(p)

    def occupancy(self, features: np.ndarray) -> np.ndarray:
        """``(H, W)`` float32 ``P(blocked)`` for ``(5, H, W)`` features."""
        x = np.ascontiguousarray(features, dtype=np.float32)[None]
        z = self.session.run(None, {"features": x})[0][0, 0] / self.temperature + self.bias
        return (1.0 / (1.0 + np.exp(-z))).astype(np.float32)


OCCUPANCY_FOLDER = "occupancy"
"""Where shipped occupancy priors live, under the shipped models' folder."""


def occupancy_folder() -> Path:
    """The folder of the shipped occupancy priors (``imipath/model/pretrained/occupancy``)."""
    from imipath.model.shipped import pretrained_folder

    return pretrained_folder() / OCCUPANCY_FOLDER


def load_occupancy_prior(model: str) -> object:
    """The ``occupancy_network`` loader of :data:`imipath.prior.LOADERS`: a shipped name
    (``occupancy``: its ONNX export) or a file (``.onnx``; ``.safetensors`` through torch).

    Raises:
        CheckpointError: no such shipped name or file, or not an occupancy prior.
    """
    path = Path(model)
    if path.name == model and "." not in model:
        path = occupancy_folder() / f"{model}.onnx"
        if not path.is_file():
            names = ", ".join(sorted(p.stem for p in occupancy_folder().glob("*.onnx")))
            raise CheckpointError(
                f"no shipped occupancy prior {model!r}; shipped: {names or 'none'} "
                f"(default {OCCUPANCY_MODEL!r})"
            )
    if path.suffix == ".onnx":
        return OccupancyOnnxPrior(path)
    from imipath.extras import require_extra

    require_extra("train")
    from imipath.model.occupancy import OccNetPrior

    return OccNetPrior.load(path)


__all__ = ["OCCUPANCY_FOLDER", "OccupancyOnnxPrior", "load_occupancy_prior", "occupancy_folder"]
