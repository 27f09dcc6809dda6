"""The 9-action network of dynamic scenes behind :class:`~imipath.prior.ActionPrior`:
probabilities over the eight moves and STOP.

:func:`load_action_prior` is the ``action_network`` entry of :data:`imipath.prior.LOADERS`: a
shipped name or an ``.onnx`` path runs through ONNX Runtime (no torch), a ``.safetensors`` path
through torch. A network with 8 outputs is refused (it has no STOP).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from imipath.errors import CheckpointError
from imipath.grid.moves import STOP
from imipath.model.loading import load_prior
from imipath.model.onnx import OnnxPrior, check_obs, softmax
from imipath.observe.encode import CHANNELS, ObservationEncoder
from imipath.prior import Prior


@dataclass(frozen=True, eq=False)
class NetworkActionPrior:
    """phi over the nine actions from a loaded network (ONNX Runtime or torch).

    Attributes:
        prior: the loaded network prior (its ``probs`` drops STOP; this class keeps it).
    """

    prior: Prior

    @property
    def encoder(self) -> ObservationEncoder:
        """The network's encoder."""
        return self.prior.encoder

    def action_probs(self, obs: np.ndarray) -> np.ndarray:
        """``(B, 9)`` float32 for ``(B, 4, W, W)`` observations.

        Raises:
            QueryError: observations of another shape.
        """
        arr = check_obs(obs, len(CHANNELS), self.encoder.fov)
        if isinstance(self.prior, OnnxPrior):
            return softmax(self.prior.session.run(None, {"obs": arr})[0], self.prior.source)
        net = self.prior.net  # type: ignore[attr-defined]  # a NetworkPrior
        return np.asarray(net.predict_proba(arr), dtype=np.float32)


def load_action_prior(name_or_path: str | os.PathLike[str]) -> NetworkActionPrior:
    """The 9-action prior of a shipped name (``"dynamic"``) or a model file.

    Raises:
        CheckpointError: a missing or corrupt file, or a network without a STOP output.
    """
    prior = load_prior(os.fspath(name_or_path), kind="action")
    meta = getattr(prior, "meta", None)
    actions = getattr(meta, "actions", ())
    if len(actions) != STOP + 1:
        raise CheckpointError(
            f"{name_or_path}: a network with {len(actions)} outputs; dynamic planners need "
            f"{STOP + 1} (the eight moves and STOP)"
        )
    return NetworkActionPrior(prior)


__all__ = ["NetworkActionPrior", "load_action_prior"]
