"""Training data of a field prior (:mod:`imipath.prior.field`): seen maps along real episodes,
labelled at every cell with the oracle's optimal moves.

An episode of a behaviour planner (default ``astar_local``) runs on a training map. After every
``stride``-th move the agent's seen map (every cell inside a window it observed so far, the
``seen`` memory) gives one sample: the features of :func:`~imipath.prior.field.field_features`
and, at every cell, the moves that keep a shortest path to the goal on the TRUE map (one
Dijkstra per episode). Every cell the agent does not know blocked is labelled, not only the
cells on the expert's path: the states a search asks about are off the path too (the lever the
ImiPath+ work names "train where the search asks").

Maps come from the content-split training families (:func:`~imipath.data.holdout.
generate_in_split`, split ``"train"``) and, with a data folder, from the dataset groups'
train splits (:data:`~imipath.data.sources.TRAINING_GROUPS`), so no validation or test map is
ever a training map.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from imipath.data.generate import training_families
from imipath.data.holdout import generate_in_split
from imipath.data.sources import TRAINING_GROUPS, dataset_maps, draw_crop_instance
from imipath.errors import QueryError
from imipath.grid.sampling import Instance
from imipath.observe.window import view_radius
from imipath.prior.field import field_features, optimal_move_masks

FIELD_SEED_TAG = 0xF1E1D
"""Seed tag of the field prior's training maps (no suite or validation set uses it)."""


@dataclass(frozen=True)
class FieldSamples:
    """Samples of one map size.

    Attributes:
        features: ``(N, 5, H, W)`` float16 inputs.
        masks: ``(N, H, W)`` uint8: bit ``k`` set when move ``k`` keeps a shortest path on the
            true map; 0 where no label applies (blocked, the goal, cells seen blocked).
    """

    features: np.ndarray
    masks: np.ndarray


def pack_masks(masks: np.ndarray) -> np.ndarray:
    """``(..., 8)`` bool -> ``(...)`` uint8 bit sets (bit ``k`` = move ``k``)."""
    return np.packbits(masks, axis=-1, bitorder="little")[..., 0]


def unpack_masks(bits: np.ndarray) -> np.ndarray:
    """Inverse of :func:`pack_masks`: ``(...)`` uint8 -> ``(..., 8)`` bool."""
    return np.unpackbits(bits[..., None], axis=-1, bitorder="little").astype(np.bool_)


def seen_maps(grid: np.ndarray, path: Sequence[tuple[int, int]], fov: int) -> list[np.ndarray]:
    """``known`` after each cell of ``path``: ``(H, W)`` bool, the union of the windows
    observed at ``path[0..t]``."""
    r = view_radius(fov)
    h, w = grid.shape
    known = np.zeros((h, w), dtype=np.bool_)
    out = []
    for i, j in path:
        known[max(i - r, 0) : i + r + 1, max(j - r, 0) : j + r + 1] = True
        out.append(known.copy())
    return out


Behaviour = Callable[[Instance], Sequence[tuple[int, int]]]
"""The cells ``p_0..p_T`` a behaviour planner visits on an instance."""


def sampled_views(
    inst: Instance, behaviour: Behaviour, fov: int, stride: int
) -> tuple[np.ndarray, list[np.ndarray]]:
    """The true map ``(H, W)`` bool of ``inst`` and its seen maps (:func:`seen_maps`) after
    every ``stride``-th move of one ``behaviour`` episode, the cells at the goal left out."""
    grid = np.asarray(inst.grid, dtype=np.bool_)
    path = behaviour(inst)
    seen = seen_maps(grid, path, fov)
    goal = tuple(inst.goal)
    return grid, [k for t, k in enumerate(seen) if not (t % stride or tuple(path[t]) == goal)]


def episode_samples(
    inst: Instance,
    behaviour: Behaviour,
    *,
    fov: int = 11,
    stride: int = 2,
) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Features and packed label masks along one behaviour episode (module docstring)."""
    grid, views = sampled_views(inst, behaviour, fov, stride)
    labels = optimal_move_masks(grid, inst.goal)
    feats, masks = [], []
    for known in views:
        f = field_features(grid & known, known, inst.goal)
        m = labels & ~(grid & known)[..., None]
        feats.append(f.astype(np.float16))
        masks.append(pack_masks(m))
    return feats, masks


def training_instance(
    i: int,
    side: int,
    *,
    seed: int,
    data_dir: str | Path | None,
    families: Sequence[str] | None = None,
) -> Instance | None:
    """Map ``i`` of the field prior's training stream: a generated map of ``families`` (default
    every training family) or, with ``data_dir``, every other map a crop of a dataset group's
    train split (None when a crop admits no query)."""
    rng = np.random.default_rng(
        np.random.SeedSequence([FIELD_SEED_TAG, seed, side], spawn_key=(i,))
    )
    families = tuple(families or training_families())
    try:
        if data_dir is not None and i % 2:
            group = TRAINING_GROUPS[(i // 2) % len(TRAINING_GROUPS)]
            maps = dataset_maps(str(data_dir), "train")
            inst, _ = draw_crop_instance(maps, group, side, rng=rng, min_distance=side / 3)
            return inst
        family = families[i % len(families)]
        return generate_in_split(family, side, "train", rng=rng, min_distance=side / 3)
    except QueryError:
        return None


__all__ = [
    "FIELD_SEED_TAG",
    "Behaviour",
    "FieldSamples",
    "episode_samples",
    "sampled_views",
    "pack_masks",
    "seen_maps",
    "training_instance",
    "unpack_masks",
]
