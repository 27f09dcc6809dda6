"""Training data of an occupancy prior (:mod:`imipath.prior.occupancy`): seen maps along real
episodes, labelled with the true map.

The episodes are those of the field prior's data (:mod:`imipath.data.fields`): a behaviour
planner (``astar_local``) on the field stream's training maps (content split ``train``); after
every ``stride``-th move the agent's seen map gives one sample, the features of
:func:`~imipath.prior.field.field_features` and the true map (the label at the unknown cells).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from imipath.data.fields import Behaviour, sampled_views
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
    behaviour: Behaviour,
    *,
    fov: int = 11,
    stride: int = 3,
) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Features and true maps along one behaviour episode (module docstring)."""
    grid, views = sampled_views(inst, behaviour, fov, stride)
    feats = [field_features(grid & known, known, inst.goal).astype(np.float16) for known in views]
    return feats, [grid] * len(feats)


__all__ = ["OccupancySamples", "occupancy_episode"]
