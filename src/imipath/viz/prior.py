"""The decision prior phi along an executed path, as the agent saw it there."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from imipath.grid.core import Cell
from imipath.observe.window import crop_window
from imipath.prior import Prior


def prior_along_path(
    grid: np.ndarray,
    start: Cell,
    goal: Cell,
    path: Sequence[Cell],
    prior: Prior,
    steps: Sequence[int],
) -> np.ndarray:
    """phi at the chosen steps of an executed path.

    The observation at step ``k`` is the true window at ``path[k]`` (the paper's knowledge: the
    current window) with history ``path[0..k]``.

    Returns:
        ``(len(steps), 8)`` float32 move probabilities.
    """
    enc = prior.encoder
    obs = np.stack(
        [
            enc.encode(crop_window(grid, path[k], enc.fov), path[k], start, goal, path[: k + 1])
            for k in steps
        ]
    )
    return prior.probs(obs)
