"""Dynamic scenes: a static map plus moving obstacles with trajectories known to the world.

Time is discrete, ``t = 0, 1, 2, ...``. Each obstacle occupies one cell per time step and moves at
most one cell per step: a stay or one of the eight moves of :mod:`imipath.grid.moves`, under the
scene's corner rule on the static map (:func:`imipath.grid.core.move_allowed`). Obstacles never
block each other and never block corners for the agent; only the static map does.

An obstacle's trajectory is a list of cells ``c_0 .. c_{n-1}`` and a ``mode``:

- ``"loop"``: a patrol around a loop, ``cell(t) = c_{t mod n}`` (``c_{n-1} -> c_0`` must be a
  legal step too);
- ``"bounce"``: a patrol back and forth along a segment, ``c_0 .. c_{n-1} .. c_1, c_0, ...``
  (period ``2 (n - 1)``);
- ``"once"``: walk the cells once, then stay at ``c_{n-1}`` (a seeded random walk is stored so).

Collision (:func:`collision`): the agent and an obstacle in the same cell at the same time
(``"vertex"``), or the two swapping cells in one step (``"swap"``).

File format (JSON, :func:`read_scene` / :func:`write_scene`)::

    {"format": "imipath-scene", "version": 1, "name": "crossing",
     "map": ["..........", "...##....", ...],      # '.' free, '#' or '@' blocked
     "start": [r, c], "goal": [r, c], "corner_cutting": false,
     "obstacles": [{"mode": "bounce", "cells": [[r, c], ...]},
                   {"mode": "random_walk", "start": [r, c], "steps": 60, "seed": 3}]}

A ``"random_walk"`` entry is expanded on load by :func:`random_walk` (numpy's PCG64 stream of the
seed) into a ``"once"`` trajectory, and written back the same way. Bad input raises a
:class:`SceneError`: a malformed file, an obstacle cell off the map
(:class:`ObstacleOffMapError`), on a blocked cell (:class:`ObstacleInWallError`), or a step
of more than one cell or across a blocked corner (:class:`ObstacleJumpError`).
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from imipath.errors import MapError, MapFormatError, QueryError
from imipath.files import atomic_write
from imipath.grid.core import Cell, as_cell, move_allowed, validate_grid, validate_query
from imipath.grid.formats import parse_ascii, to_ascii
from imipath.grid.moves import MOVES, move_index
from imipath.options import short_repr

SCENE_FORMAT = "imipath-scene"
SCENE_VERSION = 1
"""The ``format`` and ``version`` fields every scene file carries."""

MODES: tuple[str, ...] = ("loop", "bounce", "once")
"""How an obstacle runs through its cells (see the module docstring)."""

MAX_CELLS = 100_000
"""Longest trajectory of one obstacle (cells; a random walk's ``steps`` + 1)."""

MAX_OBSTACLES = 1_000
"""Most obstacles in one scene."""

MAX_SCENE_CELLS = 100_000
"""Most trajectory cells of all the obstacles of one scene together (a scene is checked and
played cell by cell: 50 walks of 100,000 steps took 89 s for a 5-step episode)."""

MAX_SCENE_BYTES = 64 * 2**20
"""Largest scene file :func:`read_scene` reads (64 MiB)."""


class SceneError(MapFormatError):
    """A scene file or scene object breaks the rules of this module."""


class ObstacleOffMapError(SceneError):
    """An obstacle trajectory has a cell outside the map."""


class ObstacleInWallError(SceneError):
    """An obstacle trajectory has a cell on a blocked cell of the static map."""


class ObstacleJumpError(SceneError):
    """An obstacle trajectory moves more than one cell in a step, or across a blocked corner."""


def is_step(grid: np.ndarray, a: Cell, b: Cell, *, corner_cutting: bool = False) -> bool:
    """Whether ``a -> b`` is a stay or one legal 8-connected move on the static map."""
    dr, dc = b[0] - a[0], b[1] - a[1]
    if dr == 0 and dc == 0:
        return True
    if max(abs(dr), abs(dc)) > 1:
        return False
    return move_allowed(grid, a, move_index(dr, dc), corner_cutting=corner_cutting)


@dataclass(frozen=True)
class Obstacle:
    """One moving obstacle.

    Attributes:
        cells: the trajectory ``c_0 .. c_{n-1}``, ``(row, col)`` map cells, ``n >= 1``.
        mode: one of :data:`MODES`.
        seed: for a :func:`random_walk`, the seed it was drawn with (the file then stores the
            walk as its start, steps and seed); ``None`` otherwise.
    """

    cells: tuple[Cell, ...]
    mode: str = "once"
    seed: int | None = None

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise SceneError(f"obstacle mode must be one of {', '.join(MODES)}, got {self.mode!r}")
        if not self.cells:
            raise SceneError("an obstacle needs at least one cell")
        if len(self.cells) > MAX_CELLS:
            raise SceneError(f"an obstacle has at most {MAX_CELLS} cells, got {len(self.cells)}")

    @property
    def period(self) -> int:
        """Steps after which a patrol repeats (1 for a single cell; ``n`` for ``"once"``)."""
        n = len(self.cells)
        if n == 1:
            return 1
        return n if self.mode != "bounce" else 2 * (n - 1)

    def cell_at(self, t: int) -> Cell:
        """The obstacle's cell at time ``t >= 0``."""
        n = len(self.cells)
        if self.mode == "once" or n == 1:
            return self.cells[min(t, n - 1)]
        if self.mode == "loop":
            return self.cells[t % n]
        i = t % (2 * (n - 1))
        return self.cells[i if i < n else 2 * (n - 1) - i]

    def check(self, grid: np.ndarray, corner_cutting: bool, where: str = "obstacle") -> None:
        """Check the trajectory against the static map.

        Raises:
            ObstacleOffMapError, ObstacleInWallError, ObstacleJumpError: naming the step.
        """
        h, w = grid.shape
        for i, (r, c) in enumerate(self.cells):
            if not (0 <= r < h and 0 <= c < w):
                raise ObstacleOffMapError(
                    f"{where}: cell {i} ({r}, {c}) is outside the {h}x{w} map"
                )
            if grid[r, c]:
                raise ObstacleInWallError(f"{where}: cell {i} ({r}, {c}) is a blocked map cell")
        steps = list(zip(self.cells, self.cells[1:], strict=False))
        if self.mode == "loop" and len(self.cells) > 1:
            steps.append((self.cells[-1], self.cells[0]))
        for i, (a, b) in enumerate(steps):
            if not is_step(grid, a, b, corner_cutting=corner_cutting):
                raise ObstacleJumpError(
                    f"{where}: step {i} {a} -> {b} is not a stay or one legal 8-connected move"
                )


@dataclass(frozen=True)
class Scene:
    """A static map, a query and the moving obstacles.

    Attributes:
        grid: ``(H, W)`` bool, True = blocked (the static map).
        start: agent start, map coords; free, and no obstacle on it at ``t = 0``.
        goal: agent goal, map coords; free.
        obstacles: the moving obstacles.
        corner_cutting: the diagonal-move rule of agent and obstacles alike.
        name: a label (the file stem of a shipped scenario).
    """

    grid: np.ndarray
    start: Cell
    goal: Cell
    obstacles: tuple[Obstacle, ...] = ()
    corner_cutting: bool = False
    name: str = "scene"

    def __post_init__(self) -> None:
        try:
            grid = validate_grid(self.grid)
        except MapError as exc:
            raise SceneError(f"scene {self.name!r}: {exc}") from None
        object.__setattr__(self, "grid", grid)
        try:
            start, goal = validate_query(grid, self.start, self.goal)
        except QueryError as exc:
            raise SceneError(f"scene {self.name!r}: {exc}") from None
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "goal", goal)
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        _check_total_cells(sum(len(ob.cells) for ob in self.obstacles), f"scene {self.name!r}")
        for i, ob in enumerate(self.obstacles):
            ob.check(grid, self.corner_cutting, f"scene {self.name!r}, obstacle {i}")
            if ob.cell_at(0) == start:
                raise SceneError(f"scene {self.name!r}: obstacle {i} starts on the agent's start")

    @property
    def shape(self) -> tuple[int, int]:
        """Map shape ``(H, W)``."""
        return int(self.grid.shape[0]), int(self.grid.shape[1])

    def positions(self, t: int) -> list[Cell]:
        """Every obstacle's cell at time ``t``, in obstacle order."""
        return [ob.cell_at(t) for ob in self.obstacles]

    def occupied(self, t: int) -> np.ndarray:
        """``(H, W)`` bool, True where an obstacle stands at time ``t``."""
        out = np.zeros(self.grid.shape, dtype=np.bool_)
        for r, c in self.positions(t):
            out[r, c] = True
        return out

    def settle_time(self) -> int:
        """First time after which every ``"once"`` obstacle stands still."""
        return max((len(ob.cells) for ob in self.obstacles if ob.mode == "once"), default=0)


