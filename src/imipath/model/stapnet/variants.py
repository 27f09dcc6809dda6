"""The ablation architectures (paper's architecture ablation) and :func:`build_model`.

Every network here has STAPNet's contract: ``(B, 4, W, W)`` float32 observations in, ``(B, A)``
logits out, an ``arch`` name and a ``config`` (:class:`STAPNetConfig`, of which each variant reads
the fields it needs, so the ablation runs with the same data and training budget):

- ``mlp``: the flattened observation through a 3-layer MLP (``head_hidden`` wide).
- ``policy_head``: STAPNet's :class:`PolicyHead` alone, fed the raw cells as tokens ``(W*W, 4)``.
- ``cnn``: a 3x3 convolution stack over all 4 channels (``conv_channels`` then ``d_model``,
  ReLU), downsampled by 2x2 max pooling when ``token_stride`` is 2, then the PolicyHead.
- ``fcn``: a fully convolutional stack at full resolution (3x3 convolutions, then a 1x1 to
  ``d_model``), no pooling, then the PolicyHead over all ``W*W`` positions.
- ``stapnet``: :class:`imipath.model.stapnet.network.STAPNet`.
"""

from __future__ import annotations

from imipath.errors import ConfigError
from imipath.extras import needs
from imipath.model.stapnet.config import ARCH_NAMES, STAPNetConfig
from imipath.model.stapnet.network import ConfiguredNet, PolicyHead, STAPNet

with needs("train"):
    import torch
    from torch import nn


def _head(cfg: STAPNetConfig, tokens: int, d_in: int) -> PolicyHead:
    return PolicyHead(
        tokens=tokens,
        d_in=d_in,
        num_actions=cfg.num_actions,
        hidden=cfg.head_hidden,
        pool=cfg.head_pool,
        reduce=min(cfg.head_reduce, d_in) if cfg.head_pool == "flatten" else cfg.head_reduce,
        dropout=cfg.dropout,
    )


class MLPNet(ConfiguredNet):
    """Flattened observation -> ``Linear -> ReLU -> Linear -> ReLU -> Linear`` logits."""

    arch = "mlp"

    def __init__(self, config: STAPNetConfig | None = None) -> None:
        super().__init__(config)
        cfg = self.config
        h = cfg.head_hidden
        self.net = nn.Sequential(
            nn.Flatten(),
            nn.Linear(cfg.in_channels * cfg.fov * cfg.fov, h),
            nn.ReLU(),
            nn.Dropout(cfg.dropout),
            nn.Linear(h, h),
            nn.ReLU(),
            nn.Dropout(cfg.dropout),
            nn.Linear(h, cfg.num_actions),
        )

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """``(B, 4, W, W)`` -> ``(B, A)`` logits."""
        return self.net(obs)


class PolicyHeadNet(ConfiguredNet):
    """STAPNet's policy head on the raw observation: each cell is a 4-feature token."""

    arch = "policy_head"

    def __init__(self, config: STAPNetConfig | None = None) -> None:
        super().__init__(config)
        cfg = self.config
        self.head = _head(cfg, cfg.fov * cfg.fov, cfg.in_channels)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """``(B, 4, W, W)`` -> ``(B, A)`` logits."""
        return self.head(obs.flatten(2).transpose(1, 2))


def _conv_stack(widths: list[int]) -> list[nn.Module]:
    layers: list[nn.Module] = []
    for w_in, w_out in zip(widths[:-1], widths[1:], strict=True):
        layers += [nn.Conv2d(w_in, w_out, 3, padding=1), nn.ReLU()]
    return layers


class _ConvTokensNet(ConfiguredNet):
    """A 3x3 convolution stack (``conv_channels`` then ``d_model``) whose cells are the tokens of
    a PolicyHead; subclasses give :meth:`_tail`."""

    def __init__(self, config: STAPNetConfig | None = None) -> None:
        super().__init__(config)
        cfg = self.config
        layers = _conv_stack([cfg.in_channels, *cfg.conv_channels, cfg.d_model])
        tail, tokens = self._tail(cfg)
        self.features = nn.Sequential(*layers, *tail)
        self.head = _head(cfg, tokens, cfg.d_model)

    @staticmethod
    def _tail(cfg: STAPNetConfig) -> tuple[list[nn.Module], int]:
        """The layers after the stack, and the number of tokens they leave."""
        raise NotImplementedError

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """``(B, 4, W, W)`` -> ``(B, A)`` logits."""
        return self.head(self.features(obs).flatten(2).transpose(1, 2))


class CNNNet(_ConvTokensNet):
    """3x3 convolutions over all channels (+ 2x2 max pooling at stride 2) -> PolicyHead."""

    arch = "cnn"

    @staticmethod
    def _tail(cfg: STAPNetConfig) -> tuple[list[nn.Module], int]:
        pool: list[nn.Module] = [nn.MaxPool2d(2, ceil_mode=True)] if cfg.token_stride == 2 else []
        return pool, cfg.token_side**2


class FCNNet(_ConvTokensNet):
    """Fully convolutional at full resolution (3x3 stack, 1x1 projection) -> PolicyHead."""

    arch = "fcn"

    @staticmethod
    def _tail(cfg: STAPNetConfig) -> tuple[list[nn.Module], int]:
        return [nn.Conv2d(cfg.d_model, cfg.d_model, 1)], cfg.fov * cfg.fov


ARCHITECTURES: dict[str, type[nn.Module]] = {
    "stapnet": STAPNet,
    "mlp": MLPNet,
    "policy_head": PolicyHeadNet,
    "cnn": CNNNet,
    "fcn": FCNNet,
}
"""arch name -> network class; every class takes one optional :class:`STAPNetConfig`; its keys
are :data:`imipath.model.stapnet.config.ARCH_NAMES`, in that order."""


def build_model(arch: str, config: STAPNetConfig | None = None) -> nn.Module:
    """A freshly initialised network of architecture ``arch``.

    Args:
        arch: one of :data:`ARCH_NAMES`.
        config: the architecture fields; the ``default`` config when omitted.

    Raises:
        ConfigError: for an unknown ``arch`` (the message lists the known ones).
    """
    try:
        cls = ARCHITECTURES[arch]
    except KeyError:
        raise ConfigError(
            f"unknown architecture {arch!r}; choose one of: {', '.join(ARCH_NAMES)}"
        ) from None
    return cls(config)
