"""Training data of an occupancy prior (:mod:`imipath.prior.occupancy`): seen maps along real
episodes, labelled with the true map.

The episodes are those of the field prior's data (:mod:`imipath.data.fields`): a behaviour
planner (``astar_local``) on the field stream's training maps (content split ``train``); after
every ``stride``-th move the agent's seen map gives one sample, the features of
:func:`~imipath.prior.field.field_features` and the true map (the label at the unknown cells).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from imipath.data.fields import seen_maps
from imipath.grid.sampling import Instance
from imipath.prior.field import field_features


@dataclass(frozen=True)
class OccupancySamples:
    """Samples of one map size.

    Attributes:
        features: ``(N, 5, H, W)`` float16 inputs (channel 2: unknown).
        truth: ``(N, H, W)`` bool, the true map.
    """

    features: np.ndarray
    truth: np.ndarray

    def __len__(self) -> int:
        return int(self.features.shape[0])


def occupancy_episode(
    inst: Instance,
    behaviour: Callable[[Instance], Sequence[tuple[int, int]]],
    *,
    fov: int = 11,
    stride: int = 3,
) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Features and true maps along one behaviour episode (module docstring)."""
    grid = np.asarray(inst.grid, dtype=np.bool_)
    path = behaviour(inst)
    feats, truth = [], []
    for t, known in enumerate(seen_maps(grid, path, fov)):
        if t % stride or tuple(path[t]) == tuple(inst.goal):
            continue
        feats.append(field_features(grid & known, known, inst.goal).astype(np.float16))
        truth.append(grid)
    return feats, truth


__all__ = ["OccupancySamples", "occupancy_episode"]
