"""Demonstrations in dynamic scenes: the space-time expert's actions, STOP included.

A demonstration is the timed path ``p_0..p_n`` of the oracle's search
(:func:`~imipath.search.spacetime.scene_search`: full knowledge of the obstacles' motion, waiting
allowed) in one scene. Sample ``k`` (``0 <= k < n``) is what the online agent would have at
``p_k`` at time ``k``:

- the observation ``(4, W, W)`` float32 of :class:`~imipath.observe.encode.ObservationEncoder`,
  with ``M_O`` = the static window at ``p_k`` with the obstacles' cells at time ``k`` that lie
  inside it blocked (:func:`~imipath.observe.window.agent_window`: what the agent
  sees at run time; nothing of their future), and the history
  ``p_0..p_k`` (a wait repeats a cell, which ``M_T`` counts again);
- the expert action ``p_k -> p_{k+1}``: a move index, or :data:`~imipath.grid.moves.STOP` (8).

:func:`collect` draws the scenes (:func:`training_scene`) and writes one ``.npz`` file
(``obs`` ``(N, 4, W, W)`` float32, ``actions`` ``(N,)`` int64, ``scene`` ``(N,)`` int64, plus the
JSON ``meta``) atomically; it is deterministic in its seed.
"""

from __future__ import annotations

import io
import json
import os
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from imipath.errors import DatasetError
from imipath.files import atomic_write
from imipath.grid.core import Cell
from imipath.grid.moves import MOVES
from imipath.grid.sampling import generate_instance
from imipath.grid.scene import Obstacle, Scene, SceneError, generate_obstacles
from imipath.observe.encode import ObservationEncoder
from imipath.observe.window import WindowView, agent_window, seen_obstacles
from imipath.search.spacetime import (
    DEFAULT_WAIT_COST,
    SpaceTimeResult,
    action_between,
    scene_search,
)

DEMO_FORMAT = "imipath-dynamic-demos"
"""The ``format`` field of a demonstrations file's metadata."""


@dataclass(frozen=True, kw_only=True)
class SceneConfig:
    """How the scenes of a suite or a training set are drawn.

    Attributes:
        size: map side (square maps).
        families: map families of :data:`imipath.grid.generators.FAMILIES`, drawn uniformly.
        obstacles: ``(low, high)`` moving obstacles per scene, inclusive.
        min_distance: smallest octile start-goal distance, as a fraction of ``size``.
    """

    size: int = 30
    families: tuple[str, ...] = ("random_obstacles", "forest", "rooms")
    obstacles: tuple[int, int] = (2, 10)
    min_distance: float = 0.5


def draw_scene(config: SceneConfig, rng: np.random.Generator, name: str) -> Scene:
    """One scene: a map and query of a random family, then the moving obstacles."""
    family = config.families[int(rng.integers(len(config.families)))]
    inst = generate_instance(
        family, config.size, rng=rng, min_distance=config.min_distance * config.size
    )
    lo, hi = config.obstacles
    n = int(rng.integers(lo, hi + 1))
    obstacles = generate_obstacles(inst.grid, inst.start, inst.goal, n, rng, steps=inst.grid.size)
    return Scene(grid=inst.grid, start=inst.start, goal=inst.goal, obstacles=obstacles, name=name)


def crossing_obstacle(
    scene: Scene, path: tuple[Cell, ...], rng: np.random.Generator
) -> Obstacle | None:
    """A straight walker that crosses the agent's static shortest ``path`` at a cell ``path[m]``
    exactly at time ``m`` (where waiting or a detour is needed), or ``None`` when the drawn line
    is not free."""
    if len(path) < 5:
        return None
    m = int(rng.integers(3, len(path) - 1))
    k = int(rng.integers(8))
    dr, dc = int(MOVES[k, 0]), int(MOVES[k, 1])
    cells = [(path[m][0] + j * dr, path[m][1] + j * dc) for j in range(-m, m + 1)]
    ob = Obstacle(tuple(cells), "once")
    try:
        ob.check(scene.grid, scene.corner_cutting)
    except SceneError:
        return None
    if max(abs(cells[0][0] - scene.start[0]), abs(cells[0][1] - scene.start[1])) <= 2:
        return None
    return ob


