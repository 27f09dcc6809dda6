"""Per-pixel datasets for the TransPath networks: queries with their exact CF and PPM maps.

A sample is one query on a ``CANVAS x CANVAS`` map (TransPath's 64x64; smaller maps sit at the
top left with blocked cells around them, as :func:`imipath.model.transpath.onnx.encode_query`
pads at plan time): the map, start and goal, and the targets :func:`~imipath.prior.guidance.
cf_target` and :func:`~imipath.prior.guidance.ppm_target` computed on it (exact Dijkstra
fields, 8-connected, no corner cutting).

Maps (drawn per sample from its own seed), held out by content like every training set
(:mod:`imipath.data.holdout`): with probability 1/2 a 64x64 map of one of the eight generated
training families (:data:`FAMILIES`; the two held-out gap families are never drawn), 3/10 a
64x64 crop of a map of the public datasets' split in a training group
(:data:`~imipath.data.sources.TRAINING_GROUPS`, maps equal to a test or validation map dropped;
generated maps when the data folder is absent), 1/5 a generated map of side 11-40 (so the
FoV-scale maps are in the training distribution). A generated map is drawn until its content
belongs to the split (:func:`~imipath.data.holdout.generate_in_split`). Start and goal lie in
one component at octile distance at least a third of the side. Seeds are
``SeedSequence([DATA_SEED_TAG, seed, split_index, i])``: never the evaluation tag, so no
benchmark map is drawn.

On disk: ``OUT/manifest.json`` and ``OUT/SPLIT-NNNN.npz`` shards of :data:`SHARD_SIZE` samples
(``grids`` packed bits ``(N, CANVAS * CANVAS / 8)``, ``starts`` / ``goals`` ``(N, 2)`` int16,
``cf`` / ``ppm`` ``(N, CANVAS, CANVAS)`` float16, ``sources`` names), each written atomically, so
a rerun of the same call skips the shards already there (resume).
"""

from __future__ import annotations

import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from imipath.data.holdout import HELDOUT_FAMILIES, generate_in_split
from imipath.errors import ConfigError, DatasetError, QueryError
from imipath.files import atomic_write, read_json, write_json
from imipath.grid.generators import FAMILIES as GENERATOR_FAMILIES

CANVAS = 64
"""Side of every sample's map."""

SHARD_SIZE = 500
"""Samples per shard file."""

DATA_SEED_TAG = 0x7A45
"""First entropy word of the TransPath data seeds (not the evaluation tag 0xE7A1)."""

SPLIT_INDEX: dict[str, int] = {"train": 0, "val": 1}
"""Seed word and dataset split of each split (the public datasets' ``train`` / ``val``)."""

FAMILIES: tuple[str, ...] = tuple(f for f in GENERATOR_FAMILIES if f not in HELDOUT_FAMILIES)
"""The generated training families: every family of the generated suites but the held-out ones."""


@dataclass(frozen=True, kw_only=True)
class TransPathDataConfig:
    """What a dataset holds: sample counts per split, the seed and the data folder."""

    train: int = 16000
    val: int = 500
    seed: int = 0
    data_dir: str | None = None
    version: int = 2
    """2: maps held out by content (1, by file name, is refused on resume)."""

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return asdict(self)


def draw_sample(
    rng: np.random.Generator, split: str, data_dir: str | None
) -> tuple[np.ndarray, tuple[int, int], tuple[int, int], str]:
    """One query on a ``CANVAS`` map: ``(grid (CANVAS, CANVAS) bool, start, goal, source)``."""
    from imipath.data.sources import TRAINING_GROUPS, dataset_maps, draw_crop_instance

    u = rng.random()
    if u < 0.3 and data_dir is not None:
        group = TRAINING_GROUPS[int(rng.integers(len(TRAINING_GROUPS)))]
        maps = dataset_maps(data_dir, split)
        inst, crop = draw_crop_instance(maps, group, CANVAS, rng=rng, min_distance=CANVAS / 3)
        source = crop.source
    else:
        side = CANVAS if u < 0.8 else int(rng.integers(11, 41))
        family = FAMILIES[int(rng.integers(len(FAMILIES)))]
        inst = generate_in_split(family, side, split, rng=rng, min_distance=side / 3)
        source = f"{family}/{side}"
    grid = np.ones((CANVAS, CANVAS), dtype=bool)
    h, w = inst.grid.shape
    grid[:h, :w] = inst.grid
    return grid, inst.start, inst.goal, source


