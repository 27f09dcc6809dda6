"""Training the 9-action STAPNet of dynamic scenes (moves + STOP) on the space-time expert.

Cross-entropy to the expert's action (:mod:`imipath.data.dynamic`), AdamW, a cosine learning
rate, validation on held-out scenes (every sample of a scene goes to the same side), and the best
epoch by validation loss kept. Resumable: ``RUN/state.safetensors`` (the shared format of
:mod:`imipath.training.state`) is rewritten after every epoch, and every epoch's shuffling comes
from ``SeedSequence([seed, epoch])``, so a rerun on the same folder continues where it stopped.
The result is ``RUN/model.safetensors`` (:func:`imipath.model.save_model`), with the validation
accuracy overall and on STOP labels in its metrics.
"""

from __future__ import annotations

import logging
import math
import os
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from imipath.data.dynamic import load_demonstrations
from imipath.extras import needs
from imipath.files import write_json
from imipath.grid.moves import STOP
from imipath.model.stapnet.checkpoint import CheckpointMeta, save_model
from imipath.model.stapnet.config import named_config
from imipath.model.stapnet.variants import build_model
from imipath.training.state import STATE_FILE, load_state, save_state
from imipath.training.validate import soft_cross_entropy

with needs("train"):
    import torch

logger = logging.getLogger(__name__)


@dataclass(frozen=True, kw_only=True)
class DynamicTrainConfig:
    """Options of :func:`train_dynamic`.

    Attributes:
        model_config: a named STAPNet config (``"default"``), built with ``num_actions=9``.
        epochs: passes over the training samples.
        batch_size: samples per step.
        lr: peak AdamW learning rate (cosine to 5% of it).
        weight_decay: AdamW weight decay.
        val_fraction: fraction of the scenes held out for validation.
        seed: shuffling, split and initialisation seed.
    """

    model_config: str = "default"
    epochs: int = 6
    batch_size: int = 256
    lr: float = 2e-3
    weight_decay: float = 1e-4
    val_fraction: float = 0.1
    seed: int = 0


def _split(scene: np.ndarray, fraction: float, seed: int) -> np.ndarray:
    """Boolean mask of the validation samples: whole scenes, drawn with ``seed``."""
    ids = np.unique(scene)
    rng = np.random.default_rng(seed)
    held = rng.choice(ids, size=max(1, int(round(fraction * len(ids)))), replace=False)
    return np.isin(scene, held)


def _evaluate(model: torch.nn.Module, obs: np.ndarray, actions: np.ndarray) -> dict[str, float]:
    """Validation loss, accuracy, and accuracy on the STOP labels."""
    model.eval()
    with torch.no_grad():
        logits = torch.cat(
            [model(torch.from_numpy(obs[i : i + 1024])) for i in range(0, len(obs), 1024)]
        )
    target = torch.from_numpy(actions)
    loss = float(torch.nn.functional.cross_entropy(logits, target))
    pred = logits.argmax(dim=1).numpy()
    stop = actions == STOP
    return {
        "loss": loss,
        "accuracy": float((pred == actions).mean()),
        "stop_recall": float((pred[stop] == STOP).mean()) if stop.any() else math.nan,
        "stop_labels": int(stop.sum()),
    }


def train_dynamic(
    data: str | os.PathLike[str], run: str | os.PathLike[str], config: DynamicTrainConfig
) -> Path:
    """Train (or resume) a 9-action model on a demonstrations file; returns the model path.

    Raises:
        DatasetError: an unreadable demonstrations file.
    """
    arrays, meta = load_demonstrations(data)
    out = Path(run)
    out.mkdir(parents=True, exist_ok=True)
    torch.manual_seed(config.seed)
    model = build_model("stapnet", named_config(config.model_config, num_actions=STOP + 1))
    optimizer = torch.optim.AdamW(
        model.parameters(), lr=config.lr, weight_decay=config.weight_decay
    )
    val = _split(arrays["scene"], config.val_fraction, config.seed)
    train_obs, train_act = arrays["obs"][~val], arrays["actions"][~val]
    val_obs, val_act = arrays["obs"][val], arrays["actions"][val]
    history: list[dict[str, Any]] = []
    best: dict[str, torch.Tensor] = {k: v.clone() for k, v in model.state_dict().items()}
    best_loss, seconds = math.inf, 0.0
    if (out / STATE_FILE).is_file():
        best, info = load_state(out / STATE_FILE, model=model, optimizer=optimizer)
        history, best_loss, seconds = info["history"], info["best_loss"], info["seconds"]
        logger.info("resuming after epoch %d", len(history))
    steps = math.ceil(len(train_obs) / config.batch_size)
    for epoch in range(len(history), config.epochs):
        t0 = time.perf_counter()
        order = np.random.default_rng(np.random.SeedSequence([config.seed, epoch])).permutation(
            len(train_obs)
        )
        model.train()
        loss_sum = 0.0
        for i in range(steps):
            index = np.sort(order[i * config.batch_size : (i + 1) * config.batch_size])
            progress = (epoch * steps + i) / (config.epochs * steps)
            lr = config.lr * (0.05 + 0.95 * 0.5 * (1.0 + math.cos(math.pi * progress)))
            for group in optimizer.param_groups:
                group["lr"] = lr
            logits = model(torch.from_numpy(train_obs[index]))
            target = torch.nn.functional.one_hot(
                torch.from_numpy(train_act[index]), STOP + 1
            ).float()
            loss = soft_cross_entropy(logits, target)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            loss_sum += float(loss.detach()) * len(index)
        metrics = _evaluate(model, val_obs, val_act)
        seconds += time.perf_counter() - t0
        history.append({"epoch": epoch + 1, "train_loss": loss_sum / len(train_obs), **metrics})
        logger.info("epoch %d: %s", epoch + 1, history[-1])
        if metrics["loss"] < best_loss:
            best_loss = metrics["loss"]
            best = {k: v.detach().clone() for k, v in model.state_dict().items()}
        save_state(
            out / STATE_FILE,
            model=model,
            best=best,
            optimizer=optimizer,
            info={"history": history, "best_loss": best_loss, "seconds": seconds},
        )
    model.load_state_dict(best)
    final = _evaluate(model, val_obs, val_act)
    summary = {
        "history": history,
        "validation": final,
        "train_samples": int(len(train_obs)),
        "val_samples": int(len(val_obs)),
        "train_seconds": seconds,
        "threads": torch.get_num_threads(),
    }
    write_json(out / "metrics.json", summary, indent=1)
    path = out / "model.safetensors"
    save_model(
        path,
        model,
        CheckpointMeta(
            encoding=meta["encoding"],
            training={"data": meta, "config": asdict(config)},
            metrics=summary,
        ),
    )
    return path
