"""Benchmark suites: named, versioned sets of fixed instances.

A suite is a tuple of :class:`SuiteInstance` (map, start, goal, per-instance seed), the same for
every method. Two kinds exist:

- **Stored suites** (``fov``, ``small``, ``medium``, ``medium_large``, ``large``, ``x64``,
  ``x128``): 100 instances each on procedurally generated maps, shipped as package data in
  ``imipath/evaluation/suite_data/`` (``NAME.npz`` with the packed maps and queries, ``NAME.json``
  with the manifest: name, version, seed, generator parameters, families and checksum).
  ``scripts/build_suites.py`` regenerates them; a golden test checks that the stored files equal a
  fresh build.
- **Data suites** (``movingai32``, ``movingai64``, ``movingai256``, ``movingai_long`` (the 20
  longest scenario rows of every map of side >= 256), ``mp_test``, ``authors10``,
  and the paper's benchmark maps ``paper_fov``, ``paper_small``, ``paper_medium``,
  ``paper_medium_large``, ``paper_large``): built at load time from the external data folder
  (``../shared/data`` next to the repository, or ``data_dir``); never stored in the repository.
  The paper suites are crops of the test splits only (:mod:`imipath.data.sources`), and from
  side 20 no crop is a window of a training map.

Held out by content (``docs/data.md``): no suite map equals a map that training can draw. A
generated suite's maps are test maps by content (:func:`imipath.data.holdout.content_split`),
apart from the held-out families, which no training dataset holds; ``movingai256`` leaves out
Berlin, the training city. ``tests/test_leakage.py`` checks every suite.

Held-out seeds (the rule every data generator of the project follows):
    Evaluation seeds are ``numpy.random.SeedSequence([EVAL_SEED_TAG, suite_index])`` with
    ``EVAL_SEED_TAG = 0xE7A1``. Instance ``i`` of a suite uses the child
    ``SeedSequence([EVAL_SEED_TAG, suite_index], spawn_key=(i,))`` (what ``spawn`` hands out), which
    spawns two grandchildren: the first draws the map and the query, the second gives the
    instance's planner seed. Training and validation data must never build a ``SeedSequence``
    whose entropy starts with ``EVAL_SEED_TAG`` (nor use ``0xE7A1`` as an integer seed); they are
    free to use any other seed. Instance ``i`` is therefore the same whatever the suite size.

Every suite mixes its map families evenly: instance ``i`` of a generated suite has family
``GENERATED_FAMILIES[i % 10]`` (the 8 motion-planning families, random obstacles, rooms). Start
and goal lie in the same connected component at octile distance at least ``min_distance``
(``3`` for the 11x11 suite, ``size / 3`` otherwise).
"""

from __future__ import annotations

import hashlib
import json
import logging
from dataclasses import asdict, dataclass, field, replace
from functools import partial
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from imipath.errors import ConfigError, MapFormatError
from imipath.grid.core import Cell
from imipath.grid.generators import DATASET_FAMILIES
from imipath.grid.scene import Scene, scene_to_dict
from imipath.registry import Registry

logger = logging.getLogger(__name__)

EVAL_SEED_TAG = 0xE7A1
"""First entropy word of every evaluation seed; reserved (see the module docstring)."""

SUITE_FORMAT = 1
"""Version of the stored ``.npz`` + ``.json`` layout."""

SUITE_SIZE = 100
"""Instances per suite."""

DATA_FOLDER = "suite_data"
"""Folder of :mod:`imipath.evaluation` that holds the stored suites."""

GENERATED_FAMILIES: tuple[str, ...] = (*DATASET_FAMILIES, "random_obstacles", "rooms")
"""Map families of the generated suites, in the order instances cycle through them."""


