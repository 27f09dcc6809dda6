"""Generate a demonstration dataset: config, seed rule, shards, resume, parallel workers.

Seed rule (training data never touches evaluation seeds):
    Map ``j`` of shard ``s`` of split ``q`` (``0 = train, 1 = val, 2 = test``, see
    :data:`SPLITS`) under dataset seed ``S`` uses
    ``numpy.random.SeedSequence([TRAIN_SEED_TAG, S, q, s], spawn_key=(j,))`` with
    ``TRAIN_SEED_TAG = 0x7EA1``. It spawns two children: the first draws the map size (uniform
    over ``config.sizes``), the map and the query
    (:func:`~imipath.grid.sampling.generate_instance`), the second seeds the expert. The family
    of map ``j`` is ``families[j % len(families)]``. The evaluation suites
    (:mod:`imipath.evaluation.suites`) use entropy starting with ``EVAL_SEED_TAG = 0xE7A1``; no
    training seed does, so training, validation and test maps never share a seed with a benchmark
    instance, and the splits never share one with each other (different ``q``). Splits are made
    by map, never by sample, and by content: a procedural map is kept only in the split its
    content falls into (:func:`~imipath.data.holdout.content_split`; the map is redrawn from the
    same generator until it does), a public-dataset map only where no split of higher priority
    holds an equal map (:class:`~imipath.data.sources.DatasetMaps`). Map ids:
    ``map_id = q << 44 | s << 24 | j``.

A shard is a deterministic function of the config and ``(split, shard)``: it takes maps
``j = 0, 1, ...`` in order, each contributing its whole demonstration, until the shard holds its
target (``shard_size``, less for the last shard of a split; the last demonstration is cut to fit).
A map whose expert finds no path is skipped (its ``j`` is then unused). Rerunning into the same
folder skips every shard whose record matches the config fingerprint and whose file matches its
checksum, so an interrupted run resumes without duplicates and ends with the same manifest.
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import multiprocessing
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, wait
from dataclasses import asdict, dataclass, field
from pathlib import Path
from queue import Empty
from typing import Any

import numpy as np

from imipath import __version__
from imipath.data.demonstrations import demonstration_samples
from imipath.data.experts import Expert, check_expert, make_expert
from imipath.data.holdout import HELDOUT_FAMILIES, check_trainable, generate_in_split
from imipath.data.shards import (
    MANIFEST,
    MANIFEST_FORMAT,
    MAP_COLUMNS,
    SHARD_FORMAT,
    ShardArrays,
    ShardRecord,
    manifest_header,
    pack_observations,
    read_json,
    record_name,
    shard_name,
    store_shard,
)
from imipath.data.sources import TRAINING_GROUPS, check_groups, dataset_maps, draw_crop_instance
from imipath.errors import ConfigError, DatasetError, QueryError
from imipath.files import check_out_path, file_sha256, folder_lock, write_json
from imipath.grid.core import Cell
from imipath.grid.generators import FAMILIES, MIN_SIZE
from imipath.grid.sampling import Instance
from imipath.observe.encode import ObservationEncoder, check_gamma, check_projection
from imipath.observe.window import check_fov
from imipath.options import short_repr
from imipath.parallel import Executor, local_pool, run_unordered, spawning, stop_workers

logger = logging.getLogger(__name__)

TRAIN_SEED_TAG = 0x7EA1
"""First entropy word of every training/validation/test map seed (see the module docstring)."""

SPLITS: tuple[str, ...] = ("train", "val", "test")
"""Split names; a split's position is its ``q`` in the seed rule."""

MAP_SOURCES: tuple[str, ...] = ("procedural", "datasets")
"""Where training maps come from: the procedural families, or crops of the public datasets."""

PLAN_FILE = "generation.json"
"""Written first in a dataset folder: the config and fingerprint a (partial) run was made with."""

MAX_FAILED_MAPS = 1000
"""Consecutive maps without a demonstration after which a shard gives up."""

_SHIFT_SPLIT, _SHIFT_SHARD = 44, 24


def map_id(split_index: int, shard: int, j: int) -> int:
    """Global id of map ``j`` of a shard: ``split_index << 44 | shard << 24 | j``."""
    return (split_index << _SHIFT_SPLIT) | (shard << _SHIFT_SHARD) | j


