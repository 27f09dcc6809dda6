"""STAPNet: the SpatioTemporal-Attention Policy Network (paper, STAPNet section).

Input: float32 ``(B, 4, W, W)`` observations, channels ``[M_S, M_O, M_G, M_T]``
(:data:`imipath.observe.encode.CHANNELS`). Output: logits ``(B, A)`` over the moves in the order
of :data:`imipath.grid.moves.MOVES` (``A = 8``), plus STOP (``A = 9``) in dynamic scenes.

Architecture:

1. Spatial encoder: a 3x3 convolution stem over ``[M_S, M_O, M_G]`` whose last convolution (stride
   ``token_stride``) maps to ``d_model`` channels; each output pixel is one token. A learned
   positional embedding ``E_pos`` (one vector per token position) is added: ``F_SOG``, shape
   ``(B, n, d)`` with ``n = token_side**2``.
2. Temporal encoder: the same stem layout over ``M_T``, plus the same ``E_pos``: ``F_H``. Sharing
   ``E_pos`` means query and key at the same window position carry the same position code.
3. ``layers`` pre-norm cross-attention blocks, ``Q = F_H``, ``K = V = F_SOG``:
   ``x <- x + MHA(LN(x), LN(F_SOG))``, then ``x <- x + FFN(LN(x))``; a final LN gives ``F_obs``.
4. Policy head (:class:`PolicyHead`): tokens -> one vector (flatten or mean) -> MLP -> logits.

The attention is written with explicit matrix products (not ``scaled_dot_product_attention``)
so that :func:`count_flops` sees it, and because at 36-121 tokens it is as fast.
"""

from __future__ import annotations

import math

from imipath.errors import ConfigError
from imipath.extras import needs
from imipath.model.stapnet.config import STAPNetConfig

with needs("train"):
    import torch
    from torch import nn
    from torch.utils.flop_counter import FlopCounterMode


class ConvStem(nn.Module):
    """3x3 convolutions (ReLU between them) -> tokens.

    Args:
        in_channels: input channels.
        hidden: widths of the hidden convolutions (may be empty).
        out_channels: width of the last convolution (the token width).
        stride: stride of the last convolution (1 or 2).
    """

    def __init__(
        self, in_channels: int, hidden: tuple[int, ...], out_channels: int, stride: int = 1
    ) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        width = in_channels
        for h in hidden:
            layers += [nn.Conv2d(width, h, 3, padding=1), nn.ReLU()]
            width = h
        layers.append(nn.Conv2d(width, out_channels, 3, padding=1, stride=stride))
        self.net = nn.Sequential(*layers)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """``(B, C, W, W)`` -> tokens ``(B, n, out_channels)``, row-major over the output grid."""
        return self.net(x).flatten(2).transpose(1, 2)


