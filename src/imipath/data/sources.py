"""Map crops from the public datasets (the paper's training and benchmark maps).

The paper trains on observations of maps from public datasets and tests zero-shot on held-out
maps. This module cuts square crops from the external data folder (``../shared/data``, see
:func:`default_data_dir`), split by file and then by content (:mod:`imipath.data.holdout`), so
that no training map equals a validation or test map after pooling:

- ``motion_planning/FAMILY``: the PNGs of ``motion_planning_datasets/FAMILY/{train,validation,
  test}/`` (800 / 100 / 100 per family);
- ``mpd32/FAMILY``: the maps of ``mpd32/FAMILY_032_moore_c8.npz``, ``arr_0`` / ``arr_4`` /
  ``arr_8`` (800 / 100 / 100);
- ``city``: ``movingai/Berlin_1_256.map`` rows 0-191 (train) and rows 192-255 (val),
  ``movingai/Boston_2_256.map`` (test).

``FAMILY`` is one of the eight motion planning families (:data:`MP_FAMILIES`), so there are 17
groups (:data:`DATASET_GROUPS`). The 201x201 motion planning PNGs are first reduced to
:data:`PNG_SIDE` x :data:`PNG_SIDE` cells by max pooling (a cell is blocked when any pixel of its
footprint is): at full resolution their walls and trees are 20-50 pixels thick, so an 11-40
crop would mostly be free space or solid wall; at 64 the structures have the scale of the MP
dataset's 32x32 maps. ``Berlin_1_256_crlf.map`` is the same map as ``Berlin_1_256.map`` and is
never read.

Held out by content:

- The two gap families (``alternating_gaps``, ``shifting_gaps``, :data:`HELDOUT_FAMILIES`) have
  18-102 distinct maps among 800 training files, and every one of their test maps equals a
  training map; the pooled motion planning ``mazes`` and ``single_bugtrap`` and the MP
  dataset's ``single_bugtrap`` repeat one another window for window. These seven groups
  (:data:`HELDOUT_GROUPS`) are held out of training altogether (:data:`TRAINING_GROUPS`): the
  shipped models never saw them.
- In the other groups a map of a split is dropped when its content equals a map of a split of
  higher priority (test > val > train): the test splits are whole, the val splits lose the maps
  that equal a test map, the train splits those that equal a val or test map.

A crop of side ``s`` from a map of side ``S`` takes ``min(s, S)`` (the 32x32 maps cap the side at
32) at a top-left corner drawn uniformly; :func:`draw_crop_instance` redraws the map and the
corner until the crop admits a query at the minimum distance (and, where asked, until the crop
is no window of a training map: :func:`train_windows`).
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from imipath.data.holdout import HELDOUT_FAMILIES, WindowIndex, map_key
from imipath.errors import ConfigError, QueryError
from imipath.grid.sampling import Instance, sample_query

MP_FAMILIES: tuple[str, ...] = (
    "alternating_gaps",
    "bugtrap_forest",
    "forest",
    "gaps_and_forest",
    "mazes",
    "multiple_bugtraps",
    "shifting_gaps",
    "single_bugtrap",
)
"""The eight families of the motion planning dataset and of the MP dataset (file names)."""

DATASET_GROUPS: tuple[str, ...] = (
    *(f"motion_planning/{f}" for f in MP_FAMILIES),
    *(f"mpd32/{f}" for f in MP_FAMILIES),
    "city",
)
"""Map groups of the ``datasets`` source; map ``j`` of a shard has group ``groups[j % len]``."""

HELDOUT_GROUPS: tuple[str, ...] = (
    *(g for g in DATASET_GROUPS if g.partition("/")[2] in HELDOUT_FAMILIES),
    "motion_planning/mazes",
    "motion_planning/single_bugtrap",
    "mpd32/single_bugtrap",
)
"""Groups no training or validation crop comes from: the gap families, and the groups whose
maps repeat one another (96-100% of the pooled ``mazes`` and ``single_bugtrap`` test crops of
side 20 and 30 are windows of training maps, 87% of the MP dataset's ``single_bugtrap`` ones at
20; 59-69 of 100 ``single_bugtrap`` test maps equal training maps)."""

TRAINING_GROUPS: tuple[str, ...] = tuple(g for g in DATASET_GROUPS if g not in HELDOUT_GROUPS)
"""The 10 groups that training and validation crops come from (the default of ``generate``)."""

SPLITS: tuple[str, ...] = ("train", "val", "test")
"""Split names, as in :data:`imipath.data.generate.SPLITS`."""

PNG_SIDE = 64
"""Side, in cells, to which the 201x201 motion planning PNGs are max-pooled before cropping."""

CITY_FILES: dict[str, str] = {
    "train": "Berlin_1_256.map",
    "val": "Berlin_1_256.map",
    "test": "Boston_2_256.map",
}
"""The MovingAI city map of each split."""

CITY_ROWS: dict[str, tuple[int, int]] = {"train": (0, 192), "val": (192, 256), "test": (0, 256)}
"""Row band ``[low, high)`` of the city map that each split crops from (Berlin's two bands)."""

MAX_CROP_TRIES = 200
"""Crops drawn per map before :func:`draw_crop_instance` gives up."""

_PNG_FOLDER = {"train": "train", "val": "validation", "test": "test"}
_MPD_SPLIT = {"train": "train", "val": "validation", "test": "test"}


def default_data_dir() -> Path:
    """The external data folder ``../shared/data`` next to the repository root.

    Resolved from the source tree (``src/imipath/data`` -> repository root); for an installed
    package pass ``data_dir`` explicitly.
    """
    return Path(__file__).resolve().parents[3].parent / "shared" / "data"


def check_groups(groups: tuple[str, ...]) -> tuple[str, ...]:
    """Validate the group names of a training dataset.

    Raises:
        ConfigError: an empty tuple, an unknown name or a held-out group (the message lists the
            groups that training can use).
    """
    unknown = [g for g in groups if g not in DATASET_GROUPS]
    if not groups or unknown:
        raise ConfigError(
            f"unknown dataset map groups {unknown or '(none given)'}; "
            f"choose from {', '.join(TRAINING_GROUPS)}"
        )
    held = [g for g in groups if g in HELDOUT_GROUPS]
    if held:
        raise ConfigError(
            f"{', '.join(held)}: held out of training (their maps repeat across the splits, "
            f"see docs/data.md); choose from {', '.join(TRAINING_GROUPS)}"
        )
    return groups


def _pool(grid: np.ndarray, side: int) -> np.ndarray:
    """Max-pool a bool map ``(H, W)`` to ``(side, side)``: a cell is blocked if any pixel is."""
    rows = (np.arange(side) * grid.shape[0]) // side
    cols = (np.arange(side) * grid.shape[1]) // side
    out = np.logical_or.reduceat(np.logical_or.reduceat(grid, rows, axis=0), cols, axis=1)
    return np.ascontiguousarray(out)


def _png_files(data_dir: Path, family: str, split: str) -> list[Path]:
    folder = data_dir / "motion_planning_datasets" / family / _PNG_FOLDER[split]
    files = sorted(folder.glob("*.png"), key=lambda p: (len(p.stem), p.stem))
    if not files:
        raise ConfigError(f"no PNG maps in {folder}; pass --data-dir pointing at the shared data")
    return files


def _mpd_file(data_dir: Path, family: str) -> Path:
    path = data_dir / "mpd32" / f"{family}_032_moore_c8.npz"
    if not path.is_file():
        raise ConfigError(f"{path} is missing; pass --data-dir pointing at the shared data")
    return path


def _city_file(data_dir: Path, split: str) -> Path:
    path = data_dir / "movingai" / CITY_FILES[split]
    if not path.is_file():
        raise ConfigError(f"{path} is missing; pass --data-dir pointing at the shared data")
    return path


def source_files(data_dir: str | Path, split: str) -> list[Path]:
    """Every file a split reads, sorted (the city map of ``train`` and ``val`` is the same file,
    used in disjoint row bands)."""
    root = Path(data_dir)
    files = [p for f in MP_FAMILIES for p in _png_files(root, f, split)]
    files += [_mpd_file(root, f) for f in MP_FAMILIES]
    files.append(_city_file(root, split))
    return sorted(files)


def source_key(name: str) -> str:
    """The split-level identity of a :class:`SourceMap` name: the PNG file, ``ARCHIVE:SPLIT`` for
    a map of an MP dataset archive, the city map with its row band."""
    if name.startswith("mpd32/"):
        return name.partition("[")[0]
    return name


def split_keys(data_dir: str | Path, split: str) -> set[str]:
    """The :func:`source_key` of every map a split can crop from."""
    root = Path(data_dir)
    keys = {p.relative_to(root).as_posix() for f in MP_FAMILIES for p in _png_files(root, f, split)}
    keys |= {
        f"{_mpd_file(root, f).relative_to(root).as_posix()}:{_MPD_SPLIT[split]}"
        for f in MP_FAMILIES
    }
    low, high = CITY_ROWS[split]
    keys.add(f"{_city_file(root, split).relative_to(root).as_posix()}[rows {low}:{high}]")
    return keys


@lru_cache(maxsize=4)
def source_fingerprint(data_dir: str) -> str:
    """SHA-256 over the relative path and bytes of every file of the train, val and test splits."""
    root = Path(data_dir)
    digest = hashlib.sha256()
    seen: set[Path] = set()
    for split in SPLITS:
        for path in source_files(root, split):
            if path in seen:
                continue
            seen.add(path)
            digest.update(path.relative_to(root).as_posix().encode() + b"\0")
            digest.update(hashlib.sha256(path.read_bytes()).digest())
    return digest.hexdigest()


@dataclass(frozen=True)
class SourceMap:
    """One map a crop can come from.

    Attributes:
        grid: ``(H, W)`` bool, True = blocked (read-only).
        name: where it comes from: ``FOLDER/FILE`` relative to the data folder, with
            ``[index]`` for a map inside an MP dataset archive and ``[rows a:b]`` for a city band.
    """

    grid: np.ndarray
    name: str


@lru_cache(maxsize=16)
def _mpd_split(path: str, split: str) -> np.ndarray:
    from imipath.grid.formats import read_mpd_split

    maps = read_mpd_split(path, _MPD_SPLIT[split])
    maps.setflags(write=False)
    return maps


@lru_cache(maxsize=8192)
def _png_map(path: str) -> np.ndarray:
    from imipath.grid.formats import read_png

    grid = _pool(read_png(path), PNG_SIDE)
    grid.setflags(write=False)
    return grid


@lru_cache(maxsize=4)
def _city_band(path: str, low: int, high: int) -> np.ndarray:
    from imipath.grid.formats import load_map

    grid = np.ascontiguousarray(load_map(path)[low:high])
    grid.setflags(write=False)
    return grid


class DatasetMaps:
    """The maps of one split of the public datasets, held out by content, read lazily and cached
    per process.

    Map ``index`` of a group counts only the maps the split keeps: the test split keeps every
    file, val drops the maps equal to a test map, train those equal to a val or test map.

    Args:
        data_dir: the external data folder.
        split: ``"train"``, ``"val"`` or ``"test"``.
    """

    def __init__(self, data_dir: str | Path, split: str) -> None:
        if split not in SPLITS:
            raise ConfigError(f"split must be one of {', '.join(SPLITS)}, got {split!r}")
        self.root = Path(data_dir)
        if not self.root.is_dir():
            raise ConfigError(
                f"the data folder {self.root} was not found; pass --data-dir pointing at the "
                "shared data"
            )
        self.split = split
        self._png: dict[str, list[Path]] = {}
        self._kept: dict[str, list[int]] = {}
        self._banned: frozenset[bytes] | None = None

    def count(self, group: str) -> int:
        """Number of maps of ``group`` this split keeps."""
        return len(self._kept_of(group))

    def get(self, group: str, index: int) -> SourceMap:
        """Map ``index`` (``0 .. count(group) - 1``) of the maps of ``group`` this split keeps."""
        return self.raw_map(group, self._kept_of(group)[index])

    def raw_count(self, group: str) -> int:
        """Number of files (or archive entries) of ``group`` in this split, repeats included."""
        kind, _, family = group.partition("/")
        if kind == "motion_planning":
            return len(self._pngs(family))
        if kind == "mpd32":
            return int(_mpd_split(str(_mpd_file(self.root, family)), self.split).shape[0])
        return 1

    def _pngs(self, family: str) -> list[Path]:
        if family not in self._png:
            self._png[family] = _png_files(self.root, family, self.split)
        return self._png[family]

    def _kept_of(self, group: str) -> list[int]:
        if group not in self._kept:
            if self._banned is None:
                higher = SPLITS[SPLITS.index(self.split) + 1 :]
                self._banned = frozenset().union(*(content_keys(str(self.root), q) for q in higher))
            banned = self._banned
            self._kept[group] = [
                i
                for i in range(self.raw_count(group))
                if map_key(self.raw_map(group, i).grid) not in banned
            ]
        return self._kept[group]

    def raw_map(self, group: str, index: int) -> SourceMap:
        """File (or archive entry) ``index`` of ``group``, ``0 .. raw_count(group) - 1``."""
        kind, _, family = group.partition("/")
        if kind == "motion_planning":
            path = self._pngs(family)[index]
            return SourceMap(_png_map(str(path)), path.relative_to(self.root).as_posix())
        if kind == "mpd32":
            path = _mpd_file(self.root, family)
            maps = _mpd_split(str(path), self.split)
            name = f"{path.relative_to(self.root).as_posix()}:{_MPD_SPLIT[self.split]}[{index}]"
            return SourceMap(maps[index], name)
        path = _city_file(self.root, self.split)
        low, high = CITY_ROWS[self.split]
        name = f"{path.relative_to(self.root).as_posix()}[rows {low}:{high}]"
        return SourceMap(_city_band(str(path), low, high), name)


@lru_cache(maxsize=8)
def dataset_maps(data_dir: str, split: str) -> DatasetMaps:
    """The process-wide :class:`DatasetMaps` of a split (its file lists are read once)."""
    return DatasetMaps(data_dir, split)


@lru_cache(maxsize=4)
def content_keys(data_dir: str, split: str) -> frozenset[bytes]:
    """The :func:`~imipath.data.holdout.map_key` of every file of a split, all groups, repeats
    and held-out groups included."""
    maps = dataset_maps(data_dir, split)
    return frozenset(
        map_key(maps.raw_map(g, i).grid) for g in DATASET_GROUPS for i in range(maps.raw_count(g))
    )


def training_maps(data_dir: str | Path, split: str = "train") -> list[SourceMap]:
    """Every map ``split`` (``"train"`` or ``"val"``) keeps, over :data:`TRAINING_GROUPS` (what
    crops for training and validation come from)."""
    maps = dataset_maps(str(data_dir), split)
    return [maps.get(g, i) for g in TRAINING_GROUPS for i in range(maps.count(g))]


@lru_cache(maxsize=16)
def train_windows(data_dir: str, side: int) -> WindowIndex:
    """Every ``side x side`` window of the :func:`training_maps` (a few seconds to build)."""
    return WindowIndex([m.grid for m in training_maps(data_dir)], side)


@dataclass(frozen=True, kw_only=True)
class Crop:
    """Where a crop was cut: the source map's name and the top-left cell ``(row, col)``."""

    source: str
    row: int
    col: int
    side: int


def draw_crop_instance(
    maps: DatasetMaps,
    group: str,
    side: int,
    *,
    rng: np.random.Generator,
    min_distance: float,
    corner_cutting: bool = False,
    reject: Callable[[np.ndarray], bool] | None = None,
) -> tuple[Instance, Crop]:
    """A square crop of a random map of ``group`` with a query on it.

    Draws, up to :data:`MAX_CROP_TRIES` times: a map uniformly from the split's maps of
    ``group``, a top-left corner uniformly, and a query (:func:`~imipath.grid.sampling.
    sample_query` with ``min_distance`` cells; its start and goal lie in one component). A crop
    for which ``reject(grid)`` is true is drawn again before its query.

    Args:
        maps: the split's maps.
        group: one of :data:`DATASET_GROUPS`.
        side: wanted crop side (capped at the source map's side).
        rng: the random source.
        min_distance: smallest octile start-goal distance, in cells.
        corner_cutting: the diagonal-move rule of the query.
        reject: crops to draw again (for example the windows of training maps).

    Returns:
        ``(instance, crop)``; the instance's ``family`` is ``group``.

    Raises:
        QueryError: no crop admitted a query.
    """
    n = maps.count(group)
    last: QueryError | None = None
    for _ in range(MAX_CROP_TRIES):
        source = maps.get(group, int(rng.integers(n)))
        h, w = source.grid.shape
        s = min(side, h, w)
        r0 = int(rng.integers(h - s + 1))
        c0 = int(rng.integers(w - s + 1))
        grid = np.ascontiguousarray(source.grid[r0 : r0 + s, c0 : c0 + s])
        if reject is not None and reject(grid):
            continue
        try:
            start, goal = sample_query(
                grid,
                rng=rng,
                min_distance=min_distance * s / side,
                corner_cutting=corner_cutting,
            )
        except QueryError as err:
            last = err
            continue
        inst = Instance(
            grid=grid, start=start, goal=goal, family=group, corner_cutting=corner_cutting
        )
        return inst, Crop(source=source.name, row=r0, col=c0, side=s)
    why = last or "every crop was rejected"
    raise QueryError(f"no crop of {group} ({maps.split}) admitted a query (last: {why})")


__all__ = [
    "CITY_FILES",
    "CITY_ROWS",
    "DATASET_GROUPS",
    "HELDOUT_GROUPS",
    "MP_FAMILIES",
    "PNG_SIDE",
    "TRAINING_GROUPS",
    "Crop",
    "DatasetMaps",
    "SourceMap",
    "check_groups",
    "content_keys",
    "dataset_maps",
    "draw_crop_instance",
    "source_files",
    "source_key",
    "split_keys",
    "source_fingerprint",
    "train_windows",
    "training_maps",
]
