"""The scene suites: the ``dynamic`` suite and the paper's three scenarios (Table 4).

Each is a suite of :data:`~imipath.evaluation.suites.SUITES` like every other (built by
:func:`scene_suite`): its instances carry their scene, and the benchmark runner plays each as an
episode (``planner.plan_scene``), with the same rows, summary and tables as the static suites;
Table 4 is :data:`~imipath.evaluation.experiments.DYNAMIC_TABLE`.

- **The suite** ``dynamic`` (version :data:`DYNAMIC_SUITE_VERSION`): 100 scenes on 30x30 maps
  (random obstacles, forest), 2 to 10 moving obstacles each (straight patrols, rectangular
  patrol loops and seeded random walks, drawn evenly), start and goal at octile distance >= 15.
  Scene ``i`` draws from child ``i`` of ``SeedSequence([EVAL_SEED_TAG, 40])`` (the held-out seed
  rule of :mod:`imipath.evaluation.suites`) until the oracle solves it, so every scene is
  solvable with full knowledge. Stored as ``suite_data/dynamic.json`` (the scenes in the scene
  format, random walks by seed, with the manifest and a sha256 of the scenes);
  ``scripts/build_dynamic_suite.py`` rebuilds it and a test checks it equals a fresh build.
- **The scenarios** (``suite_data/scenes/``, the same files as ``examples/scenes/``):
  ``congestion_low`` and ``congestion_high`` (one task on an 11x11 map, one and four moving
  obstacles: the paper's Fig. 6(a), (b)) and ``crossing`` (a patrol crosses the agent's one-cell
  corridor as it arrives: the plan of a static assumption meets the obstacle, waiting is
  needed; Fig. 6(c), (d)).

A scene instance's planner seed is its index. A row's time is the planning time of the episode
(the planner's decisions, the simulation aside), its ``waits`` the STOP actions taken.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Sequence
from dataclasses import replace
from importlib import resources
from pathlib import Path
from typing import Any

from imipath.data.dynamic import SceneConfig, solvable_scenes
from imipath.errors import MapFormatError
from imipath.evaluation.suites import (
    EVAL_SEED_TAG,
    SUITE_SIZE,
    Suite,
    SuiteInstance,
    SuiteSpec,
    suite_checksum,
)
from imipath.files import atomic_write
from imipath.grid.scene import Scene, scene_from_dict, scene_to_dict

DYNAMIC_SUITE = "dynamic"
DYNAMIC_SUITE_VERSION = 1
DYNAMIC_SUITE_INDEX = 40
"""Name, version and evaluation seed index of the dynamic suite."""

SUITE_CONFIG = SceneConfig(size=30, families=("random_obstacles", "forest"))
"""How the suite's scenes are drawn (2 to 10 obstacles, start-goal >= 15 cells apart)."""

SCENARIOS: tuple[tuple[str, str], ...] = (
    ("Scenario1", "congestion_low"),
    ("Scenario2", "congestion_high"),
    ("Scenario3", "crossing"),
)
"""Table 4's rows: the paper's label and the shipped scene file's stem (also the suite's name)."""


def _data() -> Path:
    return Path(str(resources.files("imipath.evaluation").joinpath("suite_data")))


