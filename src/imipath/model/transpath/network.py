"""The TransPath networks (Kirilenko et al., AAAI 2023), sized for CPU: CF and PPM (spec §9).

TransPath's design: a convolutional encoder down to a coarse token grid, a transformer encoder over
the tokens, a convolutional decoder back to the map, one output map. Here, for an input
``(B, C, H, W)`` with ``H, W`` multiples of 8 (:mod:`imipath.model.transpath.onnx` pads them):

- encoder: a 3x3 stem at full resolution (``channels[0]``), then three stride-2 3x3 stages
  (``channels[1]``, ``channels[2]``, ``dim``), GroupNorm + GELU after each: tokens on an
  ``H/8 x W/8`` grid;
- transformer: ``depth`` pre-norm blocks (multi-head self-attention with ``heads`` heads, MLP of
  ``mlp_ratio * dim``); positions enter as a depthwise 3x3 convolution of the token grid added
  before every block (a conditional position encoding, so any map size works);
- decoder: three x2 nearest upsamplings, each followed by a 3x3 convolution over the upsampled
  features concatenated with the encoder features of that resolution (U-Net skips), then a 1x1
  head and a sigmoid: the map ``(B, 1, H, W)`` in [0, 1].

A checkpoint is ``NAME.safetensors`` (weights; metadata ``"imipath_kind": "transpath"`` and
``"imipath"``: ``kind``, ``model_config``, ``weights_sha256``, ``training``) with ``NAME.json``
beside it (the training record); :func:`export_onnx` writes ``NAME.onnx`` (input ``maps``, output
``map``, batch and
both sides dynamic).
"""

from __future__ import annotations

import io
import json
import math
import os
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from imipath.errors import CheckpointError
from imipath.extras import needs
from imipath.files import atomic_write
from imipath.grid.core import Cell
from imipath.model.export import OPSET, write_export
from imipath.model.registry import KIND_KEY, META_KEY, expect_meta, model_metadata
from imipath.model.stapnet.checkpoint import weights_sha256
from imipath.model.transpath.onnx import KIND, KIND_CHANNELS, encode_query, parse_transpath_meta

with needs("train"):
    import onnx
    import torch
    from safetensors import safe_open
    from safetensors.torch import load as st_load
    from safetensors.torch import save as st_save
    from torch import nn


@dataclass(frozen=True)
class TransPathConfig:
    """Sizes of a TransPath network.

    Attributes:
        kind: ``"cf"`` or ``"ppm"`` (2 or 3 input channels).
        channels: feature channels at full, 1/2 and 1/4 resolution.
        dim: token width (1/8 resolution).
        depth: transformer blocks.
        heads: attention heads (``dim % heads == 0``).
        mlp_ratio: hidden width of the transformer MLP over ``dim``.
    """

    kind: str = "ppm"
    channels: tuple[int, int, int] = (8, 16, 32)
    dim: int = 64
    depth: int = 2
    heads: int = 4
    mlp_ratio: int = 2

    @property
    def in_channels(self) -> int:
        """Input channels of the kind."""
        return KIND_CHANNELS[self.kind]

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        out = asdict(self)
        out["channels"] = list(self.channels)
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TransPathConfig:
        """The inverse of :meth:`to_dict`."""
        return cls(**{**data, "channels": tuple(data["channels"])})


