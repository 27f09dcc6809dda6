"""OccNet through ONNX Runtime, without torch: what planning with the occupancy prior reads.

An exported occupancy prior is one ``.onnx`` file (input ``features`` ``(1, 5, H, W)`` float32,
output ``logits`` ``(1, 1, H, W)``, spatial axes dynamic) whose ``imipath`` metadata entry is the
OccNet header (with the calibration's temperature and bias). Written by
:func:`imipath.model.occupancy.export_occnet`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from imipath.errors import CheckpointError
from imipath.model.dense_onnx import OCCNET, family_folder, load_prior, open_export

OCCUPANCY_FOLDER = OCCNET.folder
"""Where shipped occupancy priors live, under the shipped models' folder."""


class OccupancyOnnxPrior:
    """An OccNet export as an :class:`~imipath.prior.occupancy.OccupancyPrior` (no torch).

    Args:
        path: the ``.onnx`` file.
        num_threads: ONNX Runtime intra-op threads.

    Raises:
        CheckpointError: a missing, unreadable, foreign or stale file, or one without its
            calibration.
    """

    def __init__(self, path: str | Path, *, num_threads: int = 1) -> None:
        self.session, meta = open_export(path, OCCNET, num_threads)
        try:
            self.temperature = float(meta["temperature"])
            self.bias = float(meta.get("bias", 0.0))
        except (KeyError, ValueError, TypeError):
            raise CheckpointError(f"{path}: an OccNet export without its calibration") from None
        self.source = str(path)

    def occupancy(self, features: np.ndarray) -> np.ndarray:
        """``(H, W)`` float32 ``P(blocked)`` for ``(5, H, W)`` features."""
        x = np.ascontiguousarray(features, dtype=np.float32)[None]
        z = self.session.run(None, {"features": x})[0][0, 0] / self.temperature + self.bias
        return (1.0 / (1.0 + np.exp(-z))).astype(np.float32)


def occupancy_folder() -> Path:
    """The folder of the shipped occupancy priors (``imipath/model/pretrained/occupancy``)."""
    return family_folder(OCCNET)


def load_occupancy_prior(model: str) -> object:
    """The ``occupancy_network`` loader of :data:`imipath.prior.LOADERS`: a shipped name
    (``occupancy``: its ONNX export) or a file (``.onnx``; ``.safetensors`` through torch).

    Raises:
        CheckpointError: no such shipped name or file, or not an occupancy prior.
        MissingExtraError: a ``.safetensors`` file without torch installed.
    """

    def from_checkpoint(path: Path) -> object:
        from imipath.model.occupancy import OccNetPrior

        return OccNetPrior.load(path)

    return load_prior(model, OCCNET, OccupancyOnnxPrior, from_checkpoint)


__all__ = [
    "OCCNET",
    "OCCUPANCY_FOLDER",
    "OccupancyOnnxPrior",
    "load_occupancy_prior",
    "occupancy_folder",
]