class CrossAttentionBlock(nn.Module):
    """Pre-norm multi-head cross-attention plus an optional feed-forward, both residual.

    Args:
        d_model: token width ``d``.
        heads: number of heads (divides ``d``).
        ffn_hidden: feed-forward hidden width (0: no feed-forward).
        dropout: dropout on the attention output and inside the feed-forward.
    """

    def __init__(self, d_model: int, heads: int, ffn_hidden: int, dropout: float = 0.0) -> None:
        super().__init__()
        self.heads = heads
        self.scale = 1.0 / math.sqrt(d_model // heads)
        self.norm_q = nn.LayerNorm(d_model)
        self.norm_kv = nn.LayerNorm(d_model)
        self.q = nn.Linear(d_model, d_model)
        self.kv = nn.Linear(d_model, 2 * d_model)
        self.out = nn.Linear(d_model, d_model)
        self.drop = nn.Dropout(dropout)
        self.ffn: nn.Module | None = None
        if ffn_hidden > 0:
            self.ffn = nn.Sequential(
                nn.LayerNorm(d_model),
                nn.Linear(d_model, ffn_hidden),
                nn.ReLU(),
                nn.Dropout(dropout),
                nn.Linear(ffn_hidden, d_model),
                nn.Dropout(dropout),
            )

    def forward(self, x: torch.Tensor, memory: torch.Tensor) -> torch.Tensor:
        """Queries ``x`` ``(B, n, d)`` attend to ``memory`` ``(B, m, d)``; returns ``(B, n, d)``."""
        b, n, d = x.shape
        m = memory.shape[1]
        h = self.heads
        q = self.q(self.norm_q(x)).view(b, n, h, d // h).transpose(1, 2)  # (B, h, n, d/h)
        kv = self.kv(self.norm_kv(memory)).view(b, m, 2, h, d // h).permute(2, 0, 3, 1, 4)
        k, v = kv[0], kv[1]  # (B, h, m, d/h)
        weights = torch.softmax((q * self.scale) @ k.transpose(-1, -2), dim=-1)  # (B, h, n, m)
        attended = (weights @ v).transpose(1, 2).reshape(b, n, d)
        x = x + self.drop(self.out(attended))
        if self.ffn is not None:
            x = x + self.ffn(x)
        return x


class PolicyHead(nn.Module):
    """Tokens ``(B, n, d)`` -> logits ``(B, A)``.

    ``pool="flatten"``: a per-token linear map to ``reduce`` features, concatenated over the ``n``
    tokens (keeps where things are), then ``Linear -> ReLU -> Linear``. ``pool="mean"``: the
    tokens are averaged first.
    """

    def __init__(
        self,
        *,
        tokens: int,
        d_in: int,
        num_actions: int,
        hidden: int,
        pool: str = "flatten",
        reduce: int = 8,
        dropout: float = 0.0,
    ) -> None:
        super().__init__()
        self.pool = pool
        self.reduce: nn.Module | None = None
        width = d_in
        if pool == "flatten":
            self.reduce = nn.Linear(d_in, reduce)
            width = tokens * reduce
        self.mlp = nn.Sequential(
            nn.Linear(width, hidden), nn.ReLU(), nn.Dropout(dropout), nn.Linear(hidden, num_actions)
        )

    def forward(self, tokens: torch.Tensor) -> torch.Tensor:
        """``(B, n, d)`` -> ``(B, A)`` logits."""
        z = self.reduce(tokens).flatten(1) if self.reduce is not None else tokens.mean(dim=1)
        return self.mlp(z)


class ConfiguredNet(nn.Module):
    """A network built from a :class:`STAPNetConfig`, kept as ``config``.

    Args:
        config: the architecture; ``named_config("default")`` when omitted.
    """

    def __init__(self, config: STAPNetConfig | None = None) -> None:
        super().__init__()
        self.config = config if config is not None else STAPNetConfig()


class STAPNet(ConfiguredNet):
    """The SpatioTemporal-Attention Policy Network (see the module docstring).

    Args:
        config: the architecture; ``named_config("default")`` when omitted.
    """

    arch = "stapnet"

    def __init__(self, config: STAPNetConfig | None = None) -> None:
        super().__init__(config)
        cfg = self.config
        d = cfg.d_model
        self.spatial = ConvStem(3, cfg.conv_channels, d, cfg.token_stride)
        self.temporal = ConvStem(1, cfg.conv_channels, d, cfg.token_stride)
        tokens = cfg.token_side**2
        self.pos = nn.Parameter(torch.randn(tokens, d) * 0.02)
        """E_pos, ``(n, d)``: added to both F_SOG and F_H."""
        self.blocks = nn.ModuleList(
            CrossAttentionBlock(d, cfg.heads, cfg.ffn_hidden, cfg.dropout)
            for _ in range(cfg.layers)
        )
        self.norm = nn.LayerNorm(d)
        self.head = PolicyHead(
            tokens=tokens,
            d_in=d,
            num_actions=cfg.num_actions,
            hidden=cfg.head_hidden,
            pool=cfg.head_pool,
            reduce=cfg.head_reduce,
            dropout=cfg.dropout,
        )

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """``(B, 4, W, W)`` float32 observations -> ``(B, A)`` logits."""
        f_sog = self.spatial(obs[:, :3]) + self.pos  # (B, n, d): M_S, M_O, M_G
        f_h = self.temporal(obs[:, 3:]) + self.pos  # (B, n, d): M_T
        x = f_h
        for block in self.blocks:
            x = block(x, f_sog)
        f_obs = self.norm(x)
        return self.head(f_obs)


def config_of(model: nn.Module) -> STAPNetConfig:
    """The :class:`STAPNetConfig` of a network built by ``build_model``.

    Raises:
        ConfigError: when ``model`` has no such config.
    """
    config = getattr(model, "config", None)
    if not isinstance(config, STAPNetConfig):
        raise ConfigError(
            f"{type(model).__name__} has no STAPNetConfig; build networks with build_model"
        )
    return config


def count_parameters(model: nn.Module) -> int:
    """Number of trainable parameters."""
    return sum(p.numel() for p in model.parameters() if p.requires_grad)


def count_flops(model: nn.Module, fov: int | None = None) -> int:
    """FLOPs of one forward pass on one observation ``(1, 4, W, W)``.

    Measured with :class:`torch.utils.flop_counter.FlopCounterMode`, which counts the matrix
    products and convolutions only (a multiply-add = 2 FLOPs); element-wise operations, softmax
    and normalisation are not counted.

    Args:
        model: any network with the observation contract; its ``config.fov`` is used when
            ``fov`` is omitted.
        fov: window side ``W``.
    """
    if fov is None:
        fov = config_of(model).fov
    was_training = model.training
    model.eval()
    try:
        obs = torch.zeros(1, 4, fov, fov)
        with torch.no_grad(), FlopCounterMode(display=False) as counter:
            model(obs)
    finally:
        model.train(was_training)
    return int(counter.get_total_flops())