def collision(scene: Scene, t: int, a: Cell, b: Cell) -> tuple[str, int] | None:
    """Whether the agent stepping ``a`` (time ``t``) -> ``b`` (time ``t + 1``) collides.

    Returns:
        ``("vertex", i)`` when obstacle ``i`` is on ``b`` at ``t + 1``, ``("swap", i)`` when it
        goes ``b -> a`` in the same step, else ``None`` (the first obstacle in order is named).
    """
    for i, ob in enumerate(scene.obstacles):
        nxt = ob.cell_at(t + 1)
        if nxt == b:
            return "vertex", i
        if a != b and nxt == a and ob.cell_at(t) == b:
            return "swap", i
    return None


def random_walk(
    grid: np.ndarray,
    start: Cell,
    steps: int,
    seed: int,
    *,
    corner_cutting: bool = False,
    stay: float = 0.1,
) -> Obstacle:
    """A seeded random walk of ``steps`` steps from ``start`` (a ``"once"`` obstacle).

    Each step stays with probability ``stay``, otherwise takes a uniformly drawn legal move on
    the static map (it stays when no move is legal); draws come from ``default_rng(seed)``.

    Raises:
        SceneError: ``start`` not a free map cell, or ``steps`` outside ``0..MAX_CELLS - 1``.
    """
    if not 0 <= steps < MAX_CELLS:
        raise SceneError(
            f"a random walk needs steps in 0..{MAX_CELLS - 1}, got {short_repr(steps)}"
        )
    Obstacle((start,)).check(grid, corner_cutting, "random walk")
    rng = np.random.default_rng(seed)
    cells = [start]
    for _ in range(steps):
        r, c = cells[-1]
        legal = [
            k for k in range(8) if move_allowed(grid, (r, c), k, corner_cutting=corner_cutting)
        ]
        if rng.random() < stay or not legal:
            cells.append((r, c))
            continue
        k = legal[int(rng.integers(len(legal)))]
        cells.append((r + int(MOVES[k, 0]), c + int(MOVES[k, 1])))
    return Obstacle(tuple(cells), "once", seed)


