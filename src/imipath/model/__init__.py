"""Learned priors, one package per network family, behind one seam.

- :mod:`~imipath.model.stapnet`: STAPNet (the paper's move prior, and its 9-action twin of dynamic
  scenes), the ablation variants, checkpoints, inference;
- :mod:`~imipath.model.dense`: the dense seen-map networks, FieldNet (ImiPath+'s move field) and
  OccNet (the occupancy prior);
- :mod:`~imipath.model.transpath`: TransPath's CF and PPM networks;
- :mod:`~imipath.model.registry`: the seam: :data:`NETWORKS`, one table keyed by the network kind
  each model file records, and :func:`~imipath.model.registry.load_prior`, the one loader;
- :mod:`~imipath.model.onnx`, :mod:`~imipath.model.export`: what every family's export shares.

The networks, their checkpoints and training-time inference need torch (``imipath[train]``); the
names below are imported on first use, so ``import imipath.model`` alone, the configs, the
metadata checks and ONNX Runtime inference (what the light install plans with) need no torch.

Importing the package registers the shipped network kinds into :data:`NETWORKS` (a new network is
one more :func:`register_network` line, ``docs/extending.md``) and the one loader into
:data:`imipath.prior.LOADERS`, which is how :func:`imipath.prior.resolve` reaches a network by
name or path.

Typical use::

    from imipath.model import PolicyNet
    net = PolicyNet.from_checkpoint("stapnet.safetensors")
    phi = net.predict_one(obs)  # obs: (4, 11, 11) float32 -> (8,) probabilities
"""

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from imipath.extras import lazy_exports
from imipath.grid.moves import NUM_MOVES
from imipath.model.registry import NETWORKS, Network, register_network
from imipath.prior.registry import LOADERS, NETWORK_LOADER

if TYPE_CHECKING:
    from imipath.model.stapnet.checkpoint import (
        CheckpointMeta,
        load_model,
        save_model,
        weights_sha256,
    )
    from imipath.model.stapnet.config import ARCH_NAMES, MODEL_CONFIGS, STAPNetConfig, named_config
    from imipath.model.stapnet.inference import BACKENDS, PolicyNet, onnx_available, softmax
    from imipath.model.stapnet.network import STAPNet, count_flops, count_parameters
    from imipath.model.stapnet.variants import build_model

_EXPORTS: dict[str, str] = {
    "NETWORKS": "registry",
    "Network": "registry",
    "register_network": "registry",
    "ARCH_NAMES": "stapnet.config",
    "BACKENDS": "stapnet.inference",
    "MODEL_CONFIGS": "stapnet.config",
    "CheckpointMeta": "stapnet.checkpoint",
    "PolicyNet": "stapnet.inference",
    "STAPNet": "stapnet.network",
    "STAPNetConfig": "stapnet.config",
    "build_model": "stapnet.variants",
    "count_flops": "stapnet.network",
    "count_parameters": "stapnet.network",
    "load_model": "stapnet.checkpoint",
    "named_config": "stapnet.config",
    "onnx_available": "stapnet.inference",
    "save_model": "stapnet.checkpoint",
    "softmax": "stapnet.inference",
    "weights_sha256": "stapnet.checkpoint",
}
"""public name -> the submodule of :mod:`imipath.model` that defines it."""

__all__ = [
    "ARCH_NAMES",
    "BACKENDS",
    "CheckpointMeta",
    "MODEL_CONFIGS",
    "NETWORKS",
    "Network",
    "PolicyNet",
    "STAPNet",
    "STAPNetConfig",
    "build_model",
    "count_flops",
    "count_parameters",
    "load_model",
    "named_config",
    "onnx_available",
    "register_network",
    "save_model",
    "softmax",
    "weights_sha256",
]


__getattr__ = lazy_exports(__name__, _EXPORTS)


def _stapnet_lists(meta: Mapping[str, Any]) -> tuple[str, ...]:
    """A shipped STAPNet is listed as a 9-action prior when it has a STOP output."""
    return ("action",) if len(meta.get("actions") or ()) == NUM_MOVES + 1 else ("move",)


def _transpath_lists(meta: Mapping[str, Any]) -> tuple[str, ...]:
    """A shipped TransPath network is listed under the map it predicts."""
    return (str(meta.get("kind")),)


_STAPNET = (
    "imipath.model.stapnet.onnx:OnnxPrior.load",
    "imipath.model.stapnet.prior:NetworkPrior.load",
)
_ACTION = (
    "imipath.model.stapnet.action:onnx_action_prior",
    "imipath.model.stapnet.action:torch_action_prior",
)
_FIELDNET = (
    "imipath.model.dense.fieldnet_onnx:FieldOnnxPrior",
    "imipath.model.dense.fieldnet:FieldNetPrior.load",
)
_OCCNET = (
    "imipath.model.dense.occnet_onnx:OccupancyOnnxPrior",
    "imipath.model.dense.occnet:OccNetPrior.load",
)
_TRANSPATH = (
    "imipath.model.transpath.onnx:OnnxGuidance.load",
    "imipath.model.transpath.network:TorchGuidance.load",
)
for _network in (
    Network("stapnet", {"move": _STAPNET, "action": _ACTION}, lists=_stapnet_lists),
    Network("fieldnet", {"field": _FIELDNET}, "field"),
    Network("occnet", {"occupancy": _OCCNET}, "occupancy"),
    Network("transpath", {"cf": _TRANSPATH, "ppm": _TRANSPATH}, "transpath", _transpath_lists),
):
    if _network.kind not in NETWORKS:
        register_network(_network)

if NETWORK_LOADER not in LOADERS:
    LOADERS.register(
        NETWORK_LOADER,
        "imipath.model.registry:load_prior",
        description="a shipped model by name, or a model file (.onnx, .safetensors)",
    )
