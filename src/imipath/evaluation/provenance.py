"""The maps each shipped model trained and validated on, rebuilt from its record, and whether a
benchmark or validation map lies inside them, rotated, reflected or not (docs/data.md).

A model's record (``imipath/model/pretrained/*.json``) names the seeds and configs of its data;
the maps are drawn again from them, never read from a run folder:

- ``default``: the procedural dataset of ``data.config``, every map of its train split in
  storage order (:func:`~imipath.data.generate.split_instances`; the expert runs, since it
  decides how many maps a shard takes); validation: the maps of its val split.
- ``paper_astar``, ``paper_pfaco``: crops of the public datasets' train splits. The training
  side holds the whole maps the crops are cut from (a superset: a window of a crop is a window of
  its source map; rebuilding the exact crops of a shard needs the expert's path lengths, PFACO's
  included). Validation: the recorded number of val-split crops, drawn in order (one shard).
- ``plus`` (the field prior): the recorded episodes of ``scripts/train_plus.py``
  (:func:`~imipath.data.fields.training_instance`, seed 0: generated maps and dataset crops);
  validation: its validation episodes (seed 1).
- ``occupancy`` (the occupancy prior): the recorded episodes of ``scripts/train_occupancy.py``,
  the first ones of the same stream; it has no validation maps of its own here (its calibration
  maps are generated validation instances, which ``benchmarks/model_leakage.py`` checks).
- ``dynamic``: the scenes of ``scripts/train_dynamic.py`` (their validation scenes are a share
  of the same scenes); ``transpath`` (``transpath_cf`` and ``transpath_ppm`` share one
  dataset): the samples of its manifest, val split for validation. Both are slow to draw (a
  space-time search per scene, a 64x64 map per sample): ``limit`` takes the first ones.

:class:`~imipath.data.holdout.ContentIndex` answers "inside": the map, or one of its 8
rotations and reflections, equals a training map or a window of one.
"""

from __future__ import annotations

import shlex
from collections.abc import Iterator
from dataclasses import replace
from itertools import islice
from pathlib import Path
from typing import Any

import numpy as np

from imipath.errors import ConfigError, QueryError
from imipath.files import read_json

MODELS: tuple[str, ...] = (
    "default", "paper_astar", "paper_pfaco", "plus", "occupancy", "dynamic", "transpath"
)  # fmt: skip
"""The shipped models by their data (``transpath``: both TransPath networks)."""

PLUS_SIDE = 32
"""The ``--side`` default of ``scripts/train_plus.py`` and ``scripts/train_occupancy.py`` (their
records keep the command only)."""


def _record(model: str) -> dict[str, Any]:
    from imipath.model.registry import find_model, pretrained_folder

    if model == "plus":
        return read_json(find_model(model, "field").with_suffix(".json"))
    if model == "occupancy":
        return read_json(find_model(model, "occupancy").with_suffix(".json"))
    if model == "transpath":
        return read_json(pretrained_folder() / "transpath" / "transpath_cf.json")
    return read_json(pretrained_folder() / f"{model}.json")


def _generate_config(model: str, data_dir: str | Path) -> Any:
    from imipath.data.generate import GenerateConfig

    config = GenerateConfig.from_dict(_record(model)["data"]["config"])
    return replace(config, data_dir=str(data_dir)) if config.source == "datasets" else config


def _command_flag(command: str, flag: str, default: int) -> int:
    """The integer after ``flag`` in a recorded command line (``default`` when absent)."""
    words = shlex.split(command)
    return int(words[words.index(flag) + 1]) if flag in words else default


def _plus_maps(
    model: str, data_dir: str | Path, seed: int, flag: str, default: int
) -> Iterator[np.ndarray]:
    """The maps of the episodes ``model``'s recorded command drew from the field-prior stream."""
    from imipath.data.fields import training_instance

    command = _record(model)["command"]
    episodes = _command_flag(command, flag, default)
    side = _command_flag(command, "--side", PLUS_SIDE)
    for i in range(episodes):
        inst = training_instance(i, side, seed=seed, data_dir=data_dir)
        if inst is not None:
            yield inst.grid


