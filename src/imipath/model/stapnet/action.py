"""The 9-action network of dynamic scenes behind :class:`~imipath.prior.ActionPrior`:
probabilities over the eight moves and STOP.

:func:`onnx_action_prior` and :func:`torch_action_prior` are STAPNet's loaders of the ``action``
kind in :data:`imipath.model.registry.NETWORKS`: an ``.onnx`` file runs through ONNX Runtime (no
torch), a ``.safetensors`` file through torch. A network with 8 outputs is refused (no STOP).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from imipath.errors import CheckpointError
from imipath.grid.moves import STOP
from imipath.model.stapnet.onnx import OnnxPrior, check_obs, softmax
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


def action_prior(prior: Prior, path: Path) -> NetworkActionPrior:
    """The 9-action prior of a loaded STAPNet ``prior`` (read from ``path``).

    Raises:
        CheckpointError: a network without a STOP output.
    """
    actions = getattr(getattr(prior, "meta", None), "actions", ())
    if len(actions) != STOP + 1:
        raise CheckpointError(
            f"{path}: a network with {len(actions)} outputs; dynamic planners need "
            f"{STOP + 1} (the eight moves and STOP)"
        )
    return NetworkActionPrior(prior)


def onnx_action_prior(path: Path) -> NetworkActionPrior:
    """STAPNet's ``action`` loader of an ``.onnx`` export (ONNX Runtime, no torch)."""
    return action_prior(OnnxPrior.load(path), path)


def torch_action_prior(path: Path) -> NetworkActionPrior:
    """STAPNet's ``action`` loader of a ``.safetensors`` checkpoint (torch)."""
    from imipath.model.stapnet.prior import NetworkPrior

    return action_prior(NetworkPrior.load(path), path)


__all__ = ["NetworkActionPrior", "action_prior", "onnx_action_prior", "torch_action_prior"]
