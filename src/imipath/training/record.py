"""What a training run records of its inputs, so that a rebuild that differs says where.

A trainer is deterministic on CPU at a fixed thread count (docs/training.md), so a rebuild from
the recorded command gives the recorded weights unless its inputs differ. The record tells the
two causes apart: :func:`inputs_record` holds the SHA-256 of every sample array the run trained
and validated on (the episodes that made them run our planners, so a planner change shows
there), the versions of the libraries that computed on them and the CPU kernels torch picked
(its vector width: kernels of another width may round differently).
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from typing import Any

import numpy as np


def arrays_sha256(arrays: Mapping[str, np.ndarray]) -> str:
    """SHA-256 over the arrays, sorted by name: name, dtype, shape and C-order bytes of each."""
    digest = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        digest.update(f"{name}|{a.dtype.str}|{a.shape}|".encode())
        digest.update(a.tobytes())
    return digest.hexdigest()


def inputs_record(samples: Mapping[str, Mapping[str, np.ndarray]]) -> dict[str, Any]:
    """``{"data_sha256": {set: hash}, "versions": {library: version, "torch_cpu": kernels}}``
    for a run's sample sets (``{"train": {"features": ..., ...}, "val": ...}``)."""
    import torch

    return {
        "data_sha256": {name: arrays_sha256(arrays) for name, arrays in samples.items()},
        "versions": {
            "torch": torch.__version__,
            "numpy": np.__version__,
            "torch_cpu": torch.backends.cpu.get_cpu_capability(),
        },
    }
