"""Train an OccNet (:mod:`imipath.model.dense.occnet`) on occupancy samples
(:mod:`imipath.data.occupancy`) and calibrate it.

The loss is a weighted per-cell binary cross-entropy against the true map at the unknown cells
of each seen map: weight 1 within ``band`` cells (Chebyshev) of a seen cell, where the search
asks first, and ``far_weight`` beyond. AdamW, cosine schedule, resumable epoch by epoch.

Calibration: a temperature ``T`` and a bias ``b`` (``p = sigmoid(logit / T + b)``, Platt
scaling; :func:`fit_temperature` alone left ECE 0.025 on the shipped model's calibration cells)
fitted by likelihood on validation samples, then the expected calibration error
(:func:`calibration`) and a reliability diagram on the same cells.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F

from imipath.data.occupancy import OccupancySamples
from imipath.files import atomic_write
from imipath.model.dense.occnet import OccNet, OccNetConfig, save_occnet
from imipath.training.config import DenseTrainConfig

STATE_FILE = "state.safetensors"
"""The last finished epoch's model in a run folder (training resumes from it)."""


@dataclass(frozen=True, kw_only=True)
class OccTrainConfig(DenseTrainConfig):
    """Hyperparameters of an OccNet run.

    Attributes:
        band: cells within this Chebyshev distance of a seen cell weigh 1.
        far_weight: the weight of the unknown cells beyond the band.
        width: the network's width.
        seed: torch seed.
        num_threads: torch threads.
    """

    band: int = 4
    far_weight: float = 0.2
    width: int = 32
    seed: int = 0
    num_threads: int = 1


def cell_weights(features: torch.Tensor, band: int, far_weight: float) -> torch.Tensor:
    """``(B, H, W)`` loss weights: 0 on seen cells, 1 on unknown cells within ``band`` of a seen
    cell, ``far_weight`` on the other unknown cells (module docstring)."""
    unknown = features[:, 2]
    seen = (1.0 - unknown)[:, None]
    near = F.max_pool2d(seen, 2 * band + 1, stride=1, padding=band)[:, 0] > 0
    return unknown * torch.where(near, 1.0, far_weight)


def _tensors(s: OccupancySamples, idx: np.ndarray) -> tuple[torch.Tensor, torch.Tensor]:
    x = torch.from_numpy(s.features[idx].astype(np.float32))
    y = torch.from_numpy(s.truth[idx].astype(np.float32))
    return x, y


def evaluate(net: OccNet, s: OccupancySamples, cfg: OccTrainConfig) -> float:
    """Mean weighted BCE over ``s``."""
    total, weight = 0.0, 0.0
    with torch.no_grad():
        for a in range(0, len(s), 64):
            x, y = _tensors(s, np.arange(a, min(a + 64, len(s))))
            w = cell_weights(x, cfg.band, cfg.far_weight)
            loss = F.binary_cross_entropy_with_logits(net(x)[:, 0], y, weight=w, reduction="sum")
            total += float(loss)
            weight += float(w.sum())
    return total / max(weight, 1.0)


