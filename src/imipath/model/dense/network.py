"""The dense seen-map networks (FieldNet, OccNet): one body, one checkpoint format, one export.

A network of this family reads the ``(B, 5, H, W)`` features of
:func:`~imipath.prior.field.field_features` and gives ``(B, outputs, H, W)`` logits at every
cell, at any map size (:class:`DilatedResNet`). Its checkpoint is one safetensors file, weights
and the metadata of every model file, ``{"imipath_kind": KIND, "imipath": META}`` (no pickle;
:mod:`imipath.model.registry`); its export one ``.onnx`` file with the same entries, read without
torch by
:mod:`imipath.model.dense.onnx`. A family is described once by a :class:`DenseFamily`.
"""

from __future__ import annotations

import io
import json
import warnings
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TypeVar

import torch
from torch import nn

from imipath.errors import CheckpointError
from imipath.files import atomic_write
from imipath.model.dense.onnx import DenseFamily
from imipath.model.registry import KIND_KEY, META_KEY, expect_meta, model_metadata
from imipath.prior.field import FIELD_CHANNELS

M = TypeVar("M")
N = TypeVar("N", bound=nn.Module)


@dataclass(frozen=True, kw_only=True)
class DilatedConfig:
    """Shape of a :class:`DilatedResNet`.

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

    A 3x3 stem, one residual 3x3 convolution per dilation of ``config`` and a 1x1 head. With the
    default dilations (1, 2, 4, 8, 4, 2, 1) the receptive field is 47 cells (radius 23, tested).
    Zero padding marks the off-map cells (feature channel 0 is 1 on the map).
    """

    def __init__(self, config: DilatedConfig, outputs: int) -> None:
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


def save_dense(path: str | Path, family: DenseFamily, net: nn.Module, meta: object) -> None:
    """Write ``net``'s weights and the header of ``meta`` (a dataclass) to ``path``
    (safetensors, atomically)."""
    from safetensors.torch import save

    text = json.dumps(asdict(meta))  # type: ignore[call-overload]
    header = {KIND_KEY: family.kind, META_KEY: text}
    tensors = {k: v.detach().contiguous().cpu() for k, v in net.state_dict().items()}
    with atomic_write(Path(path), "wb") as fh:
        fh.write(save(tensors, metadata=header))


def load_dense(
    path: str | Path,
    family: DenseFamily,
    meta_type: Callable[..., M],
    build: Callable[[M], N],
) -> tuple[N, M]:
    """Load a checkpoint of ``family`` (no pickle): its header read into ``meta_type``, its
    versions checked, the network ``build(meta)`` filled with its weights and put in eval mode.

    Raises:
        CheckpointError: a missing, corrupt or foreign file, one of other versions than this
            code's, or weights that do not fit the header's config.
    """
    from safetensors import safe_open

    p = Path(path)
    if not p.is_file():
        raise CheckpointError(f"{p}: no such {family.name} checkpoint")
    try:
        with safe_open(str(p), framework="pt") as fh:
            header = fh.metadata() or {}
            tensors = {k: fh.get_tensor(k) for k in fh.keys()}  # noqa: SIM118 (not a dict)
        fields = family.meta(expect_meta(header, family.kind, p, f"{family.article} checkpoint"), p)
        meta = meta_type(**fields)
    except CheckpointError:
        raise
    except Exception as exc:  # safetensors' own errors on bad bytes; bad JSON; bad fields
        raise CheckpointError(
            f"{p}: unreadable {family.name} checkpoint ({type(exc).__name__})"
        ) from None
    family.check_versions(p, fields)
    net = build(meta)
    try:
        net.load_state_dict(tensors, strict=True)
    except RuntimeError as exc:
        raise CheckpointError(f"{p}: weights do not fit the header's config ({exc})") from None
    net.eval()
    return net, meta


def export_dense(
    checkpoint: str | Path, family: DenseFamily, net: nn.Module, out: str | Path | None = None
) -> Path:
    """Write the ONNX export of ``net``, loaded from ``checkpoint`` (input ``features``, output
    ``logits``, spatial axes dynamic), with the checkpoint's header and sha256
    (:func:`imipath.model.export.write_export`)."""
    import onnx

    from imipath.model.export import OPSET, write_export

    src = Path(checkpoint)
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
    meta = expect_meta(model_metadata(src), family.kind, src, f"{family.article} checkpoint")
    graph = onnx.load_from_string(buffer.getvalue())
    graph.doc_string = f"imipath {family.label} exported from {src.name}"
    return write_export(graph, src, family.kind, meta or "{}", out)


__all__ = [
    "DilatedConfig",
    "DilatedResNet",
    "export_dense",
    "load_dense",
    "save_dense",
]
