"""How suite instances are made: generated maps, MovingAI rows, MP test maps, the authors' maps;
and :func:`load_suite`, which reads a stored suite or builds a data suite.

Every builder is deterministic: the same spec (and, for data suites, the same data files) gives
the same instances, seeded from the evaluation seed of :mod:`imipath.evaluation.suites`.
"""

from __future__ import annotations

import logging
from collections import defaultdict
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from imipath.data.sources import MP_FAMILIES, default_data_dir
from imipath.errors import ConfigError, MapFormatError, QueryError
from imipath.evaluation.suites import (
    GENERATED_FAMILIES,
    SUITE_SIZE,
    Suite,
    SuiteInstance,
    SuiteSpec,
    read_stored_suite,
    suite_checksum,
    suite_spec,
)
from imipath.registry import Entry

if TYPE_CHECKING:
    from imipath.grid.scenarios import Scenario

logger = logging.getLogger(__name__)


def _frozen(grid: np.ndarray) -> np.ndarray:
    """A read-only C-contiguous bool copy of ``grid`` (``grid`` itself when it already is one
    and owns its data)."""
    if (
        isinstance(grid, np.ndarray)
        and grid.dtype == np.bool_
        and grid.flags.c_contiguous
        and grid.flags.owndata
        and not grid.flags.writeable
    ):
        return grid
    out = np.array(grid, dtype=bool, copy=True, order="C")
    out.setflags(write=False)
    return out


def _queried(
    i: int, grid: np.ndarray, start: Sequence[int], goal: Sequence[int], seed: int, family: str
) -> SuiteInstance:
    """Instance ``i``: ``grid`` frozen (:func:`_frozen`), ``start`` and ``goal`` as int cells."""
    return SuiteInstance(
        index=i,
        grid=_frozen(grid),
        start=(int(start[0]), int(start[1])),
        goal=(int(goal[0]), int(goal[1])),
        seed=seed,
        family=family,
    )


def make_suite(spec: SuiteSpec, instances: list[SuiteInstance], params: dict[str, Any]) -> Suite:
    """A :class:`Suite` of ``spec`` from its instances (maps made read-only), with its checksum,
    ``params`` (how it was built) next to the suite's seed and the spec's extra table columns
    (``metrics``); for suite builders, custom ones too."""
    done = tuple(replace(inst, grid=_frozen(inst.grid)) for inst in instances)
    return Suite(
        name=spec.name,
        version=spec.version,
        checksum=suite_checksum(done),
        instances=done,
        description=spec.description,
        params={"seed": spec.seed_sequence().entropy, "min_distance": spec.min_distance, **params},
        metrics=spec.metrics,
    )


# --- generated suites --------------------------------------------------------------------------


def build_generated_instance(spec: SuiteSpec, i: int) -> SuiteInstance:
    """Instance ``i`` of a generated suite, built alone (the same as inside the whole suite).

    Its map is a test map by content (:func:`~imipath.data.holdout.content_split`), so no
    training or validation dataset holds it; maps of the held-out families, which no training
    dataset holds at all, are drawn as they come.
    """
    from imipath.data.holdout import HELDOUT_FAMILIES, generate_in_split
    from imipath.grid.sampling import generate_instance

    draw, seed = spec.instance_seeds(i)
    family = GENERATED_FAMILIES[i % len(GENERATED_FAMILIES)]
    rng = np.random.default_rng(draw)
    if family in HELDOUT_FAMILIES:
        inst = generate_instance(family, spec.size, rng=rng, min_distance=spec.min_distance)
    else:
        inst = generate_in_split(family, spec.size, "test", rng=rng, min_distance=spec.min_distance)
    return _queried(i, inst.grid, inst.start, inst.goal, seed, family)


def build_generated_suite(spec: SuiteSpec, n: int = SUITE_SIZE) -> Suite:
    """Build a generated suite from scratch (what ``scripts/build_suites.py`` stores)."""
    if spec.kind != "generated":
        raise ConfigError(f"suite {spec.name!r} is built from external data, not generated")
    instances = [build_generated_instance(spec, i) for i in range(n)]
    return make_suite(
        spec,
        instances,
        {
            "size": spec.size,
            "families": list(GENERATED_FAMILIES),
            "family_rule": "instance i has family families[i % 10]",
            "generator": "imipath.grid.sampling.generate_instance (default family parameters)",
            "holdout": "maps redrawn until test maps by content (imipath.data.holdout), "
            "except the held-out families",
            "corner_cutting": False,
        },
    )


