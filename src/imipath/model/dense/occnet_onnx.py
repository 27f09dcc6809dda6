"""OccNet through ONNX Runtime, without torch: what planning with the occupancy prior reads.

An exported occupancy prior is one ``.onnx`` file (input ``features`` ``(1, 5, H, W)`` float32,
output ``logits`` ``(1, 1, H, W)``, spatial axes dynamic) whose ``imipath`` metadata entry is the
OccNet header (with the calibration's temperature and bias). Written by
:func:`imipath.model.dense.occnet.export_occnet`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from imipath.errors import CheckpointError
from imipath.model.dense.onnx import OCCNET, open_export, receptive_radius


class OccupancyOnnxPrior:
    """An OccNet export as an :class:`~imipath.prior.occupancy.OccupancyPrior` (no torch).

    Args:
        path: the ``.onnx`` file.
        num_threads: ONNX Runtime intra-op threads.

    Attributes:
        radius: the network's receptive radius, from its header's config (``None`` when the
            header gives none).

    Raises:
        CheckpointError: a missing, unreadable, foreign or stale file, or one without its
            calibration.
    """

    def __init__(self, path: str | Path, *, num_threads: int = 1) -> None:
        self.session, meta = open_export(path, OCCNET, num_threads)
        self.radius = receptive_radius(meta.get("config", {}).get("dilations"))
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


__all__ = ["OCCNET", "OccupancyOnnxPrior"]