def scenes_checksum(scenes: Sequence[Scene]) -> str:
    """sha256 of the scenes' canonical JSON (sorted keys, no spaces)."""
    text = json.dumps([scene_to_dict(s) for s in scenes], sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def build_dynamic_suite(n: int = SUITE_SIZE) -> list[Scene]:
    """The first ``n`` scenes of the suite, freshly drawn (scene ``i`` whatever ``n``)."""
    pairs = solvable_scenes(SUITE_CONFIG, [EVAL_SEED_TAG, DYNAMIC_SUITE_INDEX], n)
    return [scene for scene, _ in pairs]


def write_dynamic_suite(folder: str | os.PathLike[str], scenes: Sequence[Scene]) -> Path:
    """Write ``dynamic.json`` (manifest + scenes) into ``folder``, atomically."""
    manifest = {
        "name": DYNAMIC_SUITE,
        "version": DYNAMIC_SUITE_VERSION,
        "n": len(scenes),
        "seed": [EVAL_SEED_TAG, DYNAMIC_SUITE_INDEX],
        "config": {
            "size": SUITE_CONFIG.size,
            "families": list(SUITE_CONFIG.families),
            "obstacles": list(SUITE_CONFIG.obstacles),
            "min_distance": SUITE_CONFIG.min_distance,
        },
        "checksum": scenes_checksum(scenes),
    }
    path = Path(folder) / f"{DYNAMIC_SUITE}.json"
    body = ",\n".join(json.dumps(scene_to_dict(s), separators=(",", ":")) for s in scenes)
    with atomic_write(path, "w") as fh:
        fh.write(f'{{"manifest": {json.dumps(manifest, indent=1)},\n"scenes": [\n{body}\n]}}\n')
    return path


def load_dynamic_suite(path: str | os.PathLike[str] | None = None) -> list[Scene]:
    """The stored suite's scenes, checked against its manifest.

    Raises:
        MapFormatError: a missing, corrupt or modified suite file.
    """
    p = Path(path) if path is not None else _data() / f"{DYNAMIC_SUITE}.json"
    try:
        data = json.loads(p.read_text())
        manifest = data["manifest"]
        scenes = [scene_from_dict(s, source=f"{p} scene {i}") for i, s in enumerate(data["scenes"])]
    except (OSError, ValueError, KeyError, TypeError, RecursionError) as exc:
        raise MapFormatError(f"{p}: not a dynamic suite file ({exc})") from None
    if manifest.get("version") != DYNAMIC_SUITE_VERSION:
        raise MapFormatError(f"{p}: suite version {manifest.get('version')!r}, expected 1")
    if scenes_checksum(scenes) != manifest.get("checksum"):
        raise MapFormatError(f"{p}: the scenes do not match the manifest's checksum")
    return scenes


def scenario_scenes() -> list[tuple[str, Scene]]:
    """Table 4's scenarios, ``(paper label, scene)``, from the package data."""
    from imipath.grid.scene import read_scene

    folder = _data() / "scenes"
    return [(label, read_scene(folder / f"{stem}.json")) for label, stem in SCENARIOS]


def suite_of_scenes(
    name: str, scenes: Sequence[Scene], *, version: int = 1, params: dict[str, Any] | None = None
) -> Suite:
    """A scene suite of ``scenes``: instance ``i`` is scene ``i``, its planner seed ``i``."""
    instances = tuple(
        SuiteInstance(
            index=i,
            grid=scene.grid,
            start=scene.start,
            goal=scene.goal,
            seed=i,
            family=scene.name,
            scene=scene,
        )  # fmt: skip
        for i, scene in enumerate(scenes)
    )
    return Suite(
        name=name,
        version=version,
        checksum=suite_checksum(instances),
        instances=instances,
        params=params or {},
    )


def scene_suite(spec: SuiteSpec) -> Suite:
    """The scene suite ``spec`` names (every entry of
    :data:`~imipath.evaluation.suites.SCENE_SUITES`, kind ``"dynamic"``): the stored ``dynamic``
    suite, or one of Table 4's scenarios.

    Raises:
        MapFormatError: a missing, corrupt or modified suite file.
    """
    if spec.name == DYNAMIC_SUITE:
        scenes = load_dynamic_suite()
        source = f"suite_data/{DYNAMIC_SUITE}.json"
    else:
        from imipath.grid.scene import read_scene

        source = f"suite_data/scenes/{spec.name}.json"
        scenes = [read_scene(_data() / "scenes" / f"{spec.name}.json")]
    suite = suite_of_scenes(spec.name, scenes, version=spec.version, params={"source": source})
    return replace(suite, description=spec.description)
