"""The network configuration shared by STAPNet and the ablation variants.

:class:`STAPNetConfig` is a frozen keyword-only dataclass validated on construction; its field
docs are the documentation of every knob. Two named configurations exist:

- ``"paper"``: the size of the paper's supplement (about 0.32 M parameters, about 33 MFLOPs per
  11x11 observation; measured numbers in ``docs/model.md``).
- ``"default"``: CPU-sized (about 39 k parameters, about 1.6 MFLOPs), the one the project trains
  and ships; it predicts a move in well under a millisecond on one CPU thread.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from imipath.errors import ConfigError
from imipath.grid.moves import NUM_MOVES
from imipath.observe.encode import CHANNELS
from imipath.observe.window import check_fov
from imipath.registry import Registry

ARCH_NAMES: tuple[str, ...] = ("stapnet", "mlp", "policy_head", "cnn", "fcn")
"""The network architectures of :mod:`imipath.model.stapnet.variants`, STAPNet first (named here,
where no torch is needed, so configs and checkpoint metadata can be checked without it)."""

HEAD_POOLS: tuple[str, ...] = ("flatten", "mean")
"""How the policy head turns tokens into one vector: keep the layout, or average the tokens."""


def _check_int(name: str, value: object, low: int, high: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ConfigError(f"{name} must be an integer in [{low}, {high}], got {value!r}")
    if not low <= value <= high:
        raise ConfigError(f"{name} must be in [{low}, {high}], got {value}")


def known_fields(
    cls: type, data: Mapping[str, Any], what: str, *, tuples: tuple[str, ...] = ()
) -> dict[str, Any]:
    """The keyword arguments of dataclass ``cls`` held in ``data``, JSON lists made tuples.

    Args:
        cls: a dataclass type.
        data: field values by name (e.g. a parsed JSON object); missing fields keep defaults.
        what: how an error names a field, e.g. ``"STAPNetConfig field"``.
        tuples: fields whose list values become tuples (JSON has no tuples).

    Raises:
        ConfigError: a key of ``data`` that is not a field of ``cls`` (the message lists them).
    """
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ConfigError(f"unknown {what}(s) {unknown}; known: {', '.join(sorted(known))}")
    values = dict(data)
    for name in tuples:
        if isinstance(values.get(name), list):
            values[name] = tuple(values[name])
    return values


@dataclass(frozen=True, kw_only=True)
class STAPNetConfig:
    """Architecture of STAPNet (and of the ablation variants, which read the fields they need).

    Attributes:
        fov: observation window side ``W`` (odd, >= 3); the input is ``(B, 4, W, W)``.
        in_channels: observation channels; must be ``len(CHANNELS)`` = 4 (M_S, M_O, M_G, M_T).
        num_actions: logits out: 8 moves (static scenes) or 9 with STOP (dynamic scenes).
        d_model: token width of both encoders and of the attention, in [4, 512].
        heads: attention heads, in [1, 64]; must divide ``d_model``.
        layers: cross-attention blocks, in [1, 8].
        conv_channels: widths of the hidden 3x3 convolutions of each encoder stem (each in
            [1, 512], at most 4 of them); a last 3x3 convolution maps to ``d_model``.
        token_stride: stride of that last convolution, 1 or 2: 1 gives ``W*W`` tokens, 2 gives
            ``ceil(W/2)**2`` tokens (36 for W = 11), which makes the attention ~11x cheaper.
        ffn_hidden: hidden width of the feed-forward after each attention, in [0, 4096]
            (0 = no feed-forward).
        head_pool: ``"flatten"`` (each token reduced to ``head_reduce`` features, then all
            concatenated, keeping the spatial layout) or ``"mean"`` (tokens averaged).
        head_reduce: per-token features kept by the ``"flatten"`` head, in [1, 512].
        head_hidden: hidden width of the policy head MLP, in [1, 4096].
        dropout: dropout in the attention output, feed-forward and head, in [0, 1).
    """

    fov: int = 11
    in_channels: int = len(CHANNELS)
    num_actions: int = NUM_MOVES
    d_model: int = 32
    heads: int = 4
    layers: int = 1
    conv_channels: tuple[int, ...] = (16,)
    token_stride: int = 2
    ffn_hidden: int = 64
    head_pool: str = "flatten"
    head_reduce: int = 8
    head_hidden: int = 64
    dropout: float = 0.0

    def __post_init__(self) -> None:
        check_fov(self.fov)
        if self.in_channels != len(CHANNELS):
            raise ConfigError(
                f"in_channels must be {len(CHANNELS)} ({', '.join(CHANNELS)}), "
                f"got {self.in_channels!r}"
            )
        if self.num_actions not in (NUM_MOVES, NUM_MOVES + 1):
            raise ConfigError(
                f"num_actions must be {NUM_MOVES} (moves) or {NUM_MOVES + 1} (moves + STOP), "
                f"got {self.num_actions!r}"
            )
        _check_int("d_model", self.d_model, 4, 512)
        _check_int("heads", self.heads, 1, 64)
        if self.d_model % self.heads:
            raise ConfigError(
                f"heads must divide d_model; got d_model={self.d_model}, heads={self.heads}"
            )
        _check_int("layers", self.layers, 1, 8)
        channels = self.conv_channels
        if isinstance(channels, list):
            channels = tuple(channels)
            object.__setattr__(self, "conv_channels", channels)
        if not isinstance(channels, tuple) or len(channels) > 4:
            raise ConfigError(
                f"conv_channels must be a tuple of at most 4 widths, got {self.conv_channels!r}"
            )
        for width in channels:
            _check_int("each conv_channels width", width, 1, 512)
        if self.token_stride not in (1, 2) or isinstance(self.token_stride, bool):
            raise ConfigError(f"token_stride must be 1 or 2, got {self.token_stride!r}")
        _check_int("ffn_hidden", self.ffn_hidden, 0, 4096)
        if self.head_pool not in HEAD_POOLS:
            raise ConfigError(
                f"head_pool must be one of {', '.join(HEAD_POOLS)}, got {self.head_pool!r}"
            )
        _check_int("head_reduce", self.head_reduce, 1, 512)
        _check_int("head_hidden", self.head_hidden, 1, 4096)
        if isinstance(self.dropout, bool) or not isinstance(self.dropout, int | float):
            raise ConfigError(f"dropout must be a number in [0, 1), got {self.dropout!r}")
        if not 0.0 <= self.dropout < 1.0:
            raise ConfigError(f"dropout must be in [0, 1), got {self.dropout}")

    @property
    def token_side(self) -> int:
        """Tokens per side after the stems: ``W`` (stride 1) or ``ceil(W / 2)`` (stride 2)."""
        return (self.fov - 1) // self.token_stride + 1

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (``conv_channels`` as a list)."""
        out = dataclasses.asdict(self)
        out["conv_channels"] = list(self.conv_channels)
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> STAPNetConfig:
        """The inverse of :meth:`to_dict`.

        Raises:
            ConfigError: an unknown field, or a value out of range.
        """
        return cls(**known_fields(cls, data, "STAPNetConfig field", tuples=("conv_channels",)))


