"""Train a FieldNet (:mod:`imipath.model.dense.fieldnet`) on field samples
(:mod:`imipath.data.fields`): soft cross-entropy against the oracle's optimal moves at every
labelled cell, AdamW, cosine schedule; resumable epoch by epoch.

The loss of a sample is the mean over its labelled cells of ``-sum_k pi_k log phi_k``, with
``pi`` uniform over the moves that keep a shortest path on the true map (the soft target of
spec §6, at every cell). Agreement is the fraction of labelled cells whose top move is optimal.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from imipath.data.fields import FieldSamples, unpack_masks
from imipath.files import atomic_write
from imipath.model.dense.fieldnet import FieldNet, FieldNetConfig, save_fieldnet
from imipath.training.config import DenseTrainConfig

STATE_FILE = "state.pt.safetensors"
"""The resumable training state of a run folder (the last epoch's weights)."""

EPOCHS_FOLDER = "epochs"
"""Every epoch's model, ``epochs/epoch-EEE.safetensors`` (from 1), to choose one by planning."""


@dataclass(frozen=True, kw_only=True)
class FieldTrainConfig(DenseTrainConfig):
    """Hyperparameters of a FieldNet run (8 epochs by default).

    Attributes:
        seed: torch seed (initial weights, batch order).
        num_threads: torch threads.
    """

    epochs: int = 8
    seed: int = 0
    num_threads: int = 2


def soft_loss(logits: torch.Tensor, bits: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Soft cross-entropy and agreement over the labelled cells.

    Args:
        logits: ``(B, 8, H, W)``.
        bits: ``(B, H, W, 8)`` bool optimal moves (no label where none is set).

    Returns:
        ``(loss, agreement)``: scalar tensors (means over labelled cells).
    """
    target = bits.permute(0, 3, 1, 2).float()
    count = target.sum(dim=1)
    labelled = count > 0
    logp = torch.log_softmax(logits, dim=1)
    per_cell = -(target * logp).sum(dim=1) / count.clamp(min=1)
    n = labelled.sum().clamp(min=1)
    loss = (per_cell * labelled).sum() / n
    top = logits.argmax(dim=1, keepdim=True)
    hit = target.gather(1, top)[:, 0] > 0
    agreement = (hit & labelled).sum() / n
    return loss, agreement


def _batches(samples: FieldSamples, order: np.ndarray, size: int) -> Any:
    for a in range(0, len(order), size):
        idx = np.sort(order[a : a + size])
        x = torch.from_numpy(samples.features[idx].astype(np.float32))
        y = torch.from_numpy(unpack_masks(samples.masks[idx]))
        yield x, y


def evaluate(net: FieldNet, samples: FieldSamples, batch_size: int = 64) -> dict[str, float]:
    """Mean loss and agreement of ``net`` over ``samples`` (weighted by labelled cells)."""
    net.eval()
    total = agree = cells = 0.0
    with torch.inference_mode():
        for x, y in _batches(samples, np.arange(len(samples.features)), batch_size):
            loss, acc = soft_loss(net(x), y)
            n = float((y.any(dim=-1)).sum())
            total += float(loss) * n
            agree += float(acc) * n
            cells += n
    return {"loss": total / max(cells, 1.0), "agreement": agree / max(cells, 1.0)}


def train_fieldnet(
    train: FieldSamples,
    val: FieldSamples,
    out: str | Path,
    config: FieldTrainConfig,
    net_config: FieldNetConfig | None = None,
    *,
    record: dict[str, Any] | None = None,
    log: Callable[[str], None] = print,
) -> Path:
    """Train (or resume) a FieldNet into ``out/``; the best-validation model is
    ``out/model.safetensors`` and every epoch's is in ``out/epochs/``. Returns the first's path.

    ``out/history.json`` holds every epoch's losses; ``record`` joins the model's header.
    """
    from safetensors.torch import load_file, save_file

    root = Path(out)
    (root / EPOCHS_FOLDER).mkdir(parents=True, exist_ok=True)
    torch.manual_seed(config.seed)
    torch.set_num_threads(config.num_threads)
    net = FieldNet(net_config)
    opt = torch.optim.AdamW(net.parameters(), lr=config.lr, weight_decay=config.weight_decay)
    per_epoch = -(-len(train.features) // config.batch_size)
    steps = config.epochs * per_epoch
    history: list[dict[str, float]] = []
    state = root / STATE_FILE
    if state.is_file():  # the last epoch's weights; AdamW's moments start again
        tensors = load_file(str(state))
        net.load_state_dict({k[4:]: v for k, v in tensors.items() if k.startswith("net.")})
        history = json.loads((root / "history.json").read_text())
    rng = np.random.default_rng(config.seed)
    orders = [rng.permutation(len(train.features)) for _ in range(config.epochs)]
    for epoch in range(len(history), config.epochs):
        t0 = time.perf_counter()
        net.train()
        losses = []
        for i, (x, y) in enumerate(_batches(train, orders[epoch], config.batch_size)):
            step = epoch * per_epoch + i
            for group in opt.param_groups:  # cosine from lr to 0 over the run
                group["lr"] = config.lr * 0.5 * (1 + np.cos(np.pi * step / steps))
            loss, _ = soft_loss(net(x), y)
            opt.zero_grad()
            loss.backward()
            opt.step()
            losses.append(loss.item())
        metrics = evaluate(net, val)
        row = {
            "epoch": epoch + 1,
            "train_loss": float(np.mean(losses)),
            "val_loss": metrics["loss"],
            "val_agreement": metrics["agreement"],
            "seconds": time.perf_counter() - t0,
        }
        history.append(row)
        log(json.dumps(row))
        best = min(h["val_loss"] for h in history)
        info = {**(record or {}), "train": asdict(config), "history": history}
        save_fieldnet(root / EPOCHS_FOLDER / f"epoch-{epoch + 1:03d}.safetensors", net, info)
        if row["val_loss"] <= best:
            save_fieldnet(root / "model.safetensors", net, info)
        tmp = state.with_suffix(".tmp")
        save_file({f"net.{k}": v for k, v in net.state_dict().items()}, str(tmp))
        tmp.replace(state)
        with atomic_write(root / "history.json", "w") as fh:
            fh.write(json.dumps(history, indent=1))
    return root / "model.safetensors"


__all__ = ["FieldTrainConfig", "evaluate", "soft_loss", "train_fieldnet"]