def decode_map_id(value: int) -> tuple[int, int, int]:
    """Inverse of :func:`map_id`: ``(split_index, shard, j)``."""
    value = int(value)
    return (
        value >> _SHIFT_SPLIT,
        (value >> _SHIFT_SHARD) & ((1 << (_SHIFT_SPLIT - _SHIFT_SHARD)) - 1),
        value & ((1 << _SHIFT_SHARD) - 1),
    )


def training_families() -> tuple[str, ...]:
    """The procedural families of a training dataset by default: every registered family but
    the held-out ones (:data:`~imipath.data.holdout.HELDOUT_FAMILIES`)."""
    return tuple(f for f in FAMILIES if f not in HELDOUT_FAMILIES)


MAX_SAMPLES = 10**9
"""Most samples of one dataset (about 300 bytes each: 300 GB)."""

MAX_SHARDS = 100_000
"""Most shards of one dataset (``samples / shard_size``, rounded up)."""


def _int(name: str, value: object, low: int, high: int | None = None) -> int:
    if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < low:
        raise ConfigError(f"{name} must be an integer >= {low}, got {short_repr(value)}")
    if high is not None and value > high:
        raise ConfigError(f"{name} must be at most {high:,}, got {short_repr(value)}")
    return int(value)


def _fraction(name: str, value: object) -> float:
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not 0.0 <= value < 1.0:
        raise ConfigError(f"{name} must be a number in [0, 1), got {value!r}")
    return float(value)