@dataclass(frozen=True, kw_only=True)
class SuiteInstance:
    """One benchmark query.

    Attributes:
        index: position in the suite, ``0 .. len(suite) - 1``.
        grid: the map ``(H, W)`` bool, True = blocked (read-only).
        start: start cell ``(row, col)``.
        goal: goal cell ``(row, col)``.
        seed: the instance's planner seed (seeds stochastic planners; ``0 .. 2**63 - 1``).
        family: the map family (generated suites) or the map's name (data suites).
        optimal: the known optimal length, where the source gives one (MovingAI rows), else None.
        scene: the dynamic scene of a scene suite (its static map is ``grid``, its start and
            goal are ``start`` and ``goal``), or None: the runner plays it as an episode
            (``planner.plan_scene``) instead of a query.
    """

    index: int
    grid: np.ndarray
    start: Cell
    goal: Cell
    seed: int
    family: str
    optimal: float | None = None
    scene: Scene | None = None

    def rng(self) -> np.random.Generator:
        """A fresh generator from the instance seed (the same in every process)."""
        return np.random.default_rng(self.seed)


@dataclass(frozen=True, kw_only=True)
class Suite:
    """A named, versioned tuple of instances.

    Attributes:
        name: the suite's name (a key of :func:`list_suites`).
        version: bumped whenever the instances change.
        checksum: SHA-256 (hex) of the instances' arrays (see :func:`suite_checksum`); it
            identifies the full suite, also after :meth:`head`.
        instances: the queries.
        description: one line for ``imipath bench --list``.
        params: how the suite was built (seed, generator parameters, sources).
        limit: the number of leading instances kept by :meth:`head`, or None for all.
        metrics: the extra columns of its tables (:attr:`SuiteSpec.metrics`; ``""``: none).
    """

    name: str
    version: int
    checksum: str
    instances: tuple[SuiteInstance, ...]
    description: str = ""
    params: dict[str, Any] = field(default_factory=dict)
    limit: int | None = None
    metrics: str = ""

    def __len__(self) -> int:
        return len(self.instances)

    @property
    def scenes(self) -> bool:
        """True for a scene suite: its instances are dynamic scenes, played as episodes."""
        return any(inst.scene is not None for inst in self.instances)

    def head(self, n: int) -> Suite:
        """The suite's first ``n`` instances (same name, version and checksum).

        Raises:
            ConfigError: when ``n < 1``.
        """
        if n < 1:
            raise ConfigError(f"a suite limit must be at least 1, got {n}")
        if n >= len(self.instances):
            return self
        return replace(self, instances=self.instances[:n], limit=n)


@dataclass(frozen=True, kw_only=True)
class SuiteSpec:
    """How a suite is made.

    Attributes:
        name: suite name.
        index: the suite's index in its evaluation seed ``[EVAL_SEED_TAG, index]``.
        kind: ``"generated"`` (stored package data), a data source key (``"movingai"``,
            ``"mp_test"``, ``"authors10"``, ``"paper"``), built from the external data folder,
            ``"dynamic"`` (stored dynamic scenes, :mod:`imipath.evaluation.dynamic`), or
            ``"custom"``: built by ``builder``.
        size: map side in cells (generated, ``movingai``, ``mp_test``, ``authors10``).
        min_distance: smallest octile start-goal distance of sampled queries (cells).
        version: suite version.
        description: one line for listings.
        builder: with ``kind="custom"``, ``"package.module:function"``, called as
            ``function(spec, data_dir)`` (``data_dir`` may be None) to return the
            :class:`Suite`.
        metrics: extra columns of the suite's tables: ``""`` (none) or ``"pogema"`` (POGEMA's
            ISR, CSR, SoC and makespan, :data:`imipath.evaluation.metrics.POGEMA_COLUMNS`).
    """

    name: str
    index: int
    kind: str
    size: int
    min_distance: float
    version: int = 1
    description: str = ""
    builder: str = ""
    metrics: str = ""

    @property
    def needs_data(self) -> bool:
        """True when the suite is built from the external data folder."""
        return self.kind not in ("generated", "custom", "dynamic")

    def seed_sequence(self) -> np.random.SeedSequence:
        """The suite's root seed ``SeedSequence([EVAL_SEED_TAG, index])``."""
        return np.random.SeedSequence([EVAL_SEED_TAG, self.index])

    def instance_seeds(self, i: int) -> tuple[np.random.SeedSequence, int]:
        """The map/query seed and the planner seed of instance ``i``."""
        child = np.random.SeedSequence([EVAL_SEED_TAG, self.index], spawn_key=(i,))
        draw, run = child.spawn(2)
        return draw, int(run.generate_state(1, np.uint64)[0] >> np.uint64(1))


