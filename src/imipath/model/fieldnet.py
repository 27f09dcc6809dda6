"""FieldNet: a fully convolutional field prior (:mod:`imipath.prior.field`), phi at every cell
of the map in one forward pass (ImiPath+, beyond the paper).

Architecture: a 3x3 stem from the 5 feature channels to ``width`` channels, ``len(dilations)``
residual blocks (3x3 convolution with the block's dilation, ReLU), and a 1x1 head to 8 move
logits per cell. With the default dilations (1, 2, 4, 8, 4, 2, 1) the receptive field is 45
cells: every cell of a 32x32 map sees the whole map. Zero padding marks the off-map cells
(feature channel 0 is 1 on the map).

A checkpoint is one safetensors file (weights and a JSON header; no pickle):
:func:`save_fieldnet`, :func:`load_fieldnet`. :class:`FieldNetPrior` wraps a loaded network as a
:class:`~imipath.prior.field.FieldPrior`.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from imipath.errors import CheckpointError
from imipath.files import atomic_write
from imipath.grid.moves import MOVES_VERSION, NUM_MOVES
from imipath.prior.field import FIELD_CHANNELS, FIELD_VERSION

KIND = "fieldnet"
"""The ``kind`` of a FieldNet checkpoint's header."""


@dataclass(frozen=True, kw_only=True)
class FieldNetConfig:
    """Shape of a FieldNet.

    Attributes:
        width: channels of every hidden layer.
        dilations: dilation of each residual block's 3x3 convolution.
    """

    width: int = 24
    dilations: tuple[int, ...] = (1, 2, 4, 8, 4, 2, 1)

    def __post_init__(self) -> None:
        object.__setattr__(self, "dilations", tuple(int(d) for d in self.dilations))


class DilatedResNet(nn.Module):
    """``(B, 5, H, W)`` seen-map features -> ``(B, outputs, H, W)`` logits, at any map size.

    A 3x3 stem, one residual 3x3 convolution per dilation of ``config`` and a 1x1 head: the
    body of the seen-map networks (FieldNet's move logits, OccNet's blocked logit).
    """

    def __init__(self, config: FieldNetConfig, outputs: int) -> None:
        super().__init__()
        self.config = config
        w = config.width
        self.stem = nn.Conv2d(FIELD_CHANNELS, w, 3, padding=1)
        self.blocks = nn.ModuleList(
            nn.Conv2d(w, w, 3, padding=d, dilation=d) for d in config.dilations
        )
        self.head = nn.Conv2d(w, outputs, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        h = torch.relu(self.stem(x))
        for conv in self.blocks:
            h = h + torch.relu(conv(h))
        return self.head(h)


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
    from safetensors.torch import save

    meta = FieldNetMeta(config=asdict(net.config), training=training)
    header = {"kind": KIND, "meta": json.dumps(asdict(meta))}
    tensors = {k: v.detach().contiguous().cpu() for k, v in net.state_dict().items()}
    with atomic_write(Path(path), "wb") as fh:
        fh.write(save(tensors, metadata=header))


def load_fieldnet(path: str | Path) -> tuple[FieldNet, FieldNetMeta]:
    """Load a FieldNet checkpoint (no pickle).

    Raises:
        CheckpointError: a missing, corrupt or foreign file, or one whose features or move order
            differ from this version's.
    """
    from safetensors import safe_open

    p = Path(path)
    if not p.is_file():
        raise CheckpointError(f"{p}: no such FieldNet checkpoint")
    try:
        with safe_open(str(p), framework="pt") as fh:
            header = fh.metadata() or {}
            tensors = {k: fh.get_tensor(k) for k in fh.keys()}  # noqa: SIM118 (not a dict)
        if header.get("kind") != KIND:
            raise CheckpointError(f"{p}: not a FieldNet checkpoint (kind {header.get('kind')!r})")
        meta = FieldNetMeta(**json.loads(header["meta"]))
    except CheckpointError:
        raise
    except Exception as exc:  # safetensors' own errors on bad bytes; bad JSON; bad fields
        raise CheckpointError(
            f"{p}: unreadable FieldNet checkpoint ({type(exc).__name__})"
        ) from None
    if meta.field_version != FIELD_VERSION or meta.moves_version != MOVES_VERSION:
        raise CheckpointError(
            f"{p}: features v{meta.field_version} / moves v{meta.moves_version}, this version "
            f"reads v{FIELD_VERSION} / v{MOVES_VERSION}; retrain it with scripts/train_plus.py"
        )
    net = FieldNet(FieldNetConfig(**meta.config))
    try:
        net.load_state_dict(tensors, strict=True)
    except RuntimeError as exc:
        raise CheckpointError(f"{p}: weights do not fit the header's config ({exc})") from None
    net.eval()
    return net, meta


class FieldNetPrior:
    """A loaded FieldNet as a :class:`~imipath.prior.field.FieldPrior`.

    Args:
        net: the network (put in eval mode).
        num_threads: torch threads for inference (None: leave torch's setting).
    """

    def __init__(self, net: FieldNet, *, num_threads: int | None = 1) -> None:
        self.net = net.eval()
        self.num_threads = num_threads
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
    """Write the ONNX export of a FieldNet checkpoint (spatial axes dynamic) next to it, with
    its header and the source's sha256 (:func:`imipath.model.export.write_export`)."""
    import io
    import warnings

    import onnx

    from imipath.model.export import OPSET, write_export
    from imipath.model.onnx import META_KEY

    src = Path(checkpoint)
    net, _ = load_fieldnet(src)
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
    from safetensors import safe_open

    with safe_open(str(src), framework="pt") as fh:
        header = json.dumps(fh.metadata())
    graph = onnx.load_from_string(buffer.getvalue())
    graph.doc_string = f"imipath field prior exported from {src.name}"
    return write_export(graph, src, META_KEY, header, out)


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