def sample_of(
    config: TransPathDataConfig, split: str, i: int
) -> tuple[np.ndarray, tuple[int, int], tuple[int, int], str]:
    """Sample ``i`` of ``split`` (:func:`draw_sample` from its own seed, drawn again while
    the map admits no query)."""
    seq = np.random.SeedSequence([DATA_SEED_TAG, config.seed, SPLIT_INDEX[split], i])
    rng = np.random.default_rng(seq)
    while True:
        try:
            return draw_sample(rng, split, config.data_dir)
        except QueryError:
            continue


def _shard(config: TransPathDataConfig, split: str, index: int, count: int) -> dict[str, Any]:
    from imipath.prior.guidance import cf_target, ppm_target

    grids, starts, goals, cfs, ppms, sources = [], [], [], [], [], []
    for i in range(index * SHARD_SIZE, index * SHARD_SIZE + count):
        grid, start, goal, source = sample_of(config, split, i)
        grids.append(np.packbits(grid.ravel()))
        starts.append(start)
        goals.append(goal)
        cfs.append(cf_target(grid, goal).astype(np.float16))
        ppms.append(ppm_target(grid, start, goal).astype(np.float16))
        sources.append(source)
    return {
        "grids": np.stack(grids),
        "starts": np.asarray(starts, dtype=np.int16),
        "goals": np.asarray(goals, dtype=np.int16),
        "cf": np.stack(cfs),
        "ppm": np.stack(ppms),
        "sources": np.asarray(sources),
    }


def generate(config: TransPathDataConfig, out: str | Path, *, progress: bool = True) -> Path:
    """Write (or complete) the dataset of ``config`` under ``out``; returns the manifest path.

    Raises:
        ConfigError: ``out`` holds a dataset of another config.
    """
    from tqdm import tqdm

    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    manifest = folder / "manifest.json"
    wanted = {"kind": "transpath", "canvas": CANVAS, "shard_size": SHARD_SIZE, **config.to_dict()}
    if manifest.is_file():
        old = read_json(manifest, error=DatasetError)
        if {k: old.get(k) for k in wanted} != wanted:
            raise ConfigError(f"{folder} holds a dataset of another config; use a new --out")
    t0 = time.perf_counter()
    jobs = []
    for split in SPLIT_INDEX:
        total = getattr(config, split)
        jobs += [
            (split, k, min(SHARD_SIZE, total - k * SHARD_SIZE))
            for k in range(-(-total // SHARD_SIZE))
        ]
    bar = tqdm(total=len(jobs), desc="shards", unit="shard", disable=not progress, file=sys.stderr)
    for split, k, count in jobs:
        path = folder / f"{split}-{k:04d}.npz"
        if not path.is_file():
            with atomic_write(path, "wb") as fh:
                np.savez_compressed(fh, **_shard(config, split, k, count))
        bar.update(1)
    bar.close()
    record = {**wanted, "shards": [f"{s}-{k:04d}.npz" for s, k, _ in jobs]}
    record["seconds_last_run"] = round(time.perf_counter() - t0, 1)
    write_json(manifest, record)
    return manifest


def load_split(folder: str | Path, split: str) -> dict[str, np.ndarray]:
    """All samples of a split: ``grids`` ``(N, CANVAS, CANVAS)`` bool, ``starts``, ``goals``,
    ``cf``, ``ppm`` (float16).

    Raises:
        DatasetError: no manifest, or a shard missing.
    """
    root = Path(folder)
    manifest = root / "manifest.json"
    if not manifest.is_file():
        raise DatasetError(f"{root}: no TransPath dataset (manifest.json missing)")
    shards = read_json(manifest, error=DatasetError).get("shards")
    if not isinstance(shards, list):
        raise DatasetError(f"{manifest} lists no shards; rerun the generation")
    names = [n for n in shards if isinstance(n, str) and n.startswith(f"{split}-")]
    parts: dict[str, list[np.ndarray]] = {k: [] for k in ("grids", "starts", "goals", "cf", "ppm")}
    for name in names:
        if not (root / name).is_file():
            raise DatasetError(f"{root}: shard {name} missing; rerun the generation to complete it")
        with np.load(root / name) as data:
            for key, items in parts.items():
                items.append(data[key])
    out = {k: np.concatenate(v) for k, v in parts.items()}
    bits = np.unpackbits(out["grids"], axis=1)[:, : CANVAS * CANVAS]
    out["grids"] = bits.reshape(-1, CANVAS, CANVAS).astype(bool)
    return out


__all__ = [
    "CANVAS",
    "DATA_SEED_TAG",
    "SHARD_SIZE",
    "TransPathDataConfig",
    "draw_sample",
    "sample_of",
    "generate",
    "load_split",
]