# --------------------------------------------------------------------------------------------
# JSON
# --------------------------------------------------------------------------------------------


def _cell(value: object, where: str) -> Cell:
    try:
        return as_cell(value, where)
    except QueryError as exc:
        raise SceneError(str(exc)) from None


def _obstacle(entry: object, grid: np.ndarray, corner_cutting: bool, where: str) -> Obstacle:
    if not isinstance(entry, Mapping):
        raise SceneError(f"{where}: an obstacle must be a JSON object, got {entry!r}")
    mode = entry.get("mode")
    if mode == "random_walk":
        steps, seed = entry.get("steps"), entry.get("seed")
        for key, value in (("steps", steps), ("seed", seed)):
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise SceneError(f"{where}: random_walk needs an integer {key} >= 0, got {value!r}")
        start = _cell(entry.get("start"), f"{where} start")
        try:
            return random_walk(
                grid,
                start,
                int(steps),  # type: ignore[arg-type]
                int(seed),  # type: ignore[arg-type]
                corner_cutting=corner_cutting,
            )
        except SceneError as exc:
            raise type(exc)(f"{where}: {exc}") from None
    if mode not in MODES:
        raise SceneError(
            f"{where}: mode must be one of {', '.join((*MODES, 'random_walk'))}, got {mode!r}"
        )
    cells = entry.get("cells")
    if not isinstance(cells, list) or not cells:
        raise SceneError(f"{where}: 'cells' must be a non-empty list of [row, col]")
    if len(cells) > MAX_CELLS:
        raise SceneError(f"{where}: an obstacle has at most {MAX_CELLS} cells, got {len(cells)}")
    return Obstacle(tuple(_cell(c, f"{where} cell {i}") for i, c in enumerate(cells)), mode)