# --- data suites -------------------------------------------------------------------------------


def build_data_suite(spec: SuiteSpec, data_dir: Path) -> Suite:
    """Build a suite from the external data folder.

    Raises:
        ConfigError: when the folder lacks the files the suite needs.
    """
    builders = {
        "movingai": _movingai,
        "movingai_long": _movingai_long,
        "mp_test": _mp_test,
        "authors10": _authors10,
        "paper": _paper,
    }
    return builders[spec.kind](spec, data_dir)


def _need(folder: Path, spec: SuiteSpec) -> Path:
    if not folder.is_dir():
        raise ConfigError(f"suite {spec.name!r} needs the data folder {folder}, which is missing")
    return folder


def _spread(n_items: int, k: int) -> list[int]:
    """``k`` distinct indices spread evenly over ``0 .. n_items - 1`` (all of them if fewer)."""
    if k >= n_items:
        return list(range(n_items))
    return sorted({int(round(x)) for x in np.linspace(0, n_items - 1, k)})


def _quotas(n_groups: int, total: int) -> list[int]:
    base, extra = divmod(total, n_groups)
    return [base + (1 if g < extra else 0) for g in range(n_groups)]


def _scenario_rows(
    spec: SuiteSpec, data_dir: Path, side: Callable[[int], bool]
) -> dict[Path, list[tuple[int, int, Scenario]]]:
    """The usable scenario rows of every MovingAI map whose longer side passes ``side``, by map:
    ``{map path: [(bucket, row, Scenario), ...]}``. Rows of unreachable pairs and with
    ``start == goal`` are left out, and so are the maps that training crops come from (Berlin, the
    city of the datasets' train and val splits).

    Raises:
        ConfigError: the data folder is missing or holds no such row.
    """
    from imipath.data.sources import CITY_FILES
    from imipath.grid.scenarios import read_scen, resolve_scen_map

    folder = _need(data_dir / "movingai", spec)
    training = {Path(CITY_FILES["train"]).stem, Path(CITY_FILES["val"]).stem}
    rows: dict[Path, list[tuple[int, int, Scenario]]] = defaultdict(list)
    for scen_path in sorted(folder.glob("*.scen")):
        for sc in read_scen(scen_path):
            if not side(max(sc.width, sc.height)) or sc.is_unreachable or sc.start == sc.goal:
                continue
            map_path = resolve_scen_map(scen_path, sc)
            if map_path.stem.removesuffix("_crlf") in training:
                continue
            rows[map_path].append((sc.bucket, sc.index, sc))
    if not rows:
        raise ConfigError(f"no MovingAI scenario rows for suite {spec.name!r} in {folder}")
    return dict(sorted(rows.items(), key=lambda item: item[0].name))


def _interleaved(spec: SuiteSpec, picked: dict[Path, list[Scenario]], rule: str | None) -> Suite:
    """The suite of the rows picked per map, interleaving the maps (rank by rank); ``rule`` (how
    the rows were picked) is recorded in its params."""
    from imipath.grid.formats import load_map

    grids = {p: _frozen(load_map(p)) for p in picked}
    instances: list[SuiteInstance] = []
    for rank in range(max(len(chosen) for chosen in picked.values())):
        for map_path, chosen in picked.items():
            if rank >= len(chosen):
                continue
            sc = chosen[rank]
            _, seed = spec.instance_seeds(len(instances))
            instances.append(
                SuiteInstance(
                    index=len(instances),
                    grid=grids[map_path],
                    start=sc.start,
                    goal=sc.goal,
                    seed=seed,
                    family=map_path.stem,
                    optimal=float(sc.optimal),
                )
            )
    return make_suite(
        spec, instances, {"source": "movingai", "maps": [p.name for p in picked], "rule": rule}
    )


