"""The network decision prior in torch: a trained checkpoint behind the ``Prior`` protocol.

``NetworkPrior.load("default")`` reads the checkpoint shipped in ``imipath/model/pretrained/``
(``default.safetensors``, trained by ``scripts/train_pretrained.sh``; see ``docs/training.md``);
any other argument is the path of a checkpoint written by :func:`imipath.model.save_model`. The
prior's :attr:`~NetworkPrior.encoder` is built from the checkpoint's encoding spec, so planners
encode observations exactly as the network was trained. Planners reach the shipped model through
:func:`imipath.prior.resolve` (the one loader, :func:`imipath.model.registry.load_prior`), which
runs its ONNX export without torch.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from imipath.extras import needs
from imipath.model.registry import find_model
from imipath.model.stapnet.checkpoint import CheckpointMeta, load_model
from imipath.model.stapnet.inference import PolicyNet
from imipath.model.stapnet.meta import encoder_of
from imipath.model.stapnet.onnx import move_probs
from imipath.observe.encode import ObservationEncoder

with needs("train"):
    import torch
    from torch import nn

logger = logging.getLogger(__name__)


@dataclass(frozen=True, eq=False)
class NetworkPrior:
    """phi(a | state) from a trained network (implements :class:`imipath.prior.Prior`).

    Attributes:
        net: the network behind its inference backend.
        encoder: the encoder whose observations the network expects.
        meta: the checkpoint's description (training config, metrics, versions).
        source: where the weights came from (a path, or ``"memory"``).
    """

    net: PolicyNet
    encoder: ObservationEncoder
    meta: CheckpointMeta
    source: str = "memory"

    @classmethod
    def load(
        cls,
        name_or_path: str | os.PathLike[str],
        *,
        backend: str = "auto",
        num_threads: int | None = None,
    ) -> NetworkPrior:
        """Load a shipped model by name (``"default"``) or a checkpoint by path.

        Args:
            name_or_path: ``"default"`` or a ``.safetensors`` path.
            backend: inference backend (:data:`imipath.model.BACKENDS`; ``"auto"`` picks ONNX
                Runtime when installed, else TorchScript).
            num_threads: when given, ``torch.set_num_threads(num_threads)`` is called (and the
                ONNX session uses as many); otherwise torch's setting is left alone.

        Raises:
            CheckpointError: a missing, corrupt or mismatched checkpoint.
        """
        path = find_model(name_or_path, suffixes=(".safetensors",))
        if num_threads is not None:
            torch.set_num_threads(int(num_threads))
        model, meta = load_model(path)
        encoder = encoder_of(meta.encoding)
        net = PolicyNet(model, backend=backend, encoding=meta.encoding, num_threads=num_threads)
        logger.debug("loaded %s (%s backend)", path, net.backend)
        return cls(net=net, encoder=encoder, meta=meta, source=str(path))

    @classmethod
    def from_model(
        cls,
        model: nn.Module,
        encoding: Mapping[str, Any],
        *,
        backend: str = "torch",
        meta: CheckpointMeta | None = None,
        num_threads: int | None = None,
    ) -> NetworkPrior:
        """Wrap a network in memory (e.g. during training); the model is put in eval mode.

        ``num_threads`` sets the ONNX Runtime session's threads only (torch's are left alone).
        """
        net = PolicyNet(model, backend=backend, encoding=encoding, num_threads=num_threads)
        return cls(
            net=net,
            encoder=encoder_of(encoding),
            meta=meta if meta is not None else CheckpointMeta(encoding=encoding),
        )

    def probs(self, obs: np.ndarray) -> np.ndarray:
        """Move probabilities ``(B, 8)`` float32 for ``(B, 4, W, W)`` observations.

        A 9-action network (with STOP) is renormalised over the 8 moves.
        """
        return move_probs(self.net.predict_proba(obs))


__all__ = ["NetworkPrior"]