@dataclass(frozen=True, kw_only=True)
class GenerateConfig:
    """Everything that determines a dataset (its fingerprint is a hash of these fields).

    Attributes:
        samples: total samples over all splits, in 1..MAX_SAMPLES (10**9), in at most
            MAX_SHARDS (100,000) shards.
        expert: expert name (:func:`~imipath.data.experts.available_experts`).
        seed: dataset seed ``S`` of the seed rule, >= 0.
        sizes: ``(low, high)`` map sides, inclusive, ``11 <= low <= high``; each map is square
            with a side drawn uniformly (a crop of a smaller source map is capped at its side).
        families: map families, cycled: keys of :data:`~imipath.grid.generators.FAMILIES`
            (``procedural``) or of :data:`~imipath.data.sources.TRAINING_GROUPS` (``datasets``);
            empty (the default) means all of the source's that training may use (the held-out
            families, :data:`~imipath.data.holdout.HELDOUT_FAMILIES`, are refused). A
            procedural map belongs to the split its content falls into
            (:func:`~imipath.data.holdout.content_split`).
        val_fraction: share of the samples in the val split, in ``[0, 1)``.
        test_fraction: share in the test split, in ``[0, 1)`` (default 0: the benchmark suites
            are the test maps).
        shard_size: samples per shard, >= 1.
        min_distance: smallest octile start-goal distance, as a fraction of the map side.
        fov: window size ``W`` (odd, >= 3).
        gamma: history decay of ``M_T``, in ``(0, 1]``.
        projection: ``"polar"`` (the paper) or ``"clamp"``.
        corner_cutting: the diagonal-move rule of the expert and of the optimal-move masks.
        source: ``"procedural"`` (the generators) or ``"datasets"`` (crops of the train and
            validation splits of the public datasets, :mod:`imipath.data.sources`).
        data_dir: the external data folder of the ``datasets`` source (default: ``../shared/data``
            next to the repository). Not part of the fingerprint: the data's content is.
    """

    samples: int
    expert: str = "astar"
    seed: int = 0
    sizes: tuple[int, int] = (11, 40)
    families: tuple[str, ...] = ()
    val_fraction: float = 0.05
    test_fraction: float = 0.0
    shard_size: int = 20000
    min_distance: float = 1.0 / 3.0
    fov: int = 11
    gamma: float = 0.9
    projection: str = "polar"
    corner_cutting: bool = False
    source: str = "procedural"
    data_dir: str = ""

    def __post_init__(self) -> None:
        _int("samples", self.samples, 1, MAX_SAMPLES)
        if self.source not in MAP_SOURCES:
            raise ConfigError(
                f"source must be one of {', '.join(MAP_SOURCES)}, got {self.source!r}"
            )
        check_expert(self.expert)
        _int("seed", self.seed, 0)
        sizes = tuple(self.sizes)
        if len(sizes) != 2:
            raise ConfigError(f"sizes must be a pair (low, high), got {self.sizes!r}")
        low, high = (_int("sizes", s, MIN_SIZE) for s in sizes)
        if low > high:
            raise ConfigError(f"sizes must have low <= high, got {low}:{high}")
        object.__setattr__(self, "sizes", (low, high))
        fams = tuple(self.families)
        if self.source == "datasets":
            fams = check_groups(fams or TRAINING_GROUPS)
            if self.test_fraction > 0:
                raise ConfigError(
                    "the datasets' test splits are the paper benchmark suites; "
                    "use test_fraction 0 with source datasets"
                )
            if not self.data_dir:
                from imipath.data.sources import default_data_dir

                object.__setattr__(self, "data_dir", str(default_data_dir()))
        else:
            fams = fams or training_families()
            unknown = [f for f in fams if f not in FAMILIES]
            if unknown:
                raise ConfigError(
                    f"unknown map families {unknown}; choose from {', '.join(training_families())}"
                )
            check_trainable(fams)
        object.__setattr__(self, "families", fams)
        _fraction("val_fraction", self.val_fraction)
        _fraction("test_fraction", self.test_fraction)
        if self.val_fraction + self.test_fraction >= 1.0:
            raise ConfigError("val_fraction + test_fraction must be below 1")
        _int("shard_size", self.shard_size, 1)
        if math.ceil(self.samples / self.shard_size) > MAX_SHARDS:
            raise ConfigError(
                f"{self.samples} samples in shards of {self.shard_size} make more than "
                f"{MAX_SHARDS:,} shards: raise shard_size"
            )
        if not 0.0 <= float(self.min_distance) <= 1.0:
            raise ConfigError(
                f"min_distance must be in [0, 1] (a fraction of the map side), "
                f"got {self.min_distance!r}"
            )
        check_fov(self.fov)
        object.__setattr__(self, "gamma", check_gamma(self.gamma))
        check_projection(self.projection)
        if not isinstance(self.corner_cutting, bool):
            raise ConfigError(f"corner_cutting must be True or False, got {self.corner_cutting!r}")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (tuples as lists)."""
        data = asdict(self)
        data["sizes"] = list(self.sizes)
        data["families"] = list(self.families)
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> GenerateConfig:
        """Inverse of :meth:`to_dict`."""
        values = dict(data)
        values["sizes"] = tuple(values["sizes"])
        values["families"] = tuple(values["families"])
        return cls(**values)

    def split_samples(self) -> dict[str, int]:
        """Samples per split: val and test rounded from their fractions, train the rest."""
        val = int(round(self.samples * self.val_fraction))
        test = int(round(self.samples * self.test_fraction))
        return {"train": self.samples - val - test, "val": val, "test": test}

    def shard_targets(self, split: str) -> list[int]:
        """Target sample count of each shard of ``split``."""
        n = self.split_samples()[split]
        count = math.ceil(n / self.shard_size)
        return [min(self.shard_size, n - s * self.shard_size) for s in range(count)]

    def encoder(self) -> ObservationEncoder:
        """The observation encoder of this dataset."""
        return ObservationEncoder(fov=self.fov, gamma=self.gamma, projection=self.projection)


def fingerprint(config: GenerateConfig) -> str:
    """SHA-256 over the config, the encoding spec, the formats and the package version.

    A ``datasets`` config enters with its source but without its ``data_dir``, plus the
    content hash of the data (:func:`~imipath.data.sources.source_fingerprint`); a
    ``procedural`` config enters without both new fields, as before they existed.
    """
    cfg = config.to_dict()
    del cfg["data_dir"]
    if config.source == "procedural":
        del cfg["source"]
    else:
        from imipath.data.sources import source_fingerprint

        cfg["source_data"] = source_fingerprint(config.data_dir)
    payload = {
        "config": cfg,
        "encoding": config.encoder().spec(),
        "manifest_format": MANIFEST_FORMAT,
        "shard_format": SHARD_FORMAT,
        "package_version": __version__,
    }
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()


def map_seed(config: GenerateConfig, split: str, shard: int, j: int) -> np.random.SeedSequence:
    """The seed of map ``j`` of shard ``shard`` of ``split`` (the rule of the module docstring)."""
    q = SPLITS.index(split)
    return np.random.SeedSequence([TRAIN_SEED_TAG, config.seed, q, shard], spawn_key=(j,))


def draw_instance(
    config: GenerateConfig, split: str, shard: int, j: int
) -> tuple[Instance, np.random.Generator]:
    """Map ``j`` of a shard with its query, and the expert's generator.

    Raises:
        QueryError: no map of the family admitted a query (the shard then skips ``j``).
    """
    map_seq, expert_seq = map_seed(config, split, shard, j).spawn(2)
    rng = np.random.default_rng(map_seq)
    family = config.families[j % len(config.families)]
    side = int(rng.integers(config.sizes[0], config.sizes[1] + 1))
    dist, cut = config.min_distance * side, config.corner_cutting
    if config.source == "datasets":
        maps = dataset_maps(config.data_dir, split)
        inst, _ = draw_crop_instance(
            maps, family, side, rng=rng, min_distance=dist, corner_cutting=cut
        )
    else:
        inst = generate_in_split(
            family, side, split, rng=rng, min_distance=dist, corner_cutting=cut
        )
    return inst, np.random.default_rng(expert_seq)


def instance_of_map(config: GenerateConfig, value: int) -> Instance:
    """Rebuild the map and query of a map id found in a dataset (e.g. validation rollouts)."""
    q, shard, j = decode_map_id(value)
    inst, _ = draw_instance(config, SPLITS[q], shard, j)
    return inst


@dataclass(kw_only=True)
class _ShardStats:
    maps_per_family: dict[str, int] = field(default_factory=dict)
    samples_per_family: dict[str, int] = field(default_factory=dict)
    expert_optimal: int = 0
    skipped_maps: int = 0

    def add(self, family: str, samples: int, expert_optimal: int) -> None:
        """Count one demonstration of ``family``."""
        self.maps_per_family[family] = self.maps_per_family.get(family, 0) + 1
        self.samples_per_family[family] = self.samples_per_family.get(family, 0) + samples
        self.expert_optimal += expert_optimal

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


_SAMPLE_FIELDS = ("bits", "history", "moves", "masks", "steps", "map_ids")


def _empty_fields(fov: int) -> dict[str, np.ndarray]:
    return {
        "bits": np.zeros((0, (3 * fov * fov + 7) // 8), np.uint8),
        "history": np.zeros((0, fov, fov), np.float16),
        "moves": np.zeros(0, np.uint8),
        "masks": np.zeros(0, np.uint8),
        "steps": np.zeros(0, np.int32),
        "map_ids": np.zeros(0, np.int64),
        "maps": np.zeros((0, len(MAP_COLUMNS)), np.int64),
    }


def _demonstration(
    config: GenerateConfig, expert: Expert, split: str, shard: int, j: int
) -> tuple[Instance, list[Cell]] | None:
    """Map ``j`` of a shard and the expert's path on it, or None when it gives none.

    A map gives no demonstration when no query can be drawn on it, or when the expert finds no
    path of at least one move.
    """
    try:
        inst, expert_rng = draw_instance(config, split, shard, j)
        path = expert.trajectory(inst.grid, inst.start, inst.goal, rng=expert_rng)
    except QueryError as exc:
        logger.debug("map %d of %s shard %d skipped: %s", j, split, shard, exc)
        return None
    if path is None or len(path) < 2:
        return None
    return inst, path


def shard_demonstrations(
    config: GenerateConfig, split: str, shard: int
) -> Iterator[tuple[int, tuple[Instance, list[Cell]] | None, int]]:
    """The maps of one shard in order: ``(j, (instance, expert path) or None, limit)``, where
    ``limit`` is the samples the shard still needs (a demonstration keeps at most that many)
    and None marks a map that gives no demonstration (skipped). Ends when the shard is full.

    Raises:
        DatasetError: :data:`MAX_FAILED_MAPS` maps in a row without a demonstration.
    """
    target = config.shard_targets(split)[shard]
    expert = make_expert(config.expert, corner_cutting=config.corner_cutting)
    total, j, failed = 0, 0, 0
    while total < target:
        if failed >= MAX_FAILED_MAPS:
            raise DatasetError(
                f"{failed} maps in a row gave no demonstration in {split} shard {shard}; "
                "check the expert, the families and min_distance"
            )
        demo = _demonstration(config, expert, split, shard, j)
        failed = failed + 1 if demo is None else 0
        yield j, demo, target - total
        if demo is not None:
            total += min(len(demo[1]) - 1, target - total)
        j += 1


def split_instances(config: GenerateConfig, split: str) -> Iterator[Instance]:
    """Every map (with its query) a dataset of ``config`` holds in ``split``, in storage
    order, without building its samples (the expert still runs: it decides how many maps a
    shard takes)."""
    for shard in range(len(config.shard_targets(split))):
        for _, demo, _ in shard_demonstrations(config, split, shard):
            if demo is not None:
                yield demo[0]


def build_shard(
    config: GenerateConfig,
    split: str,
    shard: int,
    *,
    progress: Callable[[int], None] | None = None,
) -> tuple[ShardArrays, dict[str, Any]]:
    """The samples of one shard, in stored form, and its statistics.

    Args:
        config: the dataset config.
        split: one of :data:`SPLITS`.
        shard: shard index within the split.
        progress: called with the number of samples added after each demonstration.

    Returns:
        ``(arrays, stats)``; stats count maps and samples per family, samples whose expert move
        is optimal (``expert_optimal``) and ``skipped_maps``.

    Raises:
        DatasetError: :data:`MAX_FAILED_MAPS` maps in a row without a demonstration.
    """
    q = SPLITS.index(split)
    encoder = config.encoder()
    columns: dict[str, list[np.ndarray]] = {name: [] for name in _SAMPLE_FIELDS}
    rows: list[list[int]] = []
    stats = _ShardStats()
    for j, demo, limit in shard_demonstrations(config, split, shard):
        if demo is None:
            stats.skipped_maps += 1
            continue
        inst, path = demo
        samples = demonstration_samples(
            inst.grid,
            path,
            encoder=encoder,
            corner_cutting=config.corner_cutting,
            limit=limit,
        )
        n = len(samples)
        ident = map_id(q, shard, j)
        bits, history = pack_observations(samples.obs)
        for name, arr in zip(
            _SAMPLE_FIELDS,
            (bits, history, samples.moves, samples.masks, samples.steps, np.full(n, ident)),
            strict=True,
        ):
            columns[name].append(arr)
        rows.append(
            [ident, config.families.index(inst.family), *inst.shape, *inst.start, *inst.goal, n]
        )
        stats.add(inst.family, n, int(((samples.masks >> samples.moves) & 1).sum()))
        if progress is not None:
            progress(n)
    if not rows:  # a split with no samples never builds a shard; kept for completeness
        empty = ShardArrays(**_empty_fields(config.fov))
        return empty, stats.to_dict()
    arrays = ShardArrays(
        **{name: np.concatenate(parts) for name, parts in columns.items()},
        maps=np.array(rows, dtype=np.int64).reshape(-1, len(MAP_COLUMNS)),
    )
    return arrays, stats.to_dict()


def _valid_existing(root: Path, split: str, shard: int, fp: str) -> dict[str, Any] | None:
    """The sidecar of a finished shard whose file still matches, else None."""
    side = root / record_name(split, shard)
    path = root / shard_name(split, shard)
    if not side.is_file() or not path.is_file():
        return None
    try:
        info = read_json(side)
        record = ShardRecord.from_dict(info["record"])
    except (DatasetError, KeyError):
        return None
    if record.fingerprint != fp or path.stat().st_size != record.bytes:
        return None
    if file_sha256(path) != record.sha256:
        logger.warning("%s fails its checksum; regenerating it", path)
        return None
    return info


def _make_shard(
    root: str, config_dict: dict[str, Any], split: str, shard: int, fp: str
) -> dict[str, Any]:
    """Build, write and record one shard (runs in a worker process or in-process)."""
    config = GenerateConfig.from_dict(config_dict)
    arrays, stats = build_shard(config, split, shard, progress=_report)
    return store_shard(
        root, arrays, fov=config.fov, split=split, index=shard, fingerprint=fp, stats=stats
    )


def _shard_arrays(task: tuple[dict[str, Any], str, int]) -> tuple[ShardArrays, dict[str, Any]]:
    """One shard's arrays and statistics, not written (a Ray task; the driver stores them)."""
    config_dict, split, shard = task
    return build_shard(GenerateConfig.from_dict(config_dict), split, shard)


