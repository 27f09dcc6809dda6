"""OccNet: an occupancy prior (:mod:`imipath.prior.occupancy`), ``P(blocked)`` at every cell of
the map in one forward pass (ImiPath+, beyond the paper; docs/occupancy.md).

Architecture: FieldNet's (:mod:`imipath.model.fieldnet`): a 3x3 stem from the 5 feature channels
of :func:`~imipath.prior.field.field_features` to ``width`` channels, residual blocks of dilated
3x3 convolutions (receptive field 45 cells with the default dilations: every cell of a 32x32 map
sees the whole map; any map size, no resampling) and a 1x1 head to one logit per cell. The
calibrated probability is ``sigmoid(logit / temperature + bias)``, both fitted on validation
episodes and stored in the header.

A checkpoint is one safetensors file (weights and a JSON header; no pickle).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from imipath.errors import CheckpointError
from imipath.files import atomic_write
from imipath.model.fieldnet import DilatedResNet, FieldNetConfig
from imipath.prior.field import FIELD_CHANNELS, FIELD_VERSION

KIND = "occnet"
"""The ``kind`` of an OccNet checkpoint's header."""


@dataclass(frozen=True, kw_only=True)
class OccNetConfig(FieldNetConfig):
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
    from safetensors.torch import save

    meta = OccNetMeta(
        config=asdict(net.config), temperature=temperature, bias=bias, training=training
    )
    header = {"kind": KIND, "meta": json.dumps(asdict(meta))}
    tensors = {k: v.detach().contiguous().cpu() for k, v in net.state_dict().items()}
    with atomic_write(Path(path), "wb") as fh:
        fh.write(save(tensors, metadata=header))


def load_occnet(path: str | Path) -> tuple[OccNet, OccNetMeta]:
    """Load an OccNet checkpoint (no pickle).

    Raises:
        CheckpointError: a missing, corrupt or foreign file, or other features than this
            version's.
    """
    from safetensors import safe_open

    p = Path(path)
    if not p.is_file():
        raise CheckpointError(f"{p}: no such OccNet checkpoint")
    try:
        with safe_open(str(p), framework="pt") as fh:
            header = fh.metadata() or {}
            tensors = {k: fh.get_tensor(k) for k in fh.keys()}  # noqa: SIM118 (not a dict)
        if header.get("kind") != KIND:
            raise CheckpointError(f"{p}: not an OccNet checkpoint (kind {header.get('kind')!r})")
        meta = OccNetMeta(**json.loads(header["meta"]))
    except CheckpointError:
        raise
    except Exception as exc:  # safetensors' own errors on bad bytes; bad JSON; bad fields
        raise CheckpointError(f"{p}: unreadable OccNet checkpoint ({type(exc).__name__})") from None
    if meta.field_version != FIELD_VERSION:
        raise CheckpointError(
            f"{p}: features v{meta.field_version}, this version reads v{FIELD_VERSION}; retrain "
            "it with scripts/train_occupancy.py"
        )
    net = OccNet(OccNetConfig(**meta.config))
    try:
        net.load_state_dict(tensors, strict=True)
    except RuntimeError as exc:
        raise CheckpointError(f"{p}: weights do not fit the header's config ({exc})") from None
    net.eval()
    return net, meta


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
    """Write the ONNX export of an OccNet checkpoint (spatial axes dynamic; output the raw
    logits, the calibration in the header) next to it."""
    import io
    import warnings

    import onnx
    from safetensors import safe_open

    from imipath.model.export import OPSET, write_export
    from imipath.model.onnx import META_KEY

    src = Path(checkpoint)
    net, _ = load_occnet(src)
    buffer = io.BytesIO()
    with warnings.catch_warnings(), torch.no_grad():
        warnings.simplefilter("ignore")
        torch.onnx.export(
            net,
            (torch.zeros(1, FIELD_CHANNELS, 16, 16),),
            buffer,  # type: ignore[arg-type]
            input_names=["features"],
            output_names=["logits"],
            dynamic_axes={"features": {2: "h", 3: "w"}, "logits": {2: "h", 3: "w"}},
            opset_version=OPSET,
            dynamo=False,
        )
    with safe_open(str(src), framework="pt") as fh:
        header = json.dumps(fh.metadata())
    graph = onnx.load_from_string(buffer.getvalue())
    graph.doc_string = f"imipath occupancy prior exported from {src.name}"
    return write_export(graph, src, META_KEY, header, out)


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