def _declared_cells(entry: object) -> int:
    """The cells an obstacle entry asks for, read before any walk is drawn; 0 when malformed
    and at most :data:`MAX_CELLS` (the entry's own check refuses those)."""
    if not isinstance(entry, Mapping):
        return 0
    steps, cells = entry.get("steps"), entry.get("cells")
    if entry.get("mode") == "random_walk":
        n = steps + 1 if isinstance(steps, int) and not isinstance(steps, bool) else 0
    else:
        n = len(cells) if isinstance(cells, list) else 0
    return min(n, MAX_CELLS)


def _check_total_cells(total: int, where: str) -> None:
    if total > MAX_SCENE_CELLS:
        raise SceneError(
            f"{where}: the obstacles of a scene have at most {MAX_SCENE_CELLS:,} trajectory cells "
            f"together, got {short_repr(total)}"
        )


def scene_from_dict(data: object, *, source: str = "<scene>") -> Scene:
    """Build a :class:`Scene` from the parsed JSON of a scene file.

    Raises:
        SceneError: a missing or malformed field, or an obstacle that breaks the rules.
    """
    if not isinstance(data, Mapping):
        raise SceneError(f"{source}: a scene must be a JSON object")
    if data.get("format") != SCENE_FORMAT:
        raise SceneError(f"{source}: not a scene file (format must be {SCENE_FORMAT!r})")
    if type(data.get("version")) is not int or data.get("version") != SCENE_VERSION:
        raise SceneError(
            f"{source}: scene version {data.get('version')!r}, this code reads {SCENE_VERSION}"
        )
    rows = data.get("map")
    if not isinstance(rows, list) or not all(isinstance(r, str) for r in rows):
        raise SceneError(f"{source}: 'map' must be a list of rows of '.' and '#'")
    try:
        grid = parse_ascii("\n".join(rows), source=f"{source} map")
    except MapFormatError as exc:
        raise SceneError(str(exc)) from None
    corner_cutting = data.get("corner_cutting", False)
    if not isinstance(corner_cutting, bool):
        raise SceneError(f"{source}: corner_cutting must be true or false")
    entries = data.get("obstacles", [])
    if not isinstance(entries, list):
        raise SceneError(f"{source}: 'obstacles' must be a list")
    if len(entries) > MAX_OBSTACLES:
        raise SceneError(f"{source}: at most {MAX_OBSTACLES} obstacles, got {len(entries)}")
    _check_total_cells(sum(_declared_cells(e) for e in entries), source)
    obstacles = tuple(
        _obstacle(e, grid, corner_cutting, f"{source}: obstacle {i}") for i, e in enumerate(entries)
    )
    name = data.get("name", Path(source).stem)
    return Scene(
        grid=grid,
        start=_cell(data.get("start"), f"{source}: start"),
        goal=_cell(data.get("goal"), f"{source}: goal"),
        obstacles=obstacles,
        corner_cutting=corner_cutting,
        name=str(name),
    )


def _obstacle_dict(ob: Obstacle) -> dict[str, Any]:
    if ob.seed is not None:
        start = list(ob.cells[0])
        return {"mode": "random_walk", "start": start, "steps": len(ob.cells) - 1, "seed": ob.seed}
    return {"mode": ob.mode, "cells": [list(c) for c in ob.cells]}


def scene_to_dict(scene: Scene) -> dict[str, Any]:
    """The JSON object of a scene (a seeded random walk as its start, steps and seed)."""
    return {
        "format": SCENE_FORMAT,
        "version": SCENE_VERSION,
        "name": scene.name,
        "map": to_ascii(scene.grid).split("\n"),
        "start": list(scene.start),
        "goal": list(scene.goal),
        "corner_cutting": scene.corner_cutting,
        "obstacles": [_obstacle_dict(ob) for ob in scene.obstacles],
    }


def read_scene(path: str | os.PathLike[str]) -> Scene:
    """Read a scene file (JSON, see the module docstring).

    Raises:
        SceneError: a missing, unreadable or too large (:data:`MAX_SCENE_BYTES`) file, bad JSON
            (nested too deeply included), or a scene that breaks the rules.
    """
    p = Path(path)
    try:
        with p.open("rb") as fh:
            raw = fh.read(MAX_SCENE_BYTES + 1)
        text = raw.decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(f"cannot read scene file {p}: {exc}") from None
    if len(raw) > MAX_SCENE_BYTES:
        raise SceneError(f"{p}: a scene file has at most {MAX_SCENE_BYTES} bytes")
    try:
        data = json.loads(text)
    except (ValueError, RecursionError) as exc:
        raise SceneError(f"{p}: not valid JSON ({exc})") from None
    return scene_from_dict(data, source=str(p))