def _movingai(spec: SuiteSpec, data_dir: Path) -> Suite:
    """Scenario rows of the maps of side ``spec.size``, spread over maps and buckets.

    Each map gets an equal share of the 100 rows; inside a map the rows, sorted by (bucket, row),
    are taken at evenly spaced positions, so every difficulty bucket is represented. Rows of
    unreachable pairs and with ``start == goal`` are left out, and so are the maps that training
    crops come from (Berlin, the city of the datasets' train and val splits). Instances
    interleave the maps.
    """
    rows = _scenario_rows(spec, data_dir, lambda side: side == spec.size)
    picked: dict[Path, list[Scenario]] = {}
    for map_path, quota in zip(rows, _quotas(len(rows), SUITE_SIZE), strict=True):
        ordered = sorted(rows[map_path], key=lambda t: (t[0], t[1]))
        picked[map_path] = [ordered[j][2] for j in _spread(len(ordered), quota)]
    return _interleaved(spec, picked, _movingai.__doc__)


LONG_ROWS_PER_MAP = 20
"""Rows per map of the long-query suite."""


def _movingai_long(spec: SuiteSpec, data_dir: Path) -> Suite:
    """The longest queries: on every map whose longer side is at least ``spec.size``, the 20
    scenario rows with the longest optimal lengths (the top buckets; ties by row order).

    Unreachable rows, ``start == goal`` and the training city (Berlin) are left out; instances
    interleave the maps, and the optimum of each row is its reference.
    """
    rows = _scenario_rows(spec, data_dir, lambda side: side >= spec.size)
    picked = {
        map_path: [
            t[2] for t in sorted(found, key=lambda t: (-t[2].optimal, t[1]))[:LONG_ROWS_PER_MAP]
        ]
        for map_path, found in rows.items()
    }
    return _interleaved(spec, picked, _movingai_long.__doc__)


def _sampled(spec: SuiteSpec, i: int, grid: np.ndarray, family: str) -> SuiteInstance | None:
    """Instance ``i`` with a query sampled on ``grid``, or None when the map admits none."""
    from imipath.grid.sampling import sample_query

    draw, seed = spec.instance_seeds(i)
    try:
        start, goal = sample_query(
            grid, rng=np.random.default_rng(draw), min_distance=spec.min_distance
        )
    except QueryError:
        return None
    return _queried(i, grid, start, goal, seed, family)


def _mp_test(spec: SuiteSpec, data_dir: Path) -> Suite:
    """Instance ``i``: family ``MP_FAMILIES[i % 8]``, the next unused test map of that family."""
    from imipath.grid.formats import read_mpd_split

    folder = _need(data_dir / "mpd32", spec)
    splits = {}
    for fam in MP_FAMILIES:
        path = folder / f"{fam}_032_moore_c8.npz"
        if not path.is_file():
            raise ConfigError(f"suite {spec.name!r} needs {path}, which is missing")
        splits[fam] = read_mpd_split(path, "test")
    cursor = dict.fromkeys(MP_FAMILIES, 0)
    instances: list[SuiteInstance] = []
    while len(instances) < SUITE_SIZE:
        fam = MP_FAMILIES[len(instances) % len(MP_FAMILIES)]
        maps = splits[fam]
        inst = None
        while inst is None:
            if cursor[fam] >= len(maps):
                raise MapFormatError(f"too few test maps with a valid query in family {fam}")
            inst = _sampled(spec, len(instances), maps[cursor[fam]], f"{fam}/{cursor[fam]}")
            cursor[fam] += 1
        instances.append(inst)
    return make_suite(spec, instances, {"source": "mpd32 test split", "rule": _mp_test.__doc__})


