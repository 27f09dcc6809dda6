"""ONNX Runtime inference of a decision prior, without torch (what the light install plans with).

An exported prior is one ``.onnx`` file (protobuf: loading it never executes code) with one input
``obs`` ``(B, 4, W, W)`` float32 and one output ``logits`` ``(B, A)`` float32, and four
metadata entries written by :func:`imipath.model.stapnet.export.export_checkpoint`:

- ``"imipath_kind"``: ``"stapnet"``;
- ``"imipath"``: the checkpoint's metadata object, verbatim (:mod:`imipath.model.stapnet.meta`);
- ``"imipath_source"``: the name of the ``.safetensors`` file it was exported from;
- ``"imipath_source_sha256"``: the sha256 of that file's bytes.

:meth:`OnnxPrior.load` checks the metadata against the running code as :func:`load_model` checks a
checkpoint; when the source checkpoint lies next to the ONNX file it also checks its sha256, so a
stale export is refused.
"""

from __future__ import annotations

import logging
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from imipath.errors import CheckpointError, QueryError
from imipath.grid.moves import NUM_MOVES
from imipath.model.onnx import check_source, open_session
from imipath.model.registry import META_KEY, expect_meta
from imipath.model.stapnet.meta import KIND, CheckpointMeta, decode_meta, encoder_of, parse_meta
from imipath.observe.encode import CHANNELS, ObservationEncoder

logger = logging.getLogger(__name__)


def softmax(logits: np.ndarray, source: str = "the network") -> np.ndarray:
    """Row-wise softmax of ``(B, A)`` logits, float32, numerically stable: phi as every
    network prior gives it.

    Raises:
        CheckpointError: a logit is NaN or infinite (``source`` names the model).
    """
    if not np.isfinite(logits).all():
        raise CheckpointError(
            f"{source} gave non-finite logits (NaN or infinite): a broken or diverged model; "
            "use another model"
        )
    z = logits - logits.max(axis=-1, keepdims=True)
    e = np.exp(z, dtype=np.float32)
    return e / e.sum(axis=-1, keepdims=True)


def move_probs(phi: np.ndarray) -> np.ndarray:
    """``(B, A)`` probabilities -> ``(B, 8)`` over the moves (a STOP column is dropped, rows
    renormalised)."""
    if phi.shape[1] == NUM_MOVES:
        return phi
    moves = phi[:, :NUM_MOVES]
    return moves / np.maximum(moves.sum(axis=1, keepdims=True), 1e-12)


def check_obs(obs: np.ndarray, channels: int, fov: int, ndim: int = 4) -> np.ndarray:
    """``obs`` as contiguous float32 of shape ``(B, C, W, W)`` (``ndim`` 4) or ``(C, W, W)``.

    Raises:
        QueryError: any other shape.
    """
    arr = np.ascontiguousarray(obs, dtype=np.float32)
    want = (channels, fov, fov)
    if arr.ndim != ndim or arr.shape[ndim - 3 :] != want:
        lead = "(B, " if ndim == 4 else "("
        raise QueryError(
            f"observations must have shape {lead}{', '.join(map(str, want))}), "
            f"got {tuple(arr.shape)}"
        )
    return arr


def read_onnx_meta(session: Any, where: str) -> tuple[CheckpointMeta, dict[str, str]]:
    """The checked :class:`CheckpointMeta` of an exported prior, and its raw metadata entries.

    Raises:
        CheckpointError: no imipath metadata, or metadata this code does not read.
    """
    props = dict(session.get_modelmeta().custom_metadata_map)
    raw = expect_meta(props, KIND, where, "a STAPNet export")
    if raw is None:
        raise CheckpointError(
            f"{where}: an ONNX file, but not an imipath export (no {META_KEY!r} metadata); "
            "export a checkpoint with scripts/export_onnx.py"
        )
    return parse_meta(decode_meta(raw, where), where), props


@dataclass(frozen=True, eq=False)
class OnnxPrior:
    """phi(a | state) from an exported network through ONNX Runtime (a
    :class:`imipath.prior.Prior`); needs no torch.

    Attributes:
        session: the ONNX Runtime inference session.
        encoder: the encoder whose observations the network expects.
        meta: the checkpoint's description (training config, metrics, versions).
        source: the ``.onnx`` path.
    """

    session: Any
    encoder: ObservationEncoder
    meta: CheckpointMeta
    source: str

    @classmethod
    def load(cls, path: str | os.PathLike[str], *, num_threads: int = 1) -> OnnxPrior:
        """Load an exported prior (``.onnx``), checked against this code.

        Raises:
            CheckpointError: a missing, corrupt, stale or mismatched file.
        """
        p = Path(path)
        session = open_session(p, num_threads)
        meta, props = read_onnx_meta(session, str(p))
        check_source(p, props)
        logger.debug("loaded %s (ONNX Runtime, %d thread(s))", p, num_threads)
        return cls(session=session, encoder=encoder_of(meta.encoding), meta=meta, source=str(p))

    def probs(self, obs: np.ndarray) -> np.ndarray:
        """Move probabilities ``(B, 8)`` float32 for ``(B, 4, W, W)`` observations.

        Raises:
            QueryError: observations of another shape.
        """
        arr = check_obs(obs, len(CHANNELS), self.encoder.fov)
        if arr.shape[0] == 0:
            return np.zeros((0, NUM_MOVES), dtype=np.float32)
        logits = self.session.run(None, {"obs": arr})[0]
        return move_probs(softmax(logits, self.source))


__all__ = ["OnnxPrior", "check_obs", "move_probs", "read_onnx_meta", "softmax"]