def write_scene(path: str | os.PathLike[str], scene: Scene) -> Path:
    """Write a scene file atomically; returns the path."""
    data = scene_to_dict(scene)
    obstacles = data.pop("obstacles")
    text = json.dumps(data, indent=1)[:-2]  # one obstacle per line keeps the files readable
    text = re.sub(r"\[\s+(-?\d+),\s+(-?\d+)\s+\]", r"[\1, \2]", text)
    lines = ",\n  ".join(json.dumps(ob, separators=(",", ":")) for ob in obstacles)
    text += f',\n "obstacles": [\n  {lines}\n ]\n}}\n' if obstacles else ',\n "obstacles": []\n}\n'
    with atomic_write(path, "w") as fh:
        fh.write(text)
    return Path(path)


def scene_positions(scene: Scene, horizon: int) -> np.ndarray:
    """Obstacle cells over time, ``(horizon + 1, K, 2)`` int64 (``K`` obstacles)."""
    out = np.zeros((horizon + 1, len(scene.obstacles), 2), dtype=np.int64)
    for t in range(horizon + 1):
        for i, cell in enumerate(scene.positions(t)):
            out[t, i] = cell
    return out


# --------------------------------------------------------------------------------------------
# Generation
# --------------------------------------------------------------------------------------------

OBSTACLE_KINDS: tuple[str, ...] = ("segment", "loop", "walk")
"""What :func:`generate_scene` draws: a straight patrol back and forth, a rectangular patrol
loop, or a seeded random walk."""


def _segment(grid: np.ndarray, cell: Cell, rng: np.random.Generator, length: int) -> Obstacle:
    """A straight patrol from ``cell`` in a random direction, as far as ``length`` cells."""
    k = int(rng.integers(8))
    cells = [cell]
    while len(cells) < length and move_allowed(grid, cells[-1], k):
        cells.append((cells[-1][0] + int(MOVES[k, 0]), cells[-1][1] + int(MOVES[k, 1])))
    return Obstacle(tuple(cells), "bounce")


def _loop(grid: np.ndarray, cell: Cell, rng: np.random.Generator, side: int) -> Obstacle | None:
    """A clockwise rectangular loop with ``cell`` as its top-left corner, or ``None`` when a
    perimeter cell is blocked or off the map."""
    r, c = cell
    a, b = int(rng.integers(2, side + 1)), int(rng.integers(2, side + 1))
    cells = (
        [(r, c + j) for j in range(b)]
        + [(r + i, c + b) for i in range(a)]
        + [(r + a, c + b - j) for j in range(b)]
        + [(r + a - i, c) for i in range(a)]
    )
    h, w = grid.shape
    if any(not (0 <= i < h and 0 <= j < w) or grid[i, j] for i, j in cells):
        return None
    return Obstacle(tuple(cells), "loop")


def generate_obstacles(
    grid: np.ndarray,
    start: Cell,
    goal: Cell,
    n: int,
    rng: np.random.Generator,
    *,
    steps: int,
    kinds: Sequence[str] = OBSTACLE_KINDS,
    clearance: int = 2,
) -> tuple[Obstacle, ...]:
    """``n`` obstacles of random kinds on free cells of ``grid``, none starting within Chebyshev
    distance ``clearance`` of ``start`` or on ``goal``.

    Patrols are 3 to 10 cells long (loops 2 to 5 cells a side); random walks take ``steps`` steps.

    Raises:
        SceneError: too few free cells for the obstacles.
    """
    free = [
        (int(r), int(c))
        for r, c in np.argwhere(~grid)
        if max(abs(r - start[0]), abs(c - start[1])) > clearance and (r, c) != goal
    ]
    if len(free) < n:
        raise SceneError(f"only {len(free)} free cells for {n} obstacles")
    out: list[Obstacle] = []
    while len(out) < n:
        cell = free[int(rng.integers(len(free)))]
        kind = kinds[int(rng.integers(len(kinds)))]
        if kind == "segment":
            out.append(_segment(grid, cell, rng, int(rng.integers(3, 11))))
        elif kind == "loop":
            ob = _loop(grid, cell, rng, 5)
            out.append(ob if ob is not None else _segment(grid, cell, rng, 6))
        else:
            out.append(random_walk(grid, cell, steps, int(rng.integers(2**31))))
    return tuple(out)