def solvable_scenes(
    config: SceneConfig,
    seed: int | Sequence[int],
    n: int,
    *,
    wait_cost: float = DEFAULT_WAIT_COST,
    crossings: int = 0,
) -> list[tuple[Scene, SpaceTimeResult]]:
    """``n`` scenes the oracle's search solves (:func:`~imipath.search.spacetime.scene_search`),
    with its result; scene ``i`` draws from child ``i`` of ``SeedSequence(seed)`` (the same
    whatever ``n``) until one is solvable. ``crossings``: up to that many
    :func:`crossing_obstacle` walkers added to each scene (training data)."""
    out = []
    children = np.random.SeedSequence(seed).spawn(n)
    for i, rng in enumerate(np.random.default_rng(c) for c in children):
        while True:
            scene = draw_scene(config, rng, f"{i:03d}")
            if crossings:
                bare = Scene(grid=scene.grid, start=scene.start, goal=scene.goal)
                static = scene_search(bare, wait_cost=wait_cost).path or (scene.start,)
                extra = [crossing_obstacle(scene, static, rng) for _ in range(crossings)]
                scene = replace(
                    scene, obstacles=scene.obstacles + tuple(o for o in extra if o is not None)
                )
            res = scene_search(scene, wait_cost=wait_cost)
            if res.found:
                out.append((scene, res))
                break
    return out


def demonstration(
    scene: Scene, path: tuple[tuple[int, int], ...], encoder: ObservationEncoder
) -> tuple[np.ndarray, np.ndarray]:
    """The samples of one timed expert path: ``(obs (n, 4, W, W) float32, actions (n,) int64)``."""
    view = WindowView(scene.grid, encoder.fov)
    n = len(path) - 1
    obs = np.zeros((n, 4, encoder.fov, encoder.fov), dtype=np.float32)
    actions = np.zeros(n, dtype=np.int64)
    for k in range(n):
        seen = seen_obstacles(scene.positions(k), path[k], encoder.fov)
        window = agent_window(view.crop(path[k]), seen, path[k], scene.goal)
        encoder.encode(window, path[k], scene.start, scene.goal, path[: k + 1], out=obs[k])
        actions[k] = action_between(path[k], path[k + 1])
    return obs, actions


def collect(
    out: str | os.PathLike[str],
    *,
    scenes: int,
    seed: int,
    config: SceneConfig | None = None,
    encoder: ObservationEncoder | None = None,
    crossings: int = 0,
) -> Path:
    """Write the demonstrations of ``scenes`` solvable scenes to ``out`` (``.npz``).

    Raises:
        DatasetError: no sample at all (every expert path was empty).
    """
    config = config or SceneConfig()
    encoder = encoder or ObservationEncoder()
    parts, labels, owner = [], [], []
    for i, (scene, res) in enumerate(solvable_scenes(config, seed, scenes, crossings=crossings)):
        obs, actions = demonstration(scene, res.path, encoder)
        parts.append(obs)
        labels.append(actions)
        owner.append(np.full(len(actions), i, dtype=np.int64))
    if not parts or sum(len(a) for a in labels) == 0:
        raise DatasetError("no demonstration sample was produced")
    meta = {
        "format": DEMO_FORMAT,
        "scenes": scenes,
        "seed": seed,
        "config": {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(config).items()},
        "encoding": encoder.spec(),
        "expert": "dynamic_oracle",
        "crossings": crossings,
    }
    buffer = io.BytesIO()
    np.savez_compressed(
        buffer,
        obs=np.concatenate(parts),
        actions=np.concatenate(labels),
        scene=np.concatenate(owner),
        meta=np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8),
    )
    with atomic_write(out, "wb") as fh:
        fh.write(buffer.getvalue())
    return Path(out)


def load_demonstrations(
    path: str | os.PathLike[str],
) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The arrays and metadata of a demonstrations file.

    Raises:
        DatasetError: a missing, corrupt or foreign file.
    """
    try:
        with np.load(Path(path), allow_pickle=False) as archive:
            arrays = {k: archive[k] for k in ("obs", "actions", "scene")}
            meta = json.loads(archive["meta"].tobytes().decode())
    except (OSError, KeyError, ValueError) as exc:
        raise DatasetError(f"{path}: not a dynamic demonstrations file ({exc})") from None
    if meta.get("format") != DEMO_FORMAT:
        raise DatasetError(f"{path}: format {meta.get('format')!r}, expected {DEMO_FORMAT!r}")
    return arrays, meta