def _spec(name: str, index: int, kind: str, size: int, label: str, version: int) -> SuiteSpec:
    """A built-in suite: its query distance and description follow from its kind."""
    min_distance = 0.0 if kind.startswith("movingai") else 3.0 if size <= 11 else size / 3.0
    description = {
        "generated": f"{label}: {SUITE_SIZE} generated {size}x{size} maps, 10 families",
        "movingai": f"MovingAI {label}: scenario rows spread over maps and buckets",
        "movingai_long": f"MovingAI {label}: the 20 longest scenario rows of every map",
        "paper": f"paper {label}: {SUITE_SIZE} {size}x{size} crops of the datasets' test "
        "splits (motion planning, MP dataset, Boston)",
    }.get(kind, label)
    return SuiteSpec(
        name=name, index=index, kind=kind, size=size, min_distance=min_distance,
        description=description, version=version,
    )  # fmt: skip


SUITES: Registry[SuiteSpec] = Registry(
    "suite", group="imipath.suites", listing="imipath bench --list"
)
"""Every suite by name, as Gymnasium registers environments: the entry point builds the
:class:`SuiteSpec` (here :class:`SuiteSpec` with the spec's fields bound). Other packages add a
suite with ``SUITES.register(name, partial(SuiteSpec, name=name, index=..., kind="custom",
builder="pkg.mod:fn", size=..., min_distance=...))`` (``fn(spec, data_dir) -> Suite``) or
through the ``imipath.suites`` entry-point group."""
for _row in (
    ("fov", 0, "generated", 11, "FoV scale", 2),
    ("small", 1, "generated", 15, "Small", 2),
    ("medium", 2, "generated", 20, "Medium", 2),
    ("medium_large", 3, "generated", 25, "Medium-Large", 2),
    ("large", 4, "generated", 30, "Large", 2),
    ("x64", 5, "generated", 64, "64x64", 2),
    ("x128", 6, "generated", 128, "128x128", 2),
    ("movingai32", 16, "movingai", 32, "32x32 maps", 1),
    ("movingai64", 17, "movingai", 64, "64x64 maps", 1),
    ("movingai256", 18, "movingai", 256, "256x256 city maps", 2),
    ("movingai_long", 26, "movingai_long", 256, "long queries on maps of side >= 256", 1),
    ("mp_test", 19, "mp_test", 32,
     "MP dataset 32x32 test split: 100 maps over 8 families, sampled queries", 1),
    ("authors10", 20, "authors10", 10,
     "100 of the ImiPath authors' 10x10 maps, sampled queries", 1),
    ("paper_fov", 21, "paper", 11, "FoV scale", 1),
    ("paper_small", 22, "paper", 15, "Small", 1),
    ("paper_medium", 23, "paper", 20, "Medium", 2),
    ("paper_medium_large", 24, "paper", 25, "Medium-Large", 2),
    ("paper_large", 25, "paper", 30, "Large", 2),
):  # fmt: skip
    _spec_of_row = _spec(*_row)
    SUITES.register(
        _spec_of_row.name, partial(SuiteSpec, **asdict(_spec_of_row)),
        description=_spec_of_row.description,
    )  # fmt: skip

