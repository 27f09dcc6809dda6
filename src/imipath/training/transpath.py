"""Training a TransPath network (CF or PPM) on a per-pixel dataset, resumably, on CPU.

Loss: mean squared error between the network's map and the exact target
(:mod:`imipath.data.transpath`) over the free cells of the map (TransPath's MSE; blocked cells
are never searched). AdamW, linear warm-up then cosine decay over ``steps``; batch ``b`` of step
``s`` is drawn, with one of the 8 symmetries of the square applied to the whole batch (octile
costs are invariant under them), from ``SeedSequence([seed, s])``, so the saved step is the whole
random state. Every ``val_every`` steps the validation loss is measured and the best weights
kept; the state (:mod:`imipath.training.state`) is written then, atomically, and a rerun of the
same call resumes from it. The result is the best weights, saved as a checkpoint with its ONNX
export and a ``.json`` training record.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from imipath.errors import ConfigError
from imipath.extras import needs
from imipath.files import file_sha256, write_json
from imipath.model.transpath.network import (
    TransPathConfig,
    TransPathNet,
    count_flops,
    export_onnx,
    parameter_count,
    save_checkpoint,
)
from imipath.training.state import STATE_FILE, load_state, save_state

with needs("train"):
    import torch


@dataclass(frozen=True, kw_only=True)
class TransPathTrainConfig:
    """Optimisation settings (see the module docstring)."""

    steps: int = 10000
    batch: int = 32
    lr: float = 2e-3
    weight_decay: float = 1e-4
    warmup: int = 200
    val_every: int = 500
    seed: int = 0
    threads: int = 1

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return asdict(self)


def _inputs(data: dict[str, np.ndarray], idx: np.ndarray, kind: str) -> tuple[Any, Any, Any]:
    """``(x (B, C, 64, 64), target (B, 1, 64, 64), free mask (B, 1, 64, 64))`` tensors."""
    grids = data["grids"][idx]
    b, h, w = grids.shape
    channels = 2 if kind == "cf" else 3
    x = np.zeros((b, channels, h, w), dtype=np.float32)
    x[:, 0] = grids
    rows = np.arange(b)
    x[rows, 1, data["goals"][idx, 0], data["goals"][idx, 1]] = 1.0
    if channels == 3:
        x[rows, 2, data["starts"][idx, 0], data["starts"][idx, 1]] = 1.0
    y = data[kind][idx].astype(np.float32)[:, None]
    mask = (~grids)[:, None].astype(np.float32)
    return torch.from_numpy(x), torch.from_numpy(y), torch.from_numpy(mask)


def _symmetry(tensors: tuple[Any, ...], k: int) -> tuple[Any, ...]:
    """Symmetry ``k`` (0..7) of the square on ``(B, C, H, W)`` tensors: ``k % 4`` quarter turns,
    then a transpose when ``k >= 4``."""
    out = tuple(torch.rot90(t, k % 4, dims=(2, 3)) for t in tensors)
    return tuple(t.transpose(2, 3) for t in out) if k >= 4 else out


def _masked_mse(pred: Any, y: Any, mask: Any) -> Any:
    return ((pred - y) ** 2 * mask).sum() / mask.sum().clamp(min=1.0)


def validation_loss(model: TransPathNet, data: dict[str, np.ndarray], kind: str) -> float:
    """The masked MSE over a whole split, batches of 100."""
    model.eval()
    total, weight = 0.0, 0.0
    with torch.no_grad():
        for lo in range(0, len(data["grids"]), 100):
            idx = np.arange(lo, min(lo + 100, len(data["grids"])))
            x, y, mask = _inputs(data, idx, kind)
            total += float(((model(x) - y) ** 2 * mask).sum())
            weight += float(mask.sum())
    model.train()
    return total / max(weight, 1.0)


def train(
    dataset: str | Path,
    run: str | Path,
    model_config: TransPathConfig,
    config: TransPathTrainConfig,
    *,
    out: str | Path,
    progress: bool = True,
    record: dict[str, Any] | None = None,
    until: int | None = None,
) -> Path | None:
    """Train (or resume) a network; write ``out`` (``.safetensors``), its ``.onnx`` and ``.json``.

    Args:
        dataset: a folder of :func:`imipath.data.transpath.generate`.
        run: the run folder (resumable state, ``log.jsonl``).
        model_config: the network (its ``kind`` picks the target).
        config: the optimisation settings.
        out: the checkpoint path.
        progress: a tqdm bar on stderr.
        record: extra entries for the ``.json`` record (the command, the dataset manifest).
        until: stop after this step with the state saved (a time-boxed chunk of the run).

    Returns:
        The checkpoint path, or ``None`` when ``until`` stopped the run before its end.

    Raises:
        ConfigError: the run folder holds a run of another config.
    """
    from tqdm import tqdm

    from imipath.data.transpath import load_split

    torch.set_num_threads(config.threads)
    kind = model_config.kind
    train_data, val_data = load_split(dataset, "train"), load_split(dataset, "val")
    folder = Path(run)
    folder.mkdir(parents=True, exist_ok=True)
    torch.manual_seed(config.seed)
    model = TransPathNet(model_config)
    opt = torch.optim.AdamW(model.parameters(), lr=config.lr, weight_decay=config.weight_decay)
    info: dict[str, Any] = {"step": 0, "history": [], "best_val": math.inf, "seconds": 0.0}
    best = {k: v.clone() for k, v in model.state_dict().items()}
    state_path = folder / STATE_FILE
    if state_path.is_file():
        best, info = load_state(state_path, model=model, optimizer=opt)
    wanted = {"model": model_config.to_dict(), "train": config.to_dict()}
    if info.setdefault("config", wanted) != wanted:
        raise ConfigError(f"{folder} holds a run of another config; use a new run folder")
    n = len(train_data["grids"])
    bar = tqdm(
        total=config.steps, initial=info["step"], desc=f"train {kind}", disable=not progress,
        file=sys.stderr, unit="step",
    )  # fmt: skip
    t0 = time.perf_counter() - info["seconds"]
    running = 0.0
    last = config.steps if until is None else min(config.steps, until)
    for step in range(info["step"], last):
        rng = np.random.default_rng(np.random.SeedSequence([config.seed, step]))
        idx = rng.integers(n, size=config.batch)
        x, y, mask = _symmetry(_inputs(train_data, idx, kind), int(rng.integers(8)))
        scale = min(1.0, (step + 1) / config.warmup)
        scale *= 0.5 * (1.0 + math.cos(math.pi * step / config.steps))
        for group in opt.param_groups:
            group["lr"] = config.lr * scale
        loss = _masked_mse(model(x), y, mask)
        opt.zero_grad()
        loss.backward()
        opt.step()
        running += float(loss.detach())
        bar.update(1)
        done = step + 1
        if done % config.val_every == 0 or done in (config.steps, last):
            val = validation_loss(model, val_data, kind)
            entry = {
                "step": done,
                "train_loss": running / config.val_every,
                "val_loss": val,
                "seconds": round(time.perf_counter() - t0, 1),
            }
            running = 0.0
            info["history"].append(entry)
            if val < info["best_val"]:
                info["best_val"] = val
                best = {k: v.detach().clone() for k, v in model.state_dict().items()}
            info["step"], info["seconds"] = done, entry["seconds"]
            save_state(state_path, model=model, best=best, optimizer=opt, info=info)
            with (folder / "log.jsonl").open("a") as fh:
                fh.write(json.dumps(entry) + "\n")
            bar.set_postfix(val=f"{val:.5f}")
    bar.close()
    if last < config.steps:
        return None
    model.load_state_dict(best)
    model.eval()
    training = {
        "dataset": str(dataset),
        "config": wanted,
        "best_val_mse": info["best_val"],
        "train_seconds": info["seconds"],
        "threads": config.threads,
    }
    dest = save_checkpoint(out, model, training)
    onnx_file = export_onnx(dest)
    full = {
        **training,
        **(record or {}),
        "parameters": parameter_count(model),
        "flops_64x64": count_flops(model, 64),
        "sha256": file_sha256(dest),
        "onnx_sha256": file_sha256(onnx_file),
        "history": info["history"],
    }
    write_json(dest.with_suffix(".json"), full)
    return dest


__all__ = ["TransPathTrainConfig", "train", "validation_loss"]
