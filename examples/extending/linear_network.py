"""A move-prior network added from outside the package: one linear layer over the window.

The network and its export (torch), the prior that plans with the export (ONNX Runtime, no
torch), and the line that registers the network kind; from then on a model file of that kind is a
value of the ``model`` option of every move-prior planner.
"""

import json
from pathlib import Path

import numpy as np
import onnx
import torch
from torch import nn

from imipath.model import Network, register_network
from imipath.model.onnx import open_session
from imipath.model.registry import KIND_KEY, META_KEY
from imipath.model.stapnet.onnx import check_obs, softmax
from imipath.observe.encode import ObservationEncoder

KIND = "linear"
"""The network kind its files record (the metadata entry ``imipath_kind``)."""


class LinearNet(nn.Module):
    """(B, 4, W, W) float32 observations -> (B, 8) move logits."""

    def __init__(self, fov: int = 11) -> None:
        super().__init__()
        self.fov = fov
        self.linear = nn.Linear(4 * fov * fov, 8)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.linear(obs.flatten(1))


def export(net: LinearNet, path: Path) -> Path:
    """Write ``net`` as ONNX (input ``obs``, output ``logits``) with its kind and description."""
    obs = torch.zeros(1, 4, net.fov, net.fov)
    axes = {"obs": {0: "batch"}, "logits": {0: "batch"}}
    torch.onnx.export(net.eval(), (obs,), str(path), input_names=["obs"], output_names=["logits"],
                      dynamic_axes=axes, dynamo=False)  # fmt: skip
    graph = onnx.load(str(path))
    graph.metadata_props.add(key=KIND_KEY, value=KIND)
    graph.metadata_props.add(key=META_KEY, value=json.dumps({"fov": net.fov}))
    onnx.save(graph, str(path))
    return path


class LinearPrior:
    """An export of :class:`LinearNet` as a move prior (``encoder``, ``probs``)."""

    def __init__(self, path: Path) -> None:
        self.session = open_session(path)
        meta = json.loads(self.session.get_modelmeta().custom_metadata_map[META_KEY])
        self.encoder = ObservationEncoder(fov=meta["fov"])

    def probs(self, obs: np.ndarray) -> np.ndarray:
        """(B, 8) float32 move probabilities for (B, 4, W, W) observations."""
        arr = check_obs(obs, 4, self.encoder.fov)
        return softmax(self.session.run(None, {"obs": arr})[0])


register_network(Network(KIND, {"move": (LinearPrior, None)}))  # ONNX exports only
