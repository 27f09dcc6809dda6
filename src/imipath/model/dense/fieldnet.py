"""FieldNet: a fully convolutional field prior (:mod:`imipath.prior.field`), phi at every cell
of the map in one forward pass (ImiPath+, beyond the paper).

Architecture: a 3x3 stem from the 5 feature channels to ``width`` channels, ``len(dilations)``
residual blocks (3x3 convolution with the block's dilation, ReLU), and a 1x1 head to 8 move
logits per cell. With the default dilations (1, 2, 4, 8, 4, 2, 1) the receptive field is 47
cells: every cell of a 32x32 map sees the whole map. Zero padding marks the off-map cells
(feature channel 0 is 1 on the map).

A checkpoint is one safetensors file (weights and a JSON header; no pickle; the format of
:mod:`imipath.model.dense.network`): :func:`save_fieldnet`, :func:`load_fieldnet`.
:class:`FieldNetPrior` wraps a loaded network as a :class:`~imipath.prior.field.FieldPrior`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from imipath.grid.moves import MOVES_VERSION, NUM_MOVES
from imipath.model.dense.network import (
    DilatedConfig,
    DilatedResNet,
    export_dense,
    load_dense,
    save_dense,
)
from imipath.model.dense.onnx import FIELDNET, receptive_radius
from imipath.prior.field import FIELD_VERSION

KIND = FIELDNET.kind
"""The network kind of a FieldNet file (:data:`imipath.model.registry.KIND_KEY`)."""


@dataclass(frozen=True, kw_only=True)
class FieldNetConfig(DilatedConfig):
    """Shape of a FieldNet: ``width`` (24) channels, residual blocks of these ``dilations``."""


class FieldNet(DilatedResNet):
    """``(B, 5, H, W)`` features -> ``(B, 8, H, W)`` move logits (module docstring)."""

    config: FieldNetConfig

    def __init__(self, config: FieldNetConfig | None = None) -> None:
        super().__init__(config or FieldNetConfig(), NUM_MOVES)


@dataclass(frozen=True, kw_only=True)
class FieldNetMeta:
    """The JSON header of a FieldNet checkpoint.

    Attributes:
        config: the network's :class:`FieldNetConfig` as a dict.
        training: how it was trained (command, data, epochs, losses).
        field_version: :data:`~imipath.prior.field.FIELD_VERSION` of its features.
        moves_version: :data:`~imipath.grid.moves.MOVES_VERSION` of its output order.
    """

    config: dict[str, Any]
    training: dict[str, Any] = field(default_factory=dict)
    field_version: int = FIELD_VERSION
    moves_version: int = MOVES_VERSION


def save_fieldnet(path: str | Path, net: FieldNet, training: dict[str, Any]) -> None:
    """Write ``net`` and its header to ``path`` (safetensors, atomically)."""
    save_dense(path, FIELDNET, net, FieldNetMeta(config=asdict(net.config), training=training))


def load_fieldnet(path: str | Path) -> tuple[FieldNet, FieldNetMeta]:
    """Load a FieldNet checkpoint (no pickle).

    Raises:
        CheckpointError: a missing, corrupt or foreign file, or one whose features or move order
            differ from this version's.
    """
    return load_dense(path, FIELDNET, FieldNetMeta, lambda m: FieldNet(FieldNetConfig(**m.config)))


class FieldNetPrior:
    """A loaded FieldNet as a :class:`~imipath.prior.field.FieldPrior`.

    Args:
        net: the network (put in eval mode).
        num_threads: torch threads for inference (None: leave torch's setting).
    """

    def __init__(self, net: FieldNet, *, num_threads: int | None = 1) -> None:
        self.net = net.eval()
        self.num_threads = num_threads
        self.radius = receptive_radius(net.config.dilations)
        self.calls = 0

    @classmethod
    def load(cls, path: str | Path, *, num_threads: int | None = 1) -> FieldNetPrior:
        """The prior of a checkpoint file (:func:`load_fieldnet`)."""
        return cls(load_fieldnet(path)[0], num_threads=num_threads)

    def field(self, features: np.ndarray) -> np.ndarray:
        """``(H, W, 8)`` float32 move probabilities for ``(5, H, W)`` features."""
        if self.num_threads is not None and torch.get_num_threads() != self.num_threads:
            torch.set_num_threads(self.num_threads)
        self.calls += 1
        with torch.inference_mode():
            logits = self.net(torch.from_numpy(np.ascontiguousarray(features, np.float32))[None])
            phi = torch.softmax(logits[0], dim=0)
        return phi.permute(1, 2, 0).contiguous().numpy()


def export_fieldnet(checkpoint: str | Path, out: str | Path | None = None) -> Path:
    """Write the ONNX export of a FieldNet checkpoint next to it (or to ``out``)
    (:func:`imipath.model.dense.network.export_dense`)."""
    return export_dense(checkpoint, FIELDNET, load_fieldnet(checkpoint)[0], out)


__all__ = [
    "KIND",
    "FieldNet",
    "FieldNetConfig",
    "FieldNetMeta",
    "FieldNetPrior",
    "export_fieldnet",
    "load_fieldnet",
    "save_fieldnet",
]