def _dataset_sources(model: str, data_dir: str | Path) -> Iterator[np.ndarray]:
    from imipath.data.sources import dataset_maps

    maps = dataset_maps(str(data_dir), "train")
    for group in _generate_config(model, data_dir).families:
        for i in range(maps.count(group)):
            yield maps.get(group, i).grid


def _first_crops(model: str, data_dir: str | Path, split: str) -> Iterator[np.ndarray]:
    """The recorded number of maps of ``split``'s shard 0, in order (a map that admits no
    query is skipped, as the generator does)."""
    from imipath.data.generate import draw_instance

    config = _generate_config(model, data_dir)
    count, j = int(_record(model)["data"]["maps"][split]), 0
    while count:
        try:
            inst, _ = draw_instance(config, split, 0, j)
        except QueryError:
            j += 1
            continue
        yield inst.grid
        count, j = count - 1, j + 1


def _scenes(limit: int | None) -> Iterator[np.ndarray]:
    from imipath.data.dynamic import SceneConfig, solvable_scenes

    data = _record("dynamic")["data"]
    config = SceneConfig(
        size=data["size"],
        families=tuple(data["families"]),
        obstacles=tuple(data["obstacles"]),
        min_distance=data["min_distance"],
    )
    n = int(data["scenes"]) if limit is None else min(limit, int(data["scenes"]))
    # scene i draws from child i of the seed, whatever the count
    for scene, _ in solvable_scenes(config, data["seed"], n, crossings=data["crossings"]):
        yield scene.grid


def _transpath(data_dir: str | Path, split: str) -> Iterator[np.ndarray]:
    from imipath.data.transpath import TransPathDataConfig, sample_of

    manifest = _record("transpath")["dataset_manifest"]
    config = TransPathDataConfig(
        train=manifest["train"], val=manifest["val"], seed=manifest["seed"], data_dir=str(data_dir)
    )
    for i in range(getattr(config, split)):
        yield sample_of(config, split, i)[0]


def _maps(model: str, role: str, data_dir: str | Path, limit: int | None) -> Iterator[np.ndarray]:
    from imipath.data.generate import split_instances

    if model == "default":
        config = _generate_config(model, data_dir)
        return (inst.grid for inst in split_instances(config, role))
    if model in ("paper_astar", "paper_pfaco"):
        if role == "train":
            return _dataset_sources(model, data_dir)
        return _first_crops(model, data_dir, "val")
    if model == "plus":
        if role == "train":
            return _plus_maps(model, data_dir, 0, "--episodes", 1500)
        return _plus_maps(model, data_dir, 1, "--val-episodes", 150)
    if model == "occupancy":
        return _plus_maps(model, data_dir, 0, "--episodes", 600) if role == "train" else iter(())
    if model == "dynamic":
        return _scenes(limit) if role == "train" else iter(())
    return _transpath(data_dir, role)


def model_maps(
    model: str, role: str, data_dir: str | Path, *, limit: int | None = None
) -> list[np.ndarray]:
    """The maps ``model`` (one of :data:`MODELS`) trained on (``role="train"``) or was
    validated on (``"val"``; none for ``dynamic`` and ``occupancy``), rebuilt from its record
    (module docstring); the first ``limit`` only when given.

    Raises:
        ConfigError: an unknown model or role.
    """
    if model not in MODELS:
        raise ConfigError(f"unknown model {model!r}; choose from {', '.join(MODELS)}")
    if role not in ("train", "val"):
        raise ConfigError(f"role must be 'train' or 'val', got {role!r}")
    return list(islice(_maps(model, role, data_dir, limit), limit))


__all__ = ["MODELS", "model_maps"]
