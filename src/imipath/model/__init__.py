"""Learned decision priors: STAPNet, the ablation variants, checkpoints and inference.

This is the only package of imipath that imports torch (and safetensors). ONNX Runtime
(``onnxruntime``, ``onnx``) gives the fastest CPU inference backend; without it the TorchScript
backend is used.

Typical use::

    from imipath.model import PolicyNet
    net = PolicyNet.from_checkpoint("stapnet.safetensors")
    phi = net.predict_one(obs)  # obs: (4, 11, 11) float32 -> (8,) probabilities
"""

from imipath.model.checkpoint import (
    CheckpointMeta,
    load_model,
    save_model,
    weights_sha256,
)
from imipath.model.config import CONFIG_NAMES, STAPNetConfig, named_config
from imipath.model.inference import BACKENDS, PolicyNet, onnx_available, softmax
from imipath.model.stapnet import STAPNet, count_flops, count_parameters
from imipath.model.variants import ARCH_NAMES, build_model

__all__ = [
    "ARCH_NAMES",
    "BACKENDS",
    "CONFIG_NAMES",
    "CheckpointMeta",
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