def _authors10(spec: SuiteSpec, data_dir: Path) -> Suite:
    """100 of the authors' maps at evenly spaced positions of their sorted file list.

    A map that admits no query at the minimum distance is replaced by the next file in the list.
    """
    from imipath.grid.formats import load_map

    folder = _need(data_dir / "imipath_official_maps", spec)
    files = sorted(folder.glob("*.txt"))
    if len(files) < SUITE_SIZE:
        raise ConfigError(f"suite {spec.name!r} needs {SUITE_SIZE} maps in {folder}")
    instances: list[SuiteInstance] = []
    used: set[int] = set()
    for pos in _spread(len(files), SUITE_SIZE):
        inst = None
        while inst is None:
            if len(used) == len(files):
                raise MapFormatError(f"too few maps with a valid query in {folder}")
            while pos in used:
                pos = (pos + 1) % len(files)
            used.add(pos)
            inst = _sampled(spec, len(instances), load_map(files[pos]), files[pos].stem)
        instances.append(inst)
    return make_suite(
        spec, instances, {"source": "imipath_official_maps", "rule": _authors10.__doc__}
    )


def load_suite(name: str, data_dir: str | Path | None = None) -> Suite:
    """Load a suite by name.

    Args:
        name: one of :func:`list_suites`.
        data_dir: the external data folder for data suites (default :func:`default_data_dir`);
            ignored by stored suites.

    Raises:
        ConfigError: unknown name, or a data suite whose data folder is missing.
        MapFormatError: a stored suite file that is missing or fails its checksum.
    """
    spec = suite_spec(name)
    if spec.kind == "custom":
        build = Entry(name, spec.builder).load()
        suite: Suite = build(spec, None if data_dir is None else Path(data_dir))
        return suite
    if spec.kind == "dynamic":
        from imipath.evaluation.dynamic import scene_suite

        return scene_suite(spec)
    if not spec.needs_data:
        return read_stored_suite(name)
    folder = Path(data_dir) if data_dir is not None else default_data_dir()
    if not folder.is_dir():
        raise ConfigError(
            f"suite {name!r} is built from the external data folder, which was not found at "
            f"{folder}; pass data_dir (CLI: --data-dir) pointing at the shared data"
        )
    return build_data_suite(spec, folder)


HOLDOUT_MIN_SIDE = 20
"""Paper suites of this side or more redraw every crop that is a window of a training map; at
11 and 15 small windows recur naturally, so those suites keep them and flag them."""


def _paper(spec: SuiteSpec, data_dir: Path) -> Suite:
    """Instance ``i``: group ``DATASET_GROUPS[i % 17]``, a crop of side ``spec.size`` of a map of
    that group's test split (motion planning PNGs max-pooled to 64x64, MP dataset 32x32 maps,
    Boston), map, corner and query drawn from the instance's seed; the crop is redrawn until its
    start and goal lie in one component at octile distance ``>= min_distance`` and, at sides
    ``>= 20``, until it is no window of a training map. ``params["seen"]`` lists the instances
    whose grid is a window of a training map (none at sides ``>= 20``)."""
    from imipath.data.sources import (
        DATASET_GROUPS,
        PNG_SIDE,
        dataset_maps,
        draw_crop_instance,
        train_windows,
    )

    maps = dataset_maps(str(data_dir), "test")
    seen_windows = train_windows(str(data_dir), spec.size)
    reject = seen_windows.__contains__ if spec.size >= HOLDOUT_MIN_SIDE else None
    instances: list[SuiteInstance] = []
    crops: list[list[Any]] = []
    seen: list[int] = []
    for i in range(SUITE_SIZE):
        draw, seed = spec.instance_seeds(i)
        group = DATASET_GROUPS[i % len(DATASET_GROUPS)]
        try:
            inst, crop = draw_crop_instance(
                maps,
                group,
                spec.size,
                rng=np.random.default_rng(draw),
                min_distance=spec.min_distance,
                reject=reject,
            )
        except QueryError as exc:
            raise MapFormatError(f"suite {spec.name!r}, instance {i}: {exc}") from None
        if inst.grid in seen_windows:
            seen.append(i)
        instances.append(_queried(i, inst.grid, inst.start, inst.goal, seed, group))
        crops.append([crop.source, crop.row, crop.col])
    return make_suite(
        spec,
        instances,
        {
            "source": "test splits: motion_planning_datasets/*/test, mpd32 arr_8, Boston_2_256",
            "size": spec.size,
            "png_side": PNG_SIDE,
            "crops": crops,
            "seen": seen,
            "rule": _paper.__doc__,
        },
    )
