"""Learned decision priors: STAPNet, the ablation variants, checkpoints and inference.

The network, its checkpoints and training-time inference need torch (``imipath[train]``); the
names below are imported on first use, so ``import imipath.model`` alone, the configs
(:mod:`imipath.model.config`), the checkpoint metadata (:mod:`imipath.model.meta`) and ONNX Runtime
inference (:mod:`imipath.model.onnx`, what the light install plans with) need no torch.

Importing the package registers the model layer's network loaders into
:data:`imipath.prior.LOADERS` (``network``, ``action_network``, ``guidance``; each module imported
on first use), which is how :func:`imipath.prior.resolve` reaches a network by name or path.

Typical use::

    from imipath.model import PolicyNet
    net = PolicyNet.from_checkpoint("stapnet.safetensors")
    phi = net.predict_one(obs)  # obs: (4, 11, 11) float32 -> (8,) probabilities
"""

from typing import TYPE_CHECKING

from imipath.extras import lazy_exports
from imipath.prior.registry import LOADERS

if TYPE_CHECKING:
    from imipath.model.checkpoint import CheckpointMeta, load_model, save_model, weights_sha256
    from imipath.model.config import ARCH_NAMES, MODEL_CONFIGS, STAPNetConfig, named_config
    from imipath.model.inference import BACKENDS, PolicyNet, onnx_available, softmax
    from imipath.model.stapnet import STAPNet, count_flops, count_parameters
    from imipath.model.variants import build_model

_EXPORTS: dict[str, str] = {
    "ARCH_NAMES": "config",
    "BACKENDS": "inference",
    "MODEL_CONFIGS": "config",
    "CheckpointMeta": "checkpoint",
    "PolicyNet": "inference",
    "STAPNet": "stapnet",
    "STAPNetConfig": "config",
    "build_model": "variants",
    "count_flops": "stapnet",
    "count_parameters": "stapnet",
    "load_model": "checkpoint",
    "named_config": "config",
    "onnx_available": "inference",
    "save_model": "checkpoint",
    "softmax": "inference",
    "weights_sha256": "checkpoint",
}
"""public name -> the submodule of :mod:`imipath.model` that defines it."""

__all__ = [
    "ARCH_NAMES",
    "BACKENDS",
    "CheckpointMeta",
    "MODEL_CONFIGS",
    "PolicyNet",
    "STAPNet",
    "STAPNetConfig",
    "build_model",
    "count_flops",
    "count_parameters",
    "load_model",
    "named_config",
    "onnx_available",
    "save_model",
    "softmax",
    "weights_sha256",
]


__getattr__ = lazy_exports(__name__, _EXPORTS)

_FILES = "a model file (.onnx, .safetensors)"
for _name, _loader, _what in (
    ("network", "imipath.model.loading:load_prior", "a shipped model by name"),
    ("action_network", "imipath.model.dynamic:load_action_prior", "a shipped 9-action model"),
    ("guidance", "imipath.model.transpath_loading:load_guidance", "a shipped TransPath model"),
    ("field_network", "imipath.model.field_onnx:load_field_prior", "a shipped field prior"),
    (
        "occupancy_network",
        "imipath.model.occupancy_onnx:load_occupancy_prior",
        "a shipped occupancy prior",
    ),
):
    if _name not in LOADERS:
        LOADERS.register(_name, _loader, description=f"{_what}, or {_FILES}")