POGEMA_SUITES: tuple[tuple[str, int, int, str], ...] = tuple(
    (f"pogema-{kind}{side}", 50 + 2 * i + (kind == "maze"), side, kind)
    for i, side in enumerate((16, 32, 64))
    for kind in ("random", "maze")
)
"""The POGEMA suites (name, seed index, side, kind), built by
:mod:`imipath.integrations.pogema` (needs ``imipath[pogema]`` in its own environment): POGEMA's
random grids (density 0.3, its start and target) or our maze-like maps, single agent; run them
at ``--connectivity 4`` (docs/pogema.md). Their tables carry POGEMA's metrics too
(``metrics="pogema"``)."""
for _name, _index, _size, _kind in POGEMA_SUITES:
    _text = (
        f"{SUITE_SIZE} POGEMA random grids {_size}x{_size}, density 0.3 (imipath[pogema])"
        if _kind == "random"
        else f"{SUITE_SIZE} maze-like maps {_size}x{_size} of the POGEMA comparison "
        "(imipath[pogema])"
    )
    SUITES.register(
        _name,
        partial(
            SuiteSpec, name=_name, index=_index, kind="custom", size=_size, min_distance=0.0,
            description=_text, builder=f"imipath.integrations.pogema:{_kind}_suite",
            metrics="pogema",
        ),
        description=_text,
    )  # fmt: skip

SCENE_SUITES: tuple[tuple[str, int, int, float, str], ...] = (
    ("dynamic", 40, 30, 15.0,
     f"{SUITE_SIZE} scenes, 30x30, 2-10 moving obstacles (docs/dynamic.md)"),
    ("congestion_low", 41, 11, 0.0, "Table 4 Scenario1: one scene, 11x11, 1 moving obstacle"),
    ("congestion_high", 42, 11, 0.0, "Table 4 Scenario2: one scene, 11x11, 4 moving obstacles"),
    ("crossing", 43, 11, 0.0, "Table 4 Scenario3: a patrol crosses the agent's corridor"),
)  # fmt: skip
"""The scene suites (name, seed index, side, start-goal distance, description): the stored
``dynamic`` suite and Table 4's three scenarios, built by
:func:`imipath.evaluation.dynamic.scene_suite` (kind ``"dynamic"``) and run like every other
suite."""
for _name, _index, _size, _distance, _text in SCENE_SUITES:
    SUITES.register(
        _name,
        partial(
            SuiteSpec, name=_name, index=_index, kind="dynamic", size=_size,
            min_distance=_distance, description=_text,
        ),
        description=_text,
    )  # fmt: skip


def list_suites() -> list[str]:
    """Names of all suites (stored ones first, then those built from the external data)."""
    return list(SUITES)


def suite_spec(name: str) -> SuiteSpec:
    """The spec of a suite.

    Raises:
        ConfigError: for an unknown name (the message lists the suites and which need data).
    """
    if name not in SUITES:
        specs = [SUITES.make(n) for n in SUITES]
        stored = [s.name for s in specs if not s.needs_data]
        data = [s.name for s in specs if s.needs_data]
        raise ConfigError(
            f"unknown suite {name!r}; stored suites: {', '.join(stored)}; "
            f"suites built from ../shared/data (or --data-dir): {', '.join(data)}"
        )
    return SUITES.make(name)


# --- storage -----------------------------------------------------------------------------------


def _instance_arrays(instances: tuple[SuiteInstance, ...]) -> dict[str, np.ndarray]:
    """The canonical arrays of a tuple of same-shape instances (what is stored and hashed)."""
    shapes = {inst.grid.shape for inst in instances}
    if len(shapes) != 1:
        raise ConfigError(f"stored suites need maps of one shape, got {sorted(shapes)}")
    (shape,) = shapes
    return {
        "shape": np.array(shape, dtype=np.int32),
        "grids": np.stack(
            [np.packbits(np.asarray(inst.grid, dtype=bool).ravel()) for inst in instances]
        ),
        "starts": np.array([inst.start for inst in instances], dtype=np.int32),
        "goals": np.array([inst.goal for inst in instances], dtype=np.int32),
        "seeds": np.array([inst.seed for inst in instances], dtype=np.int64),
    }


