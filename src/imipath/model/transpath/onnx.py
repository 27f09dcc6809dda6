"""TransPath guidance maps without torch: the input encoding and ONNX Runtime inference.

A TransPath network (:mod:`imipath.model.transpath.network`) reads one query as ``(1, C, Hp, Wp)``
float32 channels ``[obstacles, goal, start]`` (CF: the first two), the map padded with blocked
cells at the bottom and right to ``Hp = max(MIN_SIDE, ceil(H / FACTOR) * FACTOR)`` (likewise
``Wp``): outside the map counts as blocked (spec §2), so the padding changes no cost. It returns
the guidance map ``(1, 1, Hp, Wp)`` in [0, 1], cropped back to ``(H, W)``.

A shipped model is ``imipath/model/pretrained/transpath/NAME.{safetensors,json,onnx}``; both
files carry the metadata of every model file (:mod:`imipath.model.registry`: network kind
``"transpath"``, and a JSON object with the map ``kind`` and ``model_config``; files written
before it keep that object in ``"imipath_transpath"``), the ONNX file also the sha256 of the
checkpoint it was exported from.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from imipath.errors import CheckpointError
from imipath.grid.core import Cell
from imipath.model.onnx import check_source, open_session
from imipath.model.registry import expect_meta

FACTOR = 8
"""Downsampling factor of the encoder: map sides are padded to a multiple of it."""

MIN_SIDE = 64
"""Smallest padded side (TransPath's map size): smaller maps are padded up to it."""

KIND = "transpath"
"""The network kind of a TransPath file (:data:`imipath.model.registry.KIND_KEY`)."""

KIND_CHANNELS: dict[str, int] = {"cf": 2, "ppm": 3}
"""Input channels per kind: obstacles and goal, and the start for the PPM."""


def padded_side(side: int) -> int:
    """The padded length of a map side (see the module docstring)."""
    return max(MIN_SIDE, -(-int(side) // FACTOR) * FACTOR)


def encode_query(grid: np.ndarray, start: Cell, goal: Cell, channels: int) -> np.ndarray:
    """The network input of one query, ``(1, channels, Hp, Wp)`` float32.

    Args:
        grid: ``(H, W)`` bool, True = blocked.
        start: ``(row, col)`` (read only when ``channels == 3``).
        goal: ``(row, col)``.
        channels: 2 (obstacles, goal) or 3 (obstacles, goal, start).
    """
    h, w = grid.shape
    x = np.zeros((1, channels, padded_side(h), padded_side(w)), dtype=np.float32)
    x[0, 0] = 1.0
    x[0, 0, :h, :w] = grid
    x[0, 1, goal[0], goal[1]] = 1.0
    if channels == 3:
        x[0, 2, start[0], start[1]] = 1.0
    return x


@dataclass(frozen=True, eq=False)
class OnnxGuidance:
    """A CF or PPM network through ONNX Runtime (a :class:`imipath.prior.Guidance`).

    Attributes:
        session: the inference session (one CPU thread by default).
        kind: ``"cf"`` or ``"ppm"``.
        meta: the checkpoint's metadata.
        source: the ``.onnx`` path.
    """

    session: Any
    kind: str
    meta: dict[str, Any]
    source: str

    @classmethod
    def load(cls, path: str | os.PathLike[str], *, num_threads: int = 1) -> OnnxGuidance:
        """Load an exported TransPath network.

        Raises:
            CheckpointError: a missing, corrupt or stale file, or not a TransPath export.
        """
        p = Path(path)
        session = open_session(p, num_threads)
        props = dict(session.get_modelmeta().custom_metadata_map)
        meta = parse_transpath_meta(props, str(p))
        check_source(p, props)
        return cls(session=session, kind=meta["kind"], meta=meta, source=str(p))

    def predict(self, grid: np.ndarray, start: Cell, goal: Cell) -> np.ndarray:
        """The guidance map ``(H, W)`` float32 in [0, 1] of one query."""
        x = encode_query(grid, start, goal, KIND_CHANNELS[self.kind])
        out = self.session.run(None, {"maps": x})[0]
        return np.ascontiguousarray(out[0, 0, : grid.shape[0], : grid.shape[1]])


def parse_transpath_meta(props: Mapping[str, str], where: str) -> dict[str, Any]:
    """The TransPath metadata object of a checkpoint's or an export's metadata entries, checked.

    Raises:
        CheckpointError: absent, of another network, not JSON, or without a known ``kind``.
    """
    raw = expect_meta(props, KIND, where, "a TransPath model")
    if raw is None:
        raise CheckpointError(f"{where}: not a TransPath model (no imipath metadata)")
    try:
        meta = json.loads(raw)
    except ValueError:
        raise CheckpointError(f"{where}: corrupt TransPath metadata (not JSON)") from None
    if not isinstance(meta, dict) or meta.get("kind") not in KIND_CHANNELS:
        raise CheckpointError(
            f"{where}: TransPath metadata without a kind of {list(KIND_CHANNELS)}"
        )
    return meta


__all__ = [
    "FACTOR",
    "KIND_CHANNELS",
    "KIND",
    "MIN_SIDE",
    "OnnxGuidance",
    "encode_query",
    "padded_side",
    "parse_transpath_meta",
]
