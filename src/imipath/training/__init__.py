"""Training decision priors: config, data in memory, the loop, resume, DAgger.

Typical use::

    from imipath.planners.stapnet import learner_episode
    from imipath.training import TrainConfig, train

    config = TrainConfig(epochs=10, dagger_rounds=2)
    result = train("runs/data", "runs/stapnet", config, episode=learner_episode)
    print(result.model_path, result.metrics["val_accuracy"])

``episode`` is the learner's planner in closed loop (the DAgger rollouts and the closed-loop
validation run it); this package takes it from the caller and imports no planner. The command
line is ``imipath train --data DIR --out RUN``; ``docs/training.md`` has the recipe
of the shipped model. Training needs torch (``imipath[train]``); the names below are imported
on first use, so :mod:`imipath.training.config` reads without it.
"""

from typing import TYPE_CHECKING

from imipath.extras import lazy_exports

if TYPE_CHECKING:
    from imipath.training.config import TrainConfig
    from imipath.training.trainer import EpochMetrics, TrainResult, train

_EXPORTS: dict[str, str] = {
    "EpochMetrics": "trainer",
    "TrainConfig": "config",
    "TrainResult": "trainer",
    "train": "trainer",
}
"""public name -> the submodule of :mod:`imipath.training` that defines it."""

__all__ = [
    "EpochMetrics",
    "TrainConfig",
    "TrainResult",
    "train",
]


__getattr__ = lazy_exports(__name__, _EXPORTS)
