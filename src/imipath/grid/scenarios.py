"""MovingAI scenario files (``.scen``): start/goal pairs with their optimal lengths.

A ``.scen`` file starts with ``version 1`` (``version 1.0`` is accepted too) and then holds one
tab-separated row per query::

    bucket  map  width  height  start_x  start_y  goal_x  goal_y  optimal_length

where ``x`` is the column and ``y`` the row. Here they become ``(row, col)`` cells. The optimal
lengths are octile (diagonal sqrt 2) without corner cutting. A row with length 0 and
``start != goal`` marks a pair with no path (:attr:`Scenario.is_unreachable`).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

import numpy as np

from imipath.errors import MapFormatError
from imipath.grid.core import Cell

PathLike = str | os.PathLike[str]

SCEN_VERSIONS = ("1", "1.0")
"""The ``version`` header values :func:`read_scen` accepts."""


@dataclass(frozen=True, kw_only=True)
class Scenario:
    """One row of a ``.scen`` file."""

    index: int
    """0-based position of the row among the file's scenario rows."""
    bucket: int
    """The file's difficulty bucket (usually ``floor(optimal / 4)``)."""
    map_name: str
    """The map as the row names it (may carry a folder, e.g. ``maps/dao/arena.map``)."""
    width: int
    """Map width in cells (columns), as the row states it."""
    height: int
    """Map height in cells (rows), as the row states it."""
    start: Cell
    """Start cell ``(row, col)``."""
    goal: Cell
    """Goal cell ``(row, col)``."""
    optimal: float
    """Optimal octile path length without corner cutting; 0 for unreachable pairs."""

    @property
    def is_unreachable(self) -> bool:
        """True for rows that mark a pair with no path (length 0, start != goal)."""
        return self.optimal == 0 and self.start != self.goal


def read_scen(path: PathLike) -> list[Scenario]:
    """Read a MovingAI ``.scen`` file.

    LF and CRLF line ends are accepted, as are blank lines. Rows are split on tabs (on any
    whitespace when a row holds no tab).

    Args:
        path: the ``.scen`` file.

    Returns:
        The scenarios in file order, ``index`` 0, 1, ...

    Raises:
        MapFormatError: missing file, missing or unknown ``version`` header, or a malformed row
            (wrong field count, non-numeric field, negative or out-of-map coordinates), naming
            the line.
    """
    p = Path(path)
    if not p.is_file():
        raise MapFormatError(f"no such file: {p}")
    try:
        text = p.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError:
        raise MapFormatError(f"{p}: not a text file; expected a MovingAI .scen") from None
    lines = [(n, line.rstrip("\r")) for n, line in enumerate(text.split("\n"), start=1)]
    lines = [(n, line) for n, line in lines if line.strip()]
    if not lines:
        raise MapFormatError(f"{p}: empty file; expected a 'version 1' header and rows")
    _check_version(lines[0], p)
    return [_parse_row(line, n, i, p) for i, (n, line) in enumerate(lines[1:])]


def _check_version(first: tuple[int, str], path: Path) -> None:
    line_no, line = first
    parts = line.split()
    if len(parts) != 2 or parts[0].lower() != "version":
        raise MapFormatError(
            f"{path}:{line_no}: expected the header 'version 1', got {line.strip()!r}"
        )
    if parts[1] not in SCEN_VERSIONS:
        raise MapFormatError(
            f"{path}:{line_no}: scenario version {parts[1]!r} is not supported; "
            f"supported: {', '.join(SCEN_VERSIONS)}"
        )


def _parse_row(line: str, line_no: int, index: int, path: Path) -> Scenario:
    fields = [f.strip() for f in line.split("\t")] if "\t" in line else line.split()
    where = f"{path}:{line_no}"
    if len(fields) != 9:
        raise MapFormatError(
            f"{where}: expected 9 tab-separated fields (bucket map width height start_x start_y "
            f"goal_x goal_y optimal_length), found {len(fields)}"
        )
    names = ("bucket", "width", "height", "start_x", "start_y", "goal_x", "goal_y")
    raw = (fields[0], *fields[2:8])
    ints = {}
    for name, value in zip(names, raw, strict=True):
        try:
            ints[name] = int(value)
        except ValueError:
            raise MapFormatError(f"{where}: {name} {value!r} is not an integer") from None
    try:
        optimal = float(fields[8])
    except ValueError:
        raise MapFormatError(f"{where}: optimal_length {fields[8]!r} is not a number") from None
    if not math.isfinite(optimal) or optimal < 0:
        raise MapFormatError(f"{where}: optimal_length {fields[8]!r} must be finite and >= 0")
    width, height = ints["width"], ints["height"]
    if width <= 0 or height <= 0:
        raise MapFormatError(f"{where}: width and height must be positive, got {width}x{height}")
    for which in ("start", "goal"):
        x, y = ints[f"{which}_x"], ints[f"{which}_y"]
        if not (0 <= x < width and 0 <= y < height):
            raise MapFormatError(
                f"{where}: {which} (x={x}, y={y}) lies outside the {width}x{height} map "
                f"(x in 0..{width - 1}, y in 0..{height - 1})"
            )
    return Scenario(
        index=index,
        bucket=ints["bucket"],
        map_name=fields[1],
        width=width,
        height=height,
        start=(ints["start_y"], ints["start_x"]),
        goal=(ints["goal_y"], ints["goal_x"]),
        optimal=optimal,
    )


def resolve_scen_map(scen_path: PathLike, scenario: Scenario) -> Path:
    """Find the map file a scenario row names, next to the ``.scen`` file.

    The basename of :attr:`Scenario.map_name` is looked up in the ``.scen`` file's folder first
    (scenario files often name maps with a folder that no longer exists), then the name as given,
    relative to that folder.

    Raises:
        MapFormatError: when neither exists (listing the paths tried).
    """
    folder = Path(scen_path).parent
    name = PurePosixPath(scenario.map_name.replace("\\", "/"))
    candidates = [folder / name.name, folder / Path(*name.parts)]
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    tried = ", ".join(str(c) for c in dict.fromkeys(candidates))
    raise MapFormatError(
        f"map {scenario.map_name!r} of {scen_path} not found (tried {tried}); "
        "put the .map file next to the .scen or pass the map path explicitly"
    )


def check_scenario(grid: np.ndarray, scenario: Scenario) -> None:
    """Check that a scenario fits its map: same size, and free start and goal cells.

    Args:
        grid: bool map ``(H, W)``, ``True`` = blocked.
        scenario: a row of the map's ``.scen`` file.

    Raises:
        MapFormatError: the map's shape is not the row's ``height x width``, or the start or
            goal is blocked (the wrong map, or a transposed one).
    """
    if grid.shape != (scenario.height, scenario.width):
        raise MapFormatError(
            f"scenario {scenario.index} expects a {scenario.height}x{scenario.width} map "
            f"(rows x cols), got {grid.shape[0]}x{grid.shape[1]}"
        )
    for which, cell in (("start", scenario.start), ("goal", scenario.goal)):
        if grid[cell]:
            raise MapFormatError(
                f"scenario {scenario.index}: {which} {cell} (row, col) is a blocked cell"
            )


__all__ = [
    "SCEN_VERSIONS",
    "Scenario",
    "check_scenario",
    "read_scen",
    "resolve_scen_map",
]