_PROGRESS: Any = None  # a multiprocessing queue in workers, a callable in-process, or None


def _report(n: int) -> None:
    if _PROGRESS is None:
        return
    if callable(_PROGRESS):
        _PROGRESS(n)
    else:
        _PROGRESS.put(n)


def _worker_init(queue: Any) -> None:
    global _PROGRESS
    _PROGRESS = queue


def _check_plan(root: Path, config: GenerateConfig, fp: str) -> None:
    plan = root / PLAN_FILE
    if plan.is_file():
        old = read_json(plan)
        if old.get("fingerprint") != fp:
            raise ConfigError(
                f"{root} holds a dataset generated with another config or code version "
                f"(its {PLAN_FILE} differs); use a new --out folder or delete this one"
            )
    else:
        write_json(
            plan, {"fingerprint": fp, "config": config.to_dict(), "package_version": __version__}
        )


def _merge_stats(infos: Sequence[dict[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {
        "maps_per_family": {},
        "samples_per_family": {},
        "expert_optimal": 0,
        "skipped_maps": 0,
    }
    for info in infos:
        stats = info["stats"]
        for key in ("maps_per_family", "samples_per_family"):
            for fam, n in stats[key].items():
                out[key][fam] = out[key].get(fam, 0) + n
        out["expert_optimal"] += stats["expert_optimal"]
        out["skipped_maps"] += stats["skipped_maps"]
    return out


def build_manifest(
    config: GenerateConfig, fp: str, infos: dict[tuple[str, int], dict[str, Any]]
) -> dict[str, Any]:
    """The manifest of a finished dataset, from the shard records (no timestamps: reruns match)."""
    splits: dict[str, Any] = {}
    for split in SPLITS:
        targets = config.shard_targets(split)
        if not targets:
            continue
        chunk = [infos[(split, s)] for s in range(len(targets))]
        records = [c["record"] for c in chunk]
        splits[split] = {
            "samples": sum(r["samples"] for r in records),
            "maps": sum(r["maps"] for r in records),
            "shards": records,
            "stats": _merge_stats(chunk),
        }
    return {
        **manifest_header(),
        "fingerprint": fp,
        "config": config.to_dict(),
        "encoding": config.encoder().spec(),
        "seed_rule": (
            f"map j of shard s of split q (train=0, val=1, test=2): "
            f"SeedSequence([{TRAIN_SEED_TAG:#x}, seed, q, s], spawn_key=(j,)); children: "
            "(size+map+query, expert); family = families[j % len(families)]; "
            "map_id = q << 44 | s << 24 | j"
        ),
        "splits": splits,
    }


def generate_dataset(
    out: str | os.PathLike[str],
    config: GenerateConfig,
    *,
    workers: int = 1,
    progress: Callable[[int], None] | None = None,
    on_shard: Callable[[ShardRecord], None] | None = None,
    executor: Executor | None = None,
) -> dict[str, Any]:
    """Generate (or finish) a dataset in ``out`` and write its manifest.

    Args:
        out: dataset folder; created when missing. A folder made with another config is refused.
        config: what to generate.
        workers: worker processes (each single-threaded); 1 runs in this process.
        progress: called in this process with sample increments (also for skipped shards).
        on_shard: called in this process with the record of each shard written by this run, in
            completion order (an exception raised here stops the run; finished shards are kept).
        executor: where shards are built (:class:`~imipath.parallel.Executor`; default the local
            pool). Under Ray the workers return each shard's arrays and this process writes the
            files, so the nodes need no shared disk; progress then advances per shard.

    Returns:
        The manifest (also written to ``out/manifest.json``).

    Raises:
        ConfigError: ``workers < 1``, an empty ``out``, a folder in use by another run or
            holding another dataset.
        DatasetError: a shard could not be generated.
    """
    workers = _int("workers", workers, 1)
    root = check_out_path(out)
    fp = fingerprint(config)
    with folder_lock(root):
        _check_plan(root, config, fp)
        return _generate(root, config, fp, workers, progress, on_shard, executor)


def _generate(
    root: Path,
    config: GenerateConfig,
    fp: str,
    workers: int,
    progress: Callable[[int], None] | None,
    on_shard: Callable[[ShardRecord], None] | None,
    executor: Executor | None,
) -> dict[str, Any]:
    global _PROGRESS
    infos: dict[tuple[str, int], dict[str, Any]] = {}
    todo: list[tuple[str, int]] = []
    for split in SPLITS:
        for s in range(len(config.shard_targets(split))):
            info = _valid_existing(root, split, s, fp)
            if info is None:
                todo.append((split, s))
            else:
                infos[(split, s)] = info
                if progress is not None:
                    progress(int(info["record"]["samples"]))
    logger.info("%d shards to build, %d already done in %s", len(todo), len(infos), root)

    def finished(key: tuple[str, int], info: dict[str, Any]) -> None:
        infos[key] = info
        if on_shard is not None:
            on_shard(ShardRecord.from_dict(info["record"]))

    cfg = config.to_dict()
    if executor is not None and executor.kind == "ray":
        tasks = [(cfg, split, s) for split, s in todo]
        for (_, split, s), (arrays, stats) in run_unordered(
            _shard_arrays, tasks, workers=workers, executor=executor
        ):
            info = store_shard(
                root, arrays, fov=config.fov, split=split, index=s, fingerprint=fp, stats=stats
            )
            if progress is not None:
                progress(int(info["record"]["samples"]))
            finished((split, s), info)
    elif workers == 1 or len(todo) <= 1:
        _PROGRESS = progress
        try:
            for key in todo:
                finished(key, _make_shard(str(root), cfg, key[0], key[1], fp))
        finally:
            _PROGRESS = None
    else:
        _run_pool(root, cfg, fp, todo, min(workers, len(todo)), progress, finished)
    manifest = build_manifest(config, fp, infos)
    write_json(root / MANIFEST, manifest)
    return manifest


def _run_pool(
    root: Path,
    cfg: dict[str, Any],
    fp: str,
    todo: list[tuple[str, int]],
    workers: int,
    progress: Callable[[int], None] | None,
    finished: Callable[[tuple[str, int], dict[str, Any]], None],
) -> None:
    """Build ``todo`` on ``workers`` spawned processes, draining their progress queue."""
    queue = multiprocessing.get_context("spawn").Queue()
    with spawning():
        pool = local_pool(workers, _worker_init, (queue,))
        futures: dict[Future[dict[str, Any]], tuple[str, int]] = {
            pool.submit(_make_shard, str(root), cfg, split, s, fp): (split, s) for split, s in todo
        }
    with pool:
        pending = set(futures)
        try:
            while pending:
                done, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
                _drain(queue, progress)
                for fut in done:
                    finished(futures[fut], fut.result())
        except BaseException:
            for fut in pending:
                fut.cancel()
            stop_workers(pool)  # a shard being built is not waited for
            raise
        finally:
            _drain(queue, progress)
    # A worker's queue puts travel through a feeder thread, flushed when the worker exits: only
    # after the pool has shut down is every count in the pipe.
    _drain(queue, progress)


def _drain(queue: Any, progress: Callable[[int], None] | None) -> None:
    while True:
        try:
            n = queue.get_nowait()
        except Empty:
            return
        if progress is not None:
            progress(int(n))


__all__ = [
    "PLAN_FILE",
    "SPLITS",
    "TRAIN_SEED_TAG",
    "MAP_SOURCES",
    "GenerateConfig",
    "build_manifest",
    "build_shard",
    "decode_map_id",
    "draw_instance",
    "fingerprint",
    "generate_dataset",
    "instance_of_map",
    "map_id",
    "map_seed",
    "shard_demonstrations",
    "split_instances",
]
