"""Resumable training state: one safetensors file (tensors) with a JSON description (no pickle).

``RUN/state.safetensors`` holds, as tensors, the current weights (``model.*``), the best weights
of the current stage (``best.*``) and the AdamW moments and step counts (``optim.<i>.<key>``);
its safetensors metadata holds, under ``"imipath_state"``, a JSON object with the stage, the
epochs completed in it, the early-stopping bookkeeping, the optimizer's param groups, the history
and the resolved config. Random streams are not stored as bytes: every epoch draws its shuffling
and augmentation from ``SeedSequence([seed, stage, epoch])`` (and torch's dropout stream from a
seed derived the same way), so the saved ``(stage, epoch)`` is the whole random state. Written
atomically after every epoch.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from imipath.errors import CheckpointError
from imipath.extras import needs
from imipath.files import atomic_write

with needs("train"):
    import torch
    from safetensors.torch import load as st_load
    from safetensors.torch import save as st_save
    from torch import nn

STATE_FILE = "state.safetensors"
STATE_KEY = "imipath_state"
STATE_FORMAT = 1


def _flat(prefix: str, tensors: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    return {f"{prefix}.{k}": v.detach().cpu().contiguous().clone() for k, v in tensors.items()}


def save_state(
    path: str | os.PathLike[str],
    *,
    model: nn.Module,
    best: dict[str, torch.Tensor],
    optimizer: torch.optim.Optimizer,
    info: dict[str, Any],
) -> None:
    """Write the resumable state (see the module docstring)."""
    tensors = _flat("model", model.state_dict())
    tensors.update(_flat("best", best))
    opt = optimizer.state_dict()
    for index, slots in opt["state"].items():
        for key, value in slots.items():
            t = value if isinstance(value, torch.Tensor) else torch.tensor(float(value))
            tensors[f"optim.{index}.{key}"] = t.detach().cpu().reshape(-1).clone()
    meta = {
        "format": STATE_FORMAT,
        "param_groups": opt["param_groups"],
        "optim_shapes": {
            f"{i}.{k}": list(v.shape) if isinstance(v, torch.Tensor) else []
            for i, slots in opt["state"].items()
            for k, v in slots.items()
        },
        **info,
    }
    data = st_save(tensors, metadata={STATE_KEY: json.dumps(meta, allow_nan=True)})
    with atomic_write(path, "wb") as fh:
        fh.write(data)


def load_state(
    path: str | os.PathLike[str], *, model: nn.Module, optimizer: torch.optim.Optimizer
) -> tuple[dict[str, torch.Tensor], dict[str, Any]]:
    """Restore ``model`` and ``optimizer`` in place.

    Returns:
        ``(best weights, info)``.

    Raises:
        CheckpointError: a missing, corrupt or foreign state file.
    """
    p = Path(path)
    try:
        raw = p.read_bytes()
        tensors = st_load(raw)
        header_len = int.from_bytes(raw[:8], "little")
        header = json.loads(raw[8 : 8 + header_len])
        meta = json.loads(header["__metadata__"][STATE_KEY])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise CheckpointError(f"{p}: unreadable training state ({exc}); restart the run") from None
    except Exception as exc:  # safetensors' own error type on bad bytes
        raise CheckpointError(f"{p}: corrupt training state ({exc}); restart the run") from None
    if meta.get("format") != STATE_FORMAT:
        raise CheckpointError(f"{p}: training state format {meta.get('format')!r} unknown")
    weights = {k[6:]: v for k, v in tensors.items() if k.startswith("model.")}
    best = {k[5:]: v for k, v in tensors.items() if k.startswith("best.")}
    try:
        model.load_state_dict(weights, strict=True)
    except RuntimeError as exc:
        raise CheckpointError(f"{p}: state does not fit the network: {exc}") from None
    state: dict[int, dict[str, torch.Tensor]] = {}
    for key, value in tensors.items():
        if not key.startswith("optim."):
            continue
        _, index, slot = key.split(".", 2)
        shape = meta["optim_shapes"][f"{index}.{slot}"]
        state.setdefault(int(index), {})[slot] = value.reshape(shape)
    optimizer.load_state_dict({"state": state, "param_groups": meta["param_groups"]})
    return best, meta


__all__ = ["STATE_FILE", "load_state", "save_state"]
