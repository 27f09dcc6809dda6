"""OccNet: an occupancy prior (:mod:`imipath.prior.occupancy`), ``P(blocked)`` at every cell of
the map in one forward pass (ImiPath+, beyond the paper; docs/occupancy.md).

Architecture: FieldNet's (:mod:`imipath.model.dense.fieldnet`): a 3x3 stem from the 5 feature
channels of :func:`~imipath.prior.field.field_features` to ``width`` channels, residual blocks of
dilated
3x3 convolutions (receptive field 47 cells, radius 23, with the default dilations: every cell of
a 32x32 map sees the whole map; any map size, no resampling) and a 1x1 head to one logit per
cell. The calibrated probability is ``sigmoid(logit / temperature + bias)``, both fitted on
validation episodes and stored in the header.

A checkpoint is one safetensors file (weights and a JSON header; no pickle; the format of
:mod:`imipath.model.dense.network`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from imipath.model.dense.network import (
    DilatedConfig,
    DilatedResNet,
    export_dense,
    load_dense,
    save_dense,
)
from imipath.model.dense.onnx import OCCNET
from imipath.prior.field import FIELD_VERSION

KIND = OCCNET.kind
"""The network kind of an OccNet file (:data:`imipath.model.registry.KIND_KEY`)."""


@dataclass(frozen=True, kw_only=True)
class OccNetConfig(DilatedConfig):
    """Shape of an OccNet: FieldNet's body (``width``, ``dilations``), wider by default."""

    width: int = 32


class OccNet(DilatedResNet):
    """``(B, 5, H, W)`` features -> ``(B, 1, H, W)`` blocked logits (module docstring)."""

    config: OccNetConfig

    def __init__(self, config: OccNetConfig | None = None) -> None:
        super().__init__(config or OccNetConfig(), 1)


@dataclass(frozen=True, kw_only=True)
class OccNetMeta:
    """The JSON header of an OccNet checkpoint.

    Attributes:
        config: the network's :class:`OccNetConfig` as a dict.
        temperature: the calibration's logit divisor (1: uncalibrated).
        bias: the calibration's logit offset (0: uncalibrated).
        training: how it was trained and calibrated (command, data, losses, ECE).
        field_version: :data:`~imipath.prior.field.FIELD_VERSION` of its features.
    """

    config: dict[str, Any]
    temperature: float = 1.0
    bias: float = 0.0
    training: dict[str, Any] = field(default_factory=dict)
    field_version: int = FIELD_VERSION


def save_occnet(
    path: str | Path,
    net: OccNet,
    training: dict[str, Any],
    *,
    temperature: float = 1.0,
    bias: float = 0.0,
) -> None:
    """Write ``net`` and its header to ``path`` (safetensors, atomically)."""
    meta = OccNetMeta(
        config=asdict(net.config), temperature=temperature, bias=bias, training=training
    )
    save_dense(path, OCCNET, net, meta)


def load_occnet(path: str | Path) -> tuple[OccNet, OccNetMeta]:
    """Load an OccNet checkpoint (no pickle).

    Raises:
        CheckpointError: a missing, corrupt or foreign file, or other features than this
            version's.
    """
    return load_dense(path, OCCNET, OccNetMeta, lambda m: OccNet(OccNetConfig(**m.config)))


class OccNetPrior:
    """A loaded OccNet as an :class:`~imipath.prior.occupancy.OccupancyPrior` (torch).

    Args:
        net: the network (put in eval mode).
        temperature: the logit divisor.
        bias: the logit offset.
    """

    def __init__(self, net: OccNet, *, temperature: float = 1.0, bias: float = 0.0) -> None:
        self.net = net.eval()
        self.temperature = float(temperature)
        self.bias = float(bias)

    @classmethod
    def load(cls, path: str | Path) -> OccNetPrior:
        """The prior of a checkpoint file (:func:`load_occnet`)."""
        net, meta = load_occnet(path)
        return cls(net, temperature=meta.temperature, bias=meta.bias)

    def occupancy(self, features: np.ndarray) -> np.ndarray:
        """``(H, W)`` float32 ``P(blocked)`` for ``(5, H, W)`` features."""
        with torch.inference_mode():
            x = torch.from_numpy(np.ascontiguousarray(features, np.float32))[None]
            p = torch.sigmoid(self.net(x)[0, 0] / self.temperature + self.bias)
        return p.numpy()


def export_occnet(checkpoint: str | Path, out: str | Path | None = None) -> Path:
    """Write the ONNX export of an OccNet checkpoint next to it (or to ``out``); its output is
    the raw logits, the calibration is in the header
    (:func:`imipath.model.dense.network.export_dense`)."""
    return export_dense(checkpoint, OCCNET, load_occnet(checkpoint)[0], out)


__all__ = [
    "KIND",
    "OccNet",
    "OccNetConfig",
    "OccNetMeta",
    "OccNetPrior",
    "export_occnet",
    "load_occnet",
    "save_occnet",
]
