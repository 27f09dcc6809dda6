"""Validation: loss and accuracy on held-out samples, and closed-loop success on held-out maps.

Metrics:

- ``val_loss``: cross-entropy against the run's target kind, no augmentation.
- ``val_accuracy``: share of samples whose argmax move is one of the optimal moves (the mask);
  a sample without a mask counts the expert move.
- ``val_top1``: share whose argmax equals the expert's move.
- ``rollout_sr`` (closed loop): share of held-out validation maps on which the ``stapnet``
  decision rule, run under the same view and memory as the benchmark, reaches the goal within
  ``H * W`` moves; ``rollout_ratio``: mean path length over the optimal length on those solved.
  The caller passes that episode (a :data:`~imipath.training.episodes.LearnerEpisode`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from imipath.extras import needs
from imipath.prior import Prior
from imipath.search.dijkstra import distance_field
from imipath.training.episodes import LearnerEpisode
from imipath.training.samples import SampleArrays

with needs("train"):
    import torch
    from torch import nn


def soft_cross_entropy(logits: torch.Tensor, pi: torch.Tensor) -> torch.Tensor:
    """Mean over the batch of ``-sum_a pi(a) log softmax(logits)(a)``; ``(B, A)`` inputs."""
    return -(pi * torch.log_softmax(logits, dim=1)).sum(dim=1).mean()


@dataclass(frozen=True, kw_only=True)
class SampleMetrics:
    """Validation metrics on samples (see the module docstring)."""

    loss: float
    accuracy: float
    top1: float
    samples: int


def evaluate_samples(
    model: nn.Module, data: SampleArrays, *, target: str, batch_size: int = 2048
) -> SampleMetrics:
    """Loss, accuracy (argmax optimal) and top-1 (argmax = expert) of ``model`` on ``data``."""
    model.eval()
    n = len(data)
    loss = acc = top1 = 0.0
    with torch.no_grad():
        for lo in range(0, n, batch_size):
            index = np.arange(lo, min(lo + batch_size, n))
            obs, pi, moves, optimal = data.decode(index, target=target)
            logits = model(torch.from_numpy(obs))
            b = len(index)
            loss += float(soft_cross_entropy(logits, torch.from_numpy(pi))) * b
            best = logits.argmax(dim=1).numpy()
            has = optimal.any(axis=1)
            hit = np.where(has, optimal[np.arange(b), best], best == moves)
            acc += float(hit.sum())
            top1 += float((best == moves).sum())
    return SampleMetrics(loss=loss / n, accuracy=acc / n, top1=top1 / n, samples=n)


def closed_loop(
    prior: Prior,
    instances: list[tuple[np.ndarray, tuple[int, int], tuple[int, int]]],
    *,
    episode: LearnerEpisode,
    memory: str = "none",
) -> dict[str, Any]:
    """Run the learner's planner on ``instances`` ``(grid, start, goal)``.

    Args:
        prior: the learner.
        instances: the held-out queries.
        episode: runs one closed-loop episode (e.g.
            :func:`imipath.planners.stapnet.learner_episode`, the ``stapnet`` decision rule).
        memory: the knowledge mode.

    Returns:
        ``{"rollout_sr", "rollout_ratio", "rollouts"}``.
    """
    solved = 0
    ratios = []
    for grid, start, goal in instances:
        result = episode(prior, grid, start, goal, memory=memory)
        if result.solved:
            solved += 1
            best = float(distance_field(grid, goal)[start])
            ratios.append(result.length / best if best > 0 else 1.0)
    count = max(len(instances), 1)
    return {
        "rollout_sr": solved / count,
        "rollout_ratio": float(np.mean(ratios)) if ratios else float("nan"),
        "rollouts": len(instances),
    }


def validation_instances(
    manifest: dict[str, Any], map_table: np.ndarray, count: int
) -> list[tuple[np.ndarray, tuple[int, int], tuple[int, int]]]:
    """Rebuild the first ``count`` validation maps of a generated dataset with their queries.

    Returns an empty list for datasets not made by :func:`imipath.data.generate.generate_dataset`.
    """
    from imipath.data.generate import GenerateConfig, instance_of_map

    if count <= 0 or "samples" not in manifest.get("config", {}):
        return []
    config = GenerateConfig.from_dict(manifest["config"])
    out = []
    for row in map_table[:count]:
        inst = instance_of_map(config, int(row[0]))
        out.append((inst.grid, inst.start, inst.goal))
    return out


__all__ = [
    "SampleMetrics",
    "closed_loop",
    "evaluate_samples",
    "soft_cross_entropy",
    "validation_instances",
]
