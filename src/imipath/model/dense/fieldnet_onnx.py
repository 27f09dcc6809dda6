"""FieldNet through ONNX Runtime, without torch: what the light install's ImiPath+ plans with.

An exported field prior is one ``.onnx`` file (protobuf: loading it never executes code) with
input ``features`` ``(1, 5, H, W)`` float32 and output ``logits`` ``(1, 8, H, W)``, the spatial
axes dynamic, and the metadata entries of :mod:`imipath.model.onnx` (``imipath``: the FieldNet
header; the source checkpoint's name and sha256, checked when it lies next to the export).
Written by :func:`imipath.model.dense.fieldnet.export_fieldnet`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from imipath.model.dense.onnx import FIELDNET, open_export, receptive_radius


class FieldOnnxPrior:
    """A FieldNet export as a :class:`~imipath.prior.field.FieldPrior` (no torch).

    Args:
        path: the ``.onnx`` file.
        num_threads: ONNX Runtime intra-op threads.

    Attributes:
        radius: the network's receptive radius, from its header's config
            (:func:`~imipath.prior.field.field_radius`).

    Raises:
        CheckpointError: a missing, unreadable, foreign or stale file.
    """

    def __init__(self, path: str | Path, *, num_threads: int = 1) -> None:
        self.session, meta = open_export(path, FIELDNET, num_threads)
        self.radius = receptive_radius(meta.get("config", {}).get("dilations"))
        self.source = str(path)
        self.calls = 0

    def field(self, features: np.ndarray) -> np.ndarray:
        """``(H, W, 8)`` float32 move probabilities for ``(5, H, W)`` features."""
        self.calls += 1
        x = np.ascontiguousarray(features, dtype=np.float32)[None]
        logits = self.session.run(None, {"features": x})[0][0]
        z = logits - logits.max(axis=0, keepdims=True)
        e = np.exp(z)
        return np.ascontiguousarray((e / e.sum(axis=0, keepdims=True)).transpose(1, 2, 0))


__all__ = ["FIELDNET", "FieldOnnxPrior"]