def suite_checksum(instances: tuple[SuiteInstance, ...]) -> str:
    """SHA-256 (hex) over the maps, queries, seeds, families and scenes of ``instances``, in
    order.

    Maps of different shapes are hashed with their shapes, so any suite has a checksum.
    """
    digest = hashlib.sha256()
    for inst in instances:
        grid = np.ascontiguousarray(inst.grid, dtype=bool)
        digest.update(np.array(grid.shape, dtype=np.int64).tobytes())
        digest.update(np.packbits(grid.ravel()).tobytes())
        digest.update(np.array([*inst.start, *inst.goal, inst.seed], dtype=np.int64).tobytes())
        digest.update(inst.family.encode() + b"\0")
        if inst.scene is not None:
            text = json.dumps(scene_to_dict(inst.scene), sort_keys=True, separators=(",", ":"))
            digest.update(text.encode() + b"\0")
    return digest.hexdigest()


def _suite_paths(name: str, folder: Path | None = None) -> tuple[Path, Path]:
    base = folder if folder is not None else Path(str(resources.files(__package__) / DATA_FOLDER))
    return base / f"{name}.npz", base / f"{name}.json"


def write_stored_suite(suite: Suite, folder: str | Path) -> tuple[Path, Path]:
    """Write ``suite`` as ``NAME.npz`` + ``NAME.json`` into ``folder`` (both atomically).

    Returns:
        The two paths written.
    """
    from imipath.files import atomic_write, write_json

    npz_path, json_path = _suite_paths(suite.name, Path(folder))
    families = sorted({inst.family for inst in suite.instances})
    arrays = _instance_arrays(suite.instances)
    arrays["family"] = np.array(
        [families.index(inst.family) for inst in suite.instances], dtype=np.int16
    )
    with atomic_write(npz_path, "wb") as fh:
        np.savez_compressed(fh, **arrays)  # type: ignore[arg-type]
    manifest = {
        "format": SUITE_FORMAT,
        "name": suite.name,
        "version": suite.version,
        "description": suite.description,
        "n": len(suite.instances),
        "families": families,
        "params": suite.params,
        "checksum": suite.checksum,
    }
    write_json(json_path, manifest)
    return npz_path, json_path


def read_stored_suite(name: str, folder: str | Path | None = None) -> Suite:
    """Read a stored suite and verify its checksum.

    Args:
        name: suite name.
        folder: where the files lie (default: the package's ``suite_data``).

    Raises:
        MapFormatError: missing files, an unknown format version, or a checksum mismatch.
    """
    npz_path, json_path = _suite_paths(name, Path(folder) if folder is not None else None)
    hint = "regenerate it with `python scripts/build_suites.py`"
    if not npz_path.is_file() or not json_path.is_file():
        raise MapFormatError(f"stored suite {name!r} not found at {npz_path}; {hint}")
    manifest = json.loads(json_path.read_text())
    if manifest.get("format") != SUITE_FORMAT:
        raise MapFormatError(
            f"{json_path}: suite format {manifest.get('format')!r}, expected {SUITE_FORMAT}; {hint}"
        )
    with np.load(npz_path) as data:
        h, w = (int(v) for v in data["shape"])
        grids = np.unpackbits(data["grids"], axis=1, count=h * w).astype(bool)
        grids = grids.reshape(-1, h, w)
        grids.setflags(write=False)
        starts, goals, seeds, fam = data["starts"], data["goals"], data["seeds"], data["family"]
    families = manifest["families"]
    instances = tuple(
        SuiteInstance(
            index=i,
            grid=grids[i],
            start=(int(starts[i, 0]), int(starts[i, 1])),
            goal=(int(goals[i, 0]), int(goals[i, 1])),
            seed=int(seeds[i]),
            family=families[int(fam[i])],
        )
        for i in range(len(grids))
    )
    checksum = suite_checksum(instances)
    if checksum != manifest["checksum"]:
        raise MapFormatError(
            f"stored suite {name!r} fails its checksum ({checksum[:12]} != "
            f"{manifest['checksum'][:12]}); the file is damaged or stale; {hint}"
        )
    return Suite(
        name=manifest["name"],
        version=int(manifest["version"]),
        checksum=checksum,
        instances=instances,
        description=manifest.get("description", ""),
        params=manifest.get("params", {}),
    )