def _conv(cin: int, cout: int, stride: int = 1) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(cin, cout, 3, stride=stride, padding=1),
        nn.GroupNorm(max(1, cout // 8), cout),
        nn.GELU(),
    )


class _Block(nn.Module):
    """A pre-norm transformer block over ``(B, N, dim)`` tokens."""

    def __init__(self, dim: int, heads: int, mlp_ratio: int) -> None:
        super().__init__()
        self.heads = heads
        self.norm1 = nn.LayerNorm(dim)
        self.qkv = nn.Linear(dim, 3 * dim)
        self.proj = nn.Linear(dim, dim)
        self.norm2 = nn.LayerNorm(dim)
        self.mlp = nn.Sequential(
            nn.Linear(dim, mlp_ratio * dim), nn.GELU(), nn.Linear(mlp_ratio * dim, dim)
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        b, n, d = x.shape
        q, k, v = self.qkv(self.norm1(x)).reshape(b, n, 3, self.heads, d // self.heads).unbind(2)
        q, k, v = (t.transpose(1, 2) for t in (q, k, v))  # (B, heads, N, d / heads)
        att = torch.softmax(q @ k.transpose(-2, -1) / math.sqrt(d // self.heads), dim=-1)
        x = x + self.proj((att @ v).transpose(1, 2).reshape(b, n, d))
        return x + self.mlp(self.norm2(x))


class TransPathNet(nn.Module):
    """``(B, C, H, W)`` float32 maps -> ``(B, 1, H, W)`` guidance in [0, 1] (module docstring)."""

    def __init__(self, config: TransPathConfig) -> None:
        super().__init__()
        self.config = config
        c0, c1, c2 = config.channels
        d = config.dim
        self.stem = _conv(config.in_channels, c0)
        self.down = nn.ModuleList([_conv(c0, c1, 2), _conv(c1, c2, 2), _conv(c2, d, 2)])
        self.pos = nn.ModuleList(
            [nn.Conv2d(d, d, 3, padding=1, groups=d) for _ in range(config.depth)]
        )
        self.blocks = nn.ModuleList(
            [_Block(d, config.heads, config.mlp_ratio) for _ in range(config.depth)]
        )
        self.norm = nn.LayerNorm(d)
        self.up = nn.ModuleList([_conv(d + c2, c2), _conv(c2 + c1, c1), _conv(c1 + c0, c0)])
        self.head = nn.Conv2d(c0, 1, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        skips = [self.stem(x)]
        for stage in self.down:
            skips.append(stage(skips[-1]))
        t = skips.pop()  # (B, dim, H/8, W/8)
        b, d, h, w = t.shape
        for pos, block in zip(self.pos, self.blocks, strict=True):
            t = t + pos(t)
            t = block(t.flatten(2).transpose(1, 2)).transpose(1, 2).reshape(b, d, h, w)
        t = self.norm(t.flatten(2).transpose(1, 2)).transpose(1, 2).reshape(b, d, h, w)
        for stage in self.up:
            skip = skips.pop()
            t = stage(torch.cat([nn.functional.interpolate(t, scale_factor=2.0), skip], dim=1))
        return torch.sigmoid(self.head(t))


def parameter_count(model: nn.Module) -> int:
    """Trainable parameters."""
    return sum(p.numel() for p in model.parameters() if p.requires_grad)


def count_flops(model: TransPathNet, side: int = 64) -> int:
    """Multiply-adds x 2 of one forward pass on a ``side x side`` map: convolutions, linear
    layers and the two attention products (norms and activations left out)."""
    total = 0

    def hook(module: nn.Module, inputs: tuple[torch.Tensor, ...], out: torch.Tensor) -> None:
        nonlocal total
        if isinstance(module, nn.Conv2d):
            k = module.kernel_size[0] * module.kernel_size[1] * module.in_channels // module.groups
            total += 2 * out.numel() * k
        elif isinstance(module, nn.Linear):
            total += 2 * out.numel() * module.in_features

    handles = [m.register_forward_hook(hook) for m in model.modules()]
    tokens = (side // 8) ** 2
    with torch.no_grad():
        model(torch.zeros(1, model.config.in_channels, side, side))
    for h in handles:
        h.remove()
    return total + model.config.depth * 2 * 2 * tokens * tokens * model.config.dim


@dataclass
class CheckpointInfo:
    """What a TransPath checkpoint says about itself (its metadata object)."""

    config: TransPathConfig
    training: dict[str, Any] = field(default_factory=dict)


def save_checkpoint(
    path: str | os.PathLike[str], model: TransPathNet, training: dict[str, Any]
) -> Path:
    """Write ``model`` as safetensors with its metadata, atomically; returns the path."""
    tensors = {k: v.detach().cpu().contiguous() for k, v in model.state_dict().items()}
    meta = {
        "kind": model.config.kind,
        "model_config": model.config.to_dict(),
        "weights_sha256": weights_sha256(tensors),
        "training": training,
    }
    dest = Path(path)
    with atomic_write(dest, "wb") as fh:
        text = json.dumps(meta, sort_keys=True)
        fh.write(st_save(tensors, metadata={KIND_KEY: KIND, META_KEY: text}))
    return dest


def load_checkpoint(path: str | os.PathLike[str]) -> tuple[TransPathNet, CheckpointInfo]:
    """Read a checkpoint of :func:`save_checkpoint`: the network in eval mode and its info.

    Raises:
        CheckpointError: missing, corrupt, not a TransPath checkpoint, or a checksum mismatch.
    """
    p = Path(path)
    if not p.is_file():
        raise CheckpointError(f"checkpoint not found: {p}")
    try:
        with safe_open(str(p), framework="pt") as fh:
            props = fh.metadata() or {}
        tensors = st_load(p.read_bytes())
    except Exception as exc:  # safetensors raises its own error types on bad bytes
        raise CheckpointError(f"{p}: not a readable safetensors file ({exc})") from None
    meta = parse_transpath_meta(props, str(p))
    if weights_sha256(tensors) != meta.get("weights_sha256"):
        raise CheckpointError(f"{p}: weight checksum mismatch; the file is corrupt")
    model = TransPathNet(TransPathConfig.from_dict(meta["model_config"]))
    try:
        model.load_state_dict(tensors, strict=True)
    except RuntimeError as exc:
        raise CheckpointError(f"{p}: tensors do not match the architecture ({exc})") from None
    return model.eval(), CheckpointInfo(model.config, dict(meta.get("training", {})))


def export_onnx(
    checkpoint: str | os.PathLike[str], out: str | os.PathLike[str] | None = None
) -> Path:
    """Write the ONNX export of a checkpoint (same stem, ``.onnx``, unless ``out``), atomically,
    with the checkpoint's metadata and sha256."""
    src = Path(checkpoint)
    model, info = load_checkpoint(src)
    example = torch.zeros(1, model.config.in_channels, 64, 64)
    buffer = io.BytesIO()
    with warnings.catch_warnings(), torch.no_grad():
        warnings.simplefilter("ignore")
        torch.onnx.export(
            model,
            (example,),
            buffer,  # type: ignore[arg-type]
            input_names=["maps"],
            output_names=["map"],
            dynamic_axes={k: {0: "batch", 2: "height", 3: "width"} for k in ("maps", "map")},
            opset_version=OPSET,
            dynamo=False,
        )
    graph = onnx.load_from_string(buffer.getvalue())
    graph.doc_string = f"imipath TransPath {info.config.kind} network exported from {src.name}"
    meta = expect_meta(model_metadata(src), KIND, src, "a TransPath model")
    return write_export(graph, src, KIND, meta or "{}", out)


@dataclass(frozen=True, eq=False)
class TorchGuidance:
    """A checkpoint as a :class:`imipath.prior.Guidance`, through torch."""

    model: TransPathNet
    kind: str

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> TorchGuidance:
        """Load a ``.safetensors`` checkpoint."""
        model, info = load_checkpoint(path)
        return cls(model=model, kind=info.config.kind)

    def predict(self, grid: np.ndarray, start: Cell, goal: Cell) -> np.ndarray:
        """The guidance map ``(H, W)`` float32 of one query."""
        x = torch.from_numpy(encode_query(grid, start, goal, self.model.config.in_channels))
        with torch.no_grad():
            out = self.model(x)[0, 0].numpy()
        return np.ascontiguousarray(out[: grid.shape[0], : grid.shape[1]])


__all__ = [
    "CheckpointInfo",
    "TorchGuidance",
    "TransPathConfig",
    "TransPathNet",
    "count_flops",
    "export_onnx",
    "load_checkpoint",
    "parameter_count",
    "save_checkpoint",
]