def train_occnet(
    train: OccupancySamples,
    val: OccupancySamples,
    run: Path,
    cfg: OccTrainConfig,
    *,
    record: dict[str, Any],
    log: Any = print,
    init: OccNet | None = None,
) -> OccNet:
    """Train (resuming from ``run/STATE_FILE``; a fresh run starts from ``init``'s weights when
    given); returns the last epoch's network."""
    torch.set_num_threads(cfg.num_threads)
    torch.manual_seed(cfg.seed)
    run.mkdir(parents=True, exist_ok=True)
    net = OccNet(OccNetConfig(width=cfg.width))
    if init is not None:
        net.load_state_dict(init.state_dict())
    opt = torch.optim.AdamW(net.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    steps = cfg.epochs * ((len(train) + cfg.batch_size - 1) // cfg.batch_size)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=max(steps, 1))
    history_file = run / "history.json"
    history: list[dict[str, float]] = (
        json.loads(history_file.read_text()) if history_file.is_file() else []
    )
    if history and (run / STATE_FILE).is_file():
        from safetensors.torch import load_file

        net.load_state_dict(load_file(str(run / STATE_FILE)))
        for _ in range(len(history) * (steps // cfg.epochs)):
            sched.step()  # the schedule where the run stopped (optimizer moments restart)
    rng = np.random.default_rng(cfg.seed)
    for epoch in range(len(history), cfg.epochs):
        t0 = time.perf_counter()
        net.train()
        order = rng.permutation(len(train))
        total = 0.0
        for a in range(0, len(order), cfg.batch_size):
            x, y = _tensors(train, np.sort(order[a : a + cfg.batch_size]))
            w = cell_weights(x, cfg.band, cfg.far_weight)
            loss = F.binary_cross_entropy_with_logits(
                net(x)[:, 0], y, weight=w, reduction="sum"
            ) / w.sum().clamp(min=1.0)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            total += float(loss.detach()) * len(x)
        net.eval()
        row = {
            "epoch": epoch + 1,
            "train_loss": total / len(train),
            "val_loss": evaluate(net, val, cfg),
            "seconds": time.perf_counter() - t0,
        }
        history.append(row)
        log(json.dumps(row))
        save_occnet(run / STATE_FILE, net, {**record, "config": asdict(cfg), "history": history})
        with atomic_write(history_file, "w") as fh:
            fh.write(json.dumps(history, indent=1))
    return net


def logits_at_unknown(
    net: OccNet, s: OccupancySamples, band: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(logit, truth, near)`` flat arrays over the unknown cells of ``s`` (``near``: within
    ``band`` of a seen cell)."""
    zs, ys, ns = [], [], []
    with torch.no_grad():
        for a in range(0, len(s), 64):
            x, y = _tensors(s, np.arange(a, min(a + 64, len(s))))
            unknown = x[:, 2] > 0
            near = cell_weights(x, band, 0.0) > 0
            z = net(x)[:, 0]
            zs.append(z[unknown].numpy())
            ys.append(y[unknown].numpy() > 0.5)
            ns.append(near[unknown].numpy())
    return np.concatenate(zs), np.concatenate(ys), np.concatenate(ns)


def fit_temperature(logits: np.ndarray, truth: np.ndarray) -> float:
    """The ``T`` in ``[0.25, 4]`` of least BCE of ``sigmoid(logits / T)`` (a log-grid, refined)."""
    z = torch.from_numpy(logits.astype(np.float64))
    y = torch.from_numpy(truth.astype(np.float64))

    def nll(t: float) -> float:
        return float(F.binary_cross_entropy_with_logits(z / t, y))

    grid = np.exp(np.linspace(np.log(0.25), np.log(4.0), 41))
    best = float(min(grid, key=nll))
    fine = best * np.exp(np.linspace(-0.05, 0.05, 21))
    return float(min(fine, key=nll))


def fit_affine(logits: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    """Platt scaling: the ``(T, b)`` of least BCE of ``sigmoid(logits / T + b)`` (L-BFGS from
    ``T = 1, b = 0``)."""
    z = torch.from_numpy(logits.astype(np.float64))
    y = torch.from_numpy(truth.astype(np.float64))
    a = torch.ones((), dtype=torch.float64, requires_grad=True)
    b = torch.zeros((), dtype=torch.float64, requires_grad=True)
    opt = torch.optim.LBFGS([a, b], lr=0.5, max_iter=100)

    def closure() -> torch.Tensor:
        opt.zero_grad()
        loss = F.binary_cross_entropy_with_logits(a * z + b, y)
        loss.backward()
        return loss

    opt.step(closure)
    return 1.0 / float(a.detach()), float(b.detach())


def calibration(p: np.ndarray, truth: np.ndarray, bins: int = 15) -> dict[str, Any]:
    """Expected calibration error (equal-width bins, weighted by count), Brier score and the
    reliability table ``(mean p, frequency, count)`` per non-empty bin."""
    idx = np.minimum((p * bins).astype(int), bins - 1)
    rows = []
    ece = 0.0
    for b in range(bins):
        m = idx == b
        if m.any():
            conf, freq, n = float(p[m].mean()), float(truth[m].mean()), int(m.sum())
            rows.append((conf, freq, n))
            ece += n * abs(conf - freq)
    return {
        "ece": ece / max(len(p), 1),
        "brier": float(np.mean((p - truth) ** 2)),
        "cells": len(p),
        "bins": rows,
    }


def reliability_png(path: Path, tables: dict[str, dict[str, Any]]) -> None:
    """A reliability diagram: frequency against mean predicted p per bin, one curve per table."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.2, 4.2), dpi=110)
    ax.plot([0, 1], [0, 1], color="0.6", lw=1, ls="--", label="calibrated")
    for label, t in tables.items():
        conf = [r[0] for r in t["bins"]]
        freq = [r[1] for r in t["bins"]]
        ax.plot(conf, freq, marker="o", ms=3, label=f"{label} (ECE {t['ece']:.3f})")
    ax.set_xlabel("predicted P(blocked)")
    ax.set_ylabel("observed blocked frequency")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title("OccNet reliability, validation unknown cells", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


__all__ = [
    "OccTrainConfig",
    "calibration",
    "cell_weights",
    "evaluate",
    "fit_affine",
    "fit_temperature",
    "logits_at_unknown",
    "reliability_png",
    "train_occnet",
]
