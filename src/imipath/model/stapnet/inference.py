"""Inference: observations (numpy) in, move probabilities phi (numpy) out.

:class:`PolicyNet` wraps a trained network for the planners. It never changes torch's thread
count: the caller decides (``torch.set_num_threads(1)`` for the latency numbers in
``docs/model.md``). Backends:

- ``"torch"``: eager PyTorch under :func:`torch.inference_mode`.
- ``"jit"``: the network traced and frozen with TorchScript (higher batched throughput).
- ``"onnx"``: the network exported in memory (:func:`imipath.model.stapnet.export.onnx_bytes`) and
run
  by ONNX Runtime on one CPU execution provider (the lowest single-observation latency).
- ``"auto"``: ``"onnx"`` when ONNX Runtime is installed, otherwise ``"jit"``.
"""

from __future__ import annotations

import importlib.util
import os
import warnings
from collections.abc import Mapping
from typing import Any

import numpy as np

from imipath.errors import ConfigError
from imipath.extras import needs
from imipath.model.onnx import onnx_session
from imipath.model.stapnet.network import config_of
from imipath.model.stapnet.onnx import check_obs, softmax

with needs("train"):
    import torch
    from torch import nn

BACKENDS: tuple[str, ...] = ("auto", "torch", "jit", "onnx")
"""Names accepted by :class:`PolicyNet`."""


def onnx_available() -> bool:
    """Whether the ONNX Runtime backend can be used (it also needs ``onnx`` to export)."""
    return all(importlib.util.find_spec(m) is not None for m in ("onnxruntime", "onnx"))


class PolicyNet:
    """A trained network as a function of numpy observations.

    Args:
        model: a network with the observation contract (``config.fov``, ``config.num_actions``).
        backend: one of :data:`BACKENDS`.
        encoding: the encoding spec the network was trained with (kept for the caller).
        num_threads: threads for the ONNX Runtime session; ``torch.get_num_threads()`` when
            omitted (the torch backends always follow torch's setting).

    Raises:
        ConfigError: an unknown backend, or ``"onnx"`` without ONNX Runtime installed.
    """

    def __init__(
        self,
        model: nn.Module,
        *,
        backend: str = "torch",
        encoding: Mapping[str, Any] | None = None,
        num_threads: int | None = None,
    ) -> None:
        if backend not in BACKENDS:
            raise ConfigError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
        if backend == "auto":
            backend = "onnx" if onnx_available() else ("jit" if hasattr(torch, "jit") else "torch")
        if backend == "onnx" and not onnx_available():
            raise ConfigError(
                "backend 'onnx' needs onnxruntime and onnx (pip install \"imipath[train]\"), "
                "or use backend='torch'"
            )
        self.model = model.eval()
        self.backend = backend
        self.encoding = dict(encoding) if encoding is not None else None
        config = config_of(model)
        self.fov = config.fov
        self.num_actions = config.num_actions
        self.channels = config.in_channels
        self._jit: Any = None
        self._session: Any = None
        if backend == "jit":
            self._jit = self._trace()
        elif backend == "onnx":
            self._session = self._onnx_session(num_threads or torch.get_num_threads())

    @classmethod
    def from_checkpoint(
        cls, path: str | os.PathLike[str], *, backend: str = "torch", num_threads: int | None = None
    ) -> PolicyNet:
        """Load a checkpoint (:func:`imipath.model.stapnet.checkpoint.load_model`) and wrap it."""
        from imipath.model.stapnet.checkpoint import load_model

        model, meta = load_model(path)
        return cls(model, backend=backend, encoding=meta.encoding, num_threads=num_threads)

    def _example(self, batch: int = 1) -> torch.Tensor:
        return torch.zeros(batch, self.channels, self.fov, self.fov)

    def _trace(self) -> Any:
        # TorchScript is deprecated upstream but still the fastest torch-only option here.
        with warnings.catch_warnings(), torch.no_grad():
            warnings.simplefilter("ignore", DeprecationWarning)
            traced = torch.jit.trace(self.model, self._example(2))
            return torch.jit.freeze(traced.eval())

    def _onnx_session(self, num_threads: int) -> Any:
        from imipath.model.stapnet.export import onnx_bytes

        return onnx_session(onnx_bytes(self.model), num_threads)

    def _check(self, obs: np.ndarray, ndim: int) -> np.ndarray:
        return check_obs(obs, self.channels, self.fov, ndim)

    def _logits(self, arr: np.ndarray) -> np.ndarray:
        if self._session is not None:
            return self._session.run(None, {"obs": arr})[0]
        net = self._jit if self._jit is not None else self.model
        with torch.inference_mode():
            return net(torch.from_numpy(arr)).numpy()

    def predict_logits(self, obs: np.ndarray) -> np.ndarray:
        """``(B, 4, W, W)`` float32 observations -> ``(B, A)`` float32 logits.

        Raises:
            QueryError: when the observations do not have that shape.
        """
        arr = self._check(obs, 4)
        if arr.shape[0] == 0:
            return np.zeros((0, self.num_actions), dtype=np.float32)
        return self._logits(arr)

    def predict_proba(self, obs: np.ndarray) -> np.ndarray:
        """``(B, 4, W, W)`` float32 observations -> ``(B, A)`` float32 probabilities phi.

        Each row sums to 1; columns follow :data:`imipath.grid.moves.MOVES` (then STOP).

        Raises:
            QueryError: when the observations do not have that shape.
        """
        return softmax(self.predict_logits(obs))

    def predict_one(self, obs: np.ndarray) -> np.ndarray:
        """One ``(4, W, W)`` observation -> ``(A,)`` float32 probabilities.

        Raises:
            QueryError: when the observation does not have that shape.
        """
        arr = self._check(obs, 3)
        return softmax(self._logits(arr[None]))[0]
