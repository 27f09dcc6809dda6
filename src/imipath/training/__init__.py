"""Training decision priors: config, data in memory, the loop, resume, DAgger.

Typical use::

    from imipath.training import TrainConfig, train

    result = train("runs/data", "runs/stapnet", TrainConfig(epochs=10, dagger_rounds=2))
    print(result.model_path, result.metrics["val_accuracy"])

The command line is ``imipath train --data DIR --out RUN``; ``docs/training.md`` has the recipe
of the shipped model.
"""

from imipath.training.config import TrainConfig
from imipath.training.trainer import EpochMetrics, TrainResult, train

__all__ = ["EpochMetrics", "TrainConfig", "TrainResult", "train"]