def preset(fields: Mapping[str, Any]) -> Callable[..., STAPNetConfig]:
    """A model-config factory: ``fields`` over the defaults, then the caller's overrides."""

    def make(**overrides: Any) -> STAPNetConfig:
        return STAPNetConfig.from_dict({**fields, **overrides})

    return make


MODEL_CONFIGS: Registry[STAPNetConfig] = Registry("model config", group="imipath.model_configs")
"""Named STAPNet configurations; other packages add theirs with
``MODEL_CONFIGS.register(name, preset({...}))`` or the ``imipath.model_configs`` entry points."""
MODEL_CONFIGS.register("default", preset({}), description="39k parameters, the fast default")
MODEL_CONFIGS.register(
    "paper",
    preset(
        {
            "d_model": 64,
            "heads": 4,
            "layers": 2,
            "conv_channels": (32,),
            "token_stride": 1,
            "ffn_hidden": 128,
            "head_pool": "flatten",
            "head_reduce": 8,
            "head_hidden": 208,
        }
    ),
    description="the paper's STAPNet, 317k parameters",
)


def named_config(name: str, **overrides: Any) -> STAPNetConfig:
    """A named configuration (``"default"`` or ``"paper"``), with fields overridden.

    Example: ``named_config("paper", num_actions=9)`` for dynamic scenes.

    Raises:
        ConfigError: an unknown name or field, or a value out of range.
    """
    config: STAPNetConfig = MODEL_CONFIGS[name](**overrides)
    return config
