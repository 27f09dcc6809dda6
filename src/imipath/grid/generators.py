"""Procedural occupancy maps: the motion planning dataset families, random obstacles, rooms.

The eight families follow the look of the motion planning dataset of Bhardwaj et al. (2017),
"Learning Heuristic Search via Imitation" (201x201 maps), which ImiPath crops for its training
and test maps. Every generator draws a fresh map of any size ``>= 11`` from a seeded
``np.random.Generator``; sizes are fractions of the map side, measured on the dataset, so an 11x11
map and a 128x128 map show the same family:

- ``alternating_gaps``: a thick vertical wall (1/5 of the width) spanning the full height with one
  gap, either in the upper or in the lower third; with several walls the gaps alternate.
- ``shifting_gaps``: the same wall, the gap anywhere; with several walls the gap moves steadily
  from one wall to the next.
- ``single_bugtrap``: one U-shaped trap (a cup) facing a random side.
- ``multiple_bugtraps``: several thinner cups with arms of uneven length, side by side.
- ``forest``: clumps of square (or round) trees, plus the two horizontal bars of the dataset.
- ``bugtrap_forest``: one cup among scattered trees.
- ``gaps_and_forest``: two walls with one gap each, and trees scattered over everything.
- ``mazes``: a perfect maze (randomized depth-first search on a lattice of cells) with thin walls.

Beyond the dataset: ``random_obstacles`` (each cell blocked independently) and ``rooms`` (a lattice
of rooms separated by walls with doors, every room reachable).

Maps are ``bool`` arrays ``(H, W)``, C-contiguous, ``True`` = blocked. Borders are not forced to be
walls: outside the map is blocked anyway. Nothing here guarantees that the free space is
connected; :func:`imipath.grid.sampling.generate_instance` pairs a map with a solvable query.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Literal

import numpy as np

from imipath.errors import ConfigError
from imipath.registry import Registry

MIN_SIZE = 11
"""Smallest map side the generators accept (the observation window is 11x11)."""

Shape = int | tuple[int, int]
"""A map size: one side for a square map, or ``(H, W)``."""

MapGenerator = Callable[..., np.ndarray]
"""A family: ``family(shape, *, rng, **params) -> bool map (H, W)``."""


# --------------------------------------------------------------------------- helpers


def as_shape(shape: object) -> tuple[int, int]:
    """Normalise a map size to ``(H, W)``.

    Args:
        shape: an ``int`` (square map) or a pair ``(H, W)``, sides >= :data:`MIN_SIZE`.

    Raises:
        ConfigError: when a side is not an integer or is below :data:`MIN_SIZE`.
    """
    if isinstance(shape, (int, np.integer)) and not isinstance(shape, bool):
        dims: tuple[object, ...] = (shape, shape)
    elif isinstance(shape, (tuple, list)) and len(shape) == 2:
        dims = tuple(shape)
    else:
        raise ConfigError(f"size must be an int or a pair (H, W), got {shape!r}")
    out = []
    for d in dims:
        if not isinstance(d, (int, np.integer)) or isinstance(d, bool) or d < MIN_SIZE:
            raise ConfigError(f"map sides must be integers >= {MIN_SIZE}, got size {shape!r}")
        out.append(int(d))
    return out[0], out[1]


def _check_rng(rng: object) -> np.random.Generator:
    if not isinstance(rng, np.random.Generator):
        raise ConfigError(
            f"rng must be a numpy.random.Generator (np.random.default_rng(seed)), got {rng!r}"
        )
    return rng


def _int_param(name: str, value: object, default: int, low: int, high: int) -> int:
    """``value`` (or ``default`` when None) as an int in ``[low, high]``."""
    if value is None:
        return min(max(default, low), high)
    if not isinstance(value, (int, np.integer)) or isinstance(value, bool):
        raise ConfigError(f"{name} must be an integer in [{low}, {high}], got {value!r}")
    if not low <= value <= high:
        raise ConfigError(f"{name} must be in [{low}, {high}] for this map size, got {value}")
    return int(value)


def _frac(side: int, fraction: float, minimum: int = 1) -> int:
    """``fraction`` of ``side``, rounded, at least ``minimum``."""
    return max(minimum, int(round(fraction * side)))


def _fill(grid: np.ndarray, r0: int, r1: int, c0: int, c1: int) -> None:
    """Block rows ``[r0, r1)`` x cols ``[c0, c1)``, clipped to the map."""
    h, w = grid.shape
    r0, r1 = min(max(r0, 0), h), min(max(r1, 0), h)
    c0, c1 = min(max(c0, 0), w), min(max(c1, 0), w)
    grid[r0:r1, c0:c1] = True


def _empty(hw: tuple[int, int]) -> np.ndarray:
    return np.zeros(hw, dtype=np.bool_)


# --------------------------------------------------------------------------- gaps


def _gap_walls(
    hw: tuple[int, int],
    n_walls: int | None,
    wall_width: int | None,
    gap: int | None,
    *,
    centres: list[float] | None = None,
) -> tuple[np.ndarray, list[int], int, int]:
    """Full-height walls, no gaps yet.

    Returns:
        The map, the first column of each wall, the wall width and the gap height.
    """
    h, w = hw
    n = _int_param("n_walls", n_walls, 1, 1, max(1, w // 4))
    ww = _int_param("wall_width", wall_width, _frac(w, 0.2 / n), 1, max(1, w // (2 * n)))
    g = _int_param("gap", gap, _frac(h, 0.095, 2), 1, h - 1)
    if centres is None:
        centres = [w * (i + 1) / (n + 1) for i in range(n)]
    grid = _empty(hw)
    cols = []
    for centre in centres:
        c0 = int(round(centre - ww / 2))
        _fill(grid, 0, h, c0, c0 + ww)
        cols.append(c0)
    return grid, cols, ww, g


def _cut_gap(grid: np.ndarray, row: int, gap: int, c0: int, width: int) -> None:
    """Free rows ``[row, row+gap)`` of the wall whose columns are ``[c0, c0+width)``."""
    grid[max(row, 0) : max(row + gap, 0), max(c0, 0) : max(c0 + width, 0)] = False


def alternating_gaps(
    shape: Shape,
    *,
    rng: np.random.Generator,
    n_walls: int | None = None,
    wall_width: int | None = None,
    gap: int | None = None,
) -> np.ndarray:
    """Vertical walls, each with one gap in the upper or lower third, alternating between walls.

    Args:
        shape: map size, ``int`` or ``(H, W)``, sides >= 11.
        rng: the random source.
        n_walls: number of walls, evenly spaced (default 1, as in the dataset).
        wall_width: wall thickness in cells (default 1/5 of the width, divided among the walls).
        gap: gap height in cells (default ~1/10 of the height, at least 2).

    Returns:
        bool map ``(H, W)``, True = blocked.
    """
    hw = as_shape(shape)
    rng = _check_rng(rng)
    grid, cols, ww, g = _gap_walls(hw, n_walls, wall_width, gap)
    h = hw[0]
    band = max(1, int(round(0.3 * h)))
    upper = bool(rng.integers(2))
    for c0 in cols:
        if upper:
            row = int(rng.integers(0, max(1, min(band, h - g) + 1)))
        else:
            row = int(rng.integers(max(0, h - g - band), h - g + 1))
        _cut_gap(grid, row, g, c0, ww)
        upper = not upper
    return grid


def shifting_gaps(
    shape: Shape,
    *,
    rng: np.random.Generator,
    n_walls: int | None = None,
    wall_width: int | None = None,
    gap: int | None = None,
) -> np.ndarray:
    """Vertical walls, each with one gap; the gap shifts steadily from wall to wall.

    The first and last gap rows are uniform over the height; the walls between interpolate them.
    With one wall (the default, as in the dataset) the gap is anywhere along the wall.

    Args:
        shape: map size, ``int`` or ``(H, W)``, sides >= 11.
        rng: the random source.
        n_walls: number of walls, evenly spaced (default 1).
        wall_width: wall thickness in cells (default 1/5 of the width, divided among the walls).
        gap: gap height in cells (default ~1/10 of the height, at least 2).

    Returns:
        bool map ``(H, W)``, True = blocked.
    """
    hw = as_shape(shape)
    rng = _check_rng(rng)
    grid, cols, ww, g = _gap_walls(hw, n_walls, wall_width, gap)
    first, last = rng.integers(0, hw[0] - g + 1, size=2)
    rows = np.rint(np.linspace(first, last, len(cols))).astype(int)
    for c0, row in zip(cols, rows, strict=True):
        _cut_gap(grid, int(row), g, c0, ww)
    return grid


# --------------------------------------------------------------------------- bugtraps

Side = Literal["up", "down", "left", "right"]
_SIDES: tuple[Side, ...] = ("up", "down", "left", "right")


def _cup(
    grid: np.ndarray,
    top: int,
    left: int,
    height: int,
    width: int,
    thickness: int,
    opening: Side,
    arms: tuple[float, float] = (1.0, 1.0),
) -> None:
    """Draw a U-shaped trap in the box ``[top, top+height) x [left, left+width)``.

    ``opening`` is the open side; ``arms`` are the lengths of the two side arms as fractions of
    the box depth (1.0 = full).
    """
    t = thickness
    if opening in ("up", "down"):
        depth = height
        a0 = max(t, int(round(arms[0] * depth)))
        a1 = max(t, int(round(arms[1] * depth)))
        if opening == "down":  # base on top, arms hang down
            _fill(grid, top, top + t, left, left + width)
            _fill(grid, top, top + a0, left, left + t)
            _fill(grid, top, top + a1, left + width - t, left + width)
        else:
            bottom = top + height
            _fill(grid, bottom - t, bottom, left, left + width)
            _fill(grid, bottom - a0, bottom, left, left + t)
            _fill(grid, bottom - a1, bottom, left + width - t, left + width)
    else:
        depth = width
        a0 = max(t, int(round(arms[0] * depth)))
        a1 = max(t, int(round(arms[1] * depth)))
        if opening == "right":  # base on the left, arms reach right
            _fill(grid, top, top + height, left, left + t)
            _fill(grid, top, top + t, left, left + a0)
            _fill(grid, top + height - t, top + height, left, left + a1)
        else:
            right = left + width
            _fill(grid, top, top + height, right - t, right)
            _fill(grid, top, top + t, right - a0, right)
            _fill(grid, top + height - t, top + height, right - a1, right)


def _random_cup(
    grid: np.ndarray,
    rng: np.random.Generator,
    thickness: int,
    size_range: tuple[float, float],
    *,
    col_range: tuple[int, int] | None = None,
    opening: Side | None = None,
    arms: tuple[float, float] = (1.0, 1.0),
) -> None:
    """One cup of random size (fractions of the sides) at a random place, inside the map."""
    h, w = grid.shape
    lo, hi = size_range
    height = max(2 * thickness + 1, int(round(rng.uniform(lo, hi) * h)))
    width = max(2 * thickness + 1, int(round(rng.uniform(lo, hi) * w)))
    height, width = min(height, h), min(width, w)
    side = opening if opening is not None else _SIDES[int(rng.integers(4))]
    c_lo, c_hi = col_range if col_range is not None else (0, w)
    left = int(rng.integers(c_lo, max(c_lo, c_hi - width) + 1))
    left = min(left, w - width)
    top = int(rng.integers(0, h - height + 1))
    _cup(grid, top, left, height, width, thickness, side, arms)


def single_bugtrap(
    shape: Shape,
    *,
    rng: np.random.Generator,
    thickness: int | None = None,
) -> np.ndarray:
    """One U-shaped trap, about 0.38 of the side across, facing a random side.

    Args:
        shape: map size, ``int`` or ``(H, W)``, sides >= 11.
        rng: the random source.
        thickness: wall thickness in cells (default 0.055 of the shorter side, at least 1).

    Returns:
        bool map ``(H, W)``, True = blocked.
    """
    hw = as_shape(shape)
    rng = _check_rng(rng)
    s = min(hw)
    t = _int_param("thickness", thickness, _frac(s, 0.055), 1, s // 4)
    grid = _empty(hw)
    _random_cup(grid, rng, t, (0.32, 0.44))
    return grid


def multiple_bugtraps(
    shape: Shape,
    *,
    rng: np.random.Generator,
    n_traps: int = 3,
    thickness: int | None = None,
) -> np.ndarray:
    """Several thin cups side by side, mostly open downwards, with arms of uneven length.

    Args:
        shape: map size, ``int`` or ``(H, W)``, sides >= 11.
        rng: the random source.
        n_traps: number of cups, each placed in its own vertical strip of the map.
        thickness: wall thickness in cells (default 0.035 of the shorter side, at least 1).

    Returns:
        bool map ``(H, W)``, True = blocked.
    """
    hw = as_shape(shape)
    rng = _check_rng(rng)
    s = min(hw)
    n = _int_param("n_traps", n_traps, 3, 1, max(1, hw[1] // 3))
    t = _int_param("thickness", thickness, _frac(s, 0.035), 1, s // 6)
    grid = _empty(hw)
    strip = hw[1] / n
    for i in range(n):
        side: Side = "down" if rng.random() < 0.7 else _SIDES[int(rng.integers(4))]
        arms = (float(rng.uniform(0.5, 1.0)), float(rng.uniform(0.5, 1.0)))
        cols = (int(i * strip), int(round((i + 1) * strip)) + max(1, int(0.05 * hw[1])))
        _random_cup(grid, rng, t, (0.25, 0.5), col_range=cols, opening=side, arms=arms)
    return grid


# --------------------------------------------------------------------------- forests

TreeShape = Literal["square", "circle", "mixed"]
_TREE_SHAPES = ("square", "circle", "mixed")


def _trees(
    grid: np.ndarray,
    rng: np.random.Generator,
    n_trees: int,
    tree_size: int,
    tree_shape: str,
    clusters: int,
) -> None:
    """Stamp ``n_trees`` trees of side ``tree_size``; in ``clusters`` clumps (0 = uniform)."""
    h, w = grid.shape
    if clusters > 0:
        centres = rng.uniform((0.1 * h, 0.1 * w), (0.9 * h, 0.9 * w), size=(clusters, 2))
        which = rng.integers(clusters, size=n_trees)
        spread = 0.15 * np.array([h, w])
        pos = centres[which] + rng.normal(size=(n_trees, 2)) * spread
    else:
        pos = rng.uniform((0, 0), (h, w), size=(n_trees, 2))
    pos = np.rint(pos - tree_size / 2).astype(int)
    round_ = {
        "square": np.zeros(n_trees, dtype=bool),
        "circle": np.ones(n_trees, dtype=bool),
        "mixed": rng.random(n_trees) < 0.5,
    }[tree_shape]
    k = np.arange(tree_size) - (tree_size - 1) / 2
    disk = (k[:, None] ** 2 + k[None, :] ** 2) <= (tree_size / 2) ** 2 + 0.25
    for (r, c), is_round in zip(pos, round_, strict=True):
        if not is_round:
            _fill(grid, r, r + tree_size, c, c + tree_size)
            continue
        r0, c0 = max(r, 0), max(c, 0)
        r1, c1 = min(r + tree_size, h), min(c + tree_size, w)
        if r1 > r0 and c1 > c0:
            grid[r0:r1, c0:c1] |= disk[r0 - r : r1 - r, c0 - c : c1 - c]


def _tree_params(
    hw: tuple[int, int],
    n_trees: int | None,
    tree_size: int | None,
    tree_shape: str,
    coverage: float,
) -> tuple[int, int]:
    if tree_shape not in _TREE_SHAPES:
        raise ConfigError(f"tree_shape must be one of {_TREE_SHAPES}, got {tree_shape!r}")
    s = min(hw)
    ts = _int_param("tree_size", tree_size, _frac(s, 0.06, 2), 1, s // 2)
    default_n = max(1, int(round(coverage * hw[0] * hw[1] / ts**2)))
    n = _int_param("n_trees", n_trees, default_n, 0, hw[0] * hw[1])
    return n, ts


def forest(
    shape: Shape,
    *,
    rng: np.random.Generator,
    n_trees: int | None = None,
    tree_size: int | None = None,
    tree_shape: TreeShape = "square",
    clusters: int = 3,
    bars: bool = True,
) -> np.ndarray:
    """Clumps of trees, plus the dataset's two horizontal bars (upper left, lower right).

    Args:
        shape: map size, ``int`` or ``(H, W)``, sides >= 11.
        rng: the random source.
        n_trees: number of trees (default: enough to cover ~19% of the map before overlaps).
        tree_size: tree side (or diameter) in cells (default 0.06 of the shorter side, >= 2).
        tree_shape: ``"square"``, ``"circle"`` or ``"mixed"``.
        clusters: number of clumps the trees gather in (normal spread 0.15 of the side);
            0 scatters them uniformly.
        bars: draw the two horizontal bars of the dataset's forest maps.

    Returns:
        bool map ``(H, W)``, True = blocked.
    """
    hw = as_shape(shape)
    rng = _check_rng(rng)
    n, ts = _tree_params(hw, n_trees, tree_size, tree_shape, 0.19)
    c = _int_param("clusters", clusters, 3, 0, 64)
    grid = _empty(hw)
    if bars:
        h, w = hw
        t = _frac(h, 0.03)
        r_top, r_bottom = int(round(0.29 * h)), int(round(0.71 * h))
        _fill(grid, r_top, r_top + t, 0, int(round(0.35 * w)))
        _fill(grid, r_bottom - t, r_bottom, int(round(0.65 * w)), w)
    _trees(grid, rng, n, ts, tree_shape, c)
    return grid


def bugtrap_forest(
    shape: Shape,
    *,
    rng: np.random.Generator,
    n_trees: int | None = None,
    tree_size: int | None = None,
    tree_shape: TreeShape = "square",
    thickness: int | None = None,
) -> np.ndarray:
    """One cup (thickness 0.04 of the side) among uniformly scattered trees.

    Args:
        shape: map size, ``int`` or ``(H, W)``, sides >= 11.
        rng: the random source.
        n_trees: number of trees (default: ~12% of the map before overlaps).
        tree_size: tree side in cells (default 0.06 of the shorter side, >= 2).
        tree_shape: ``"square"``, ``"circle"`` or ``"mixed"``.
        thickness: cup wall thickness in cells (default 0.04 of the shorter side, >= 1).

    Returns:
        bool map ``(H, W)``, True = blocked.
    """
    hw = as_shape(shape)
    rng = _check_rng(rng)
    s = min(hw)
    n, ts = _tree_params(hw, n_trees, tree_size, tree_shape, 0.12)
    t = _int_param("thickness", thickness, _frac(s, 0.04), 1, s // 4)
    grid = _empty(hw)
    _random_cup(grid, rng, t, (0.35, 0.55))
    _trees(grid, rng, n, ts, tree_shape, 0)
    return grid


def gaps_and_forest(
    shape: Shape,
    *,
    rng: np.random.Generator,
    n_trees: int | None = None,
    tree_size: int | None = None,
    tree_shape: TreeShape = "square",
    wall_width: int | None = None,
    gap: int | None = None,
) -> np.ndarray:
    """Two thick walls (at 0.3 and 0.7 of the width) with one gap each, and scattered trees.

    Trees may land on a gap and close it; as in the dataset, some maps are split in two.

    Args:
        shape, rng, tree_size, tree_shape: as in :func:`forest`.
        n_trees: number of trees (default: ~11% of the map before overlaps).
        wall_width: wall thickness in cells (default 0.155 of the width).
        gap: gap height in cells (default ~1/10 of the height, at least 2).

    Returns:
        bool map ``(H, W)``, True = blocked.
    """
    hw = as_shape(shape)
    rng = _check_rng(rng)
    h, w = hw
    n, ts = _tree_params(hw, n_trees, tree_size, tree_shape, 0.11)
    ww = _int_param("wall_width", wall_width, _frac(w, 0.155), 1, w // 5)
    grid, cols, ww, g = _gap_walls(hw, 2, ww, gap, centres=[0.3 * w, 0.7 * w])
    for c0 in cols:
        _cut_gap(grid, int(rng.integers(0, h - g + 1)), g, c0, ww)
    _trees(grid, rng, n, ts, tree_shape, 0)
    return grid


# --------------------------------------------------------------------------- mazes


def _maze_passages(rows: int, cols: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Randomized depth-first search on a ``rows x cols`` lattice of cells.

    Returns:
        ``(open_east, open_south)``: bool arrays ``(rows, cols)``; ``open_east[i, j]`` says the wall
        between cell ``(i, j)`` and ``(i, j+1)`` is removed, ``open_south`` likewise downwards.
    """
    open_east = np.zeros((rows, cols), dtype=bool)
    open_south = np.zeros((rows, cols), dtype=bool)
    seen = np.zeros((rows, cols), dtype=bool)
    start = (int(rng.integers(rows)), int(rng.integers(cols)))
    stack = [start]
    seen[start] = True
    steps = ((-1, 0), (0, 1), (1, 0), (0, -1))
    while stack:
        r, c = stack[-1]
        options = [
            (r + dr, c + dc)
            for dr, dc in steps
            if 0 <= r + dr < rows and 0 <= c + dc < cols and not seen[r + dr, c + dc]
        ]
        if not options:
            stack.pop()
            continue
        nr, nc = options[int(rng.integers(len(options)))]
        if nr == r:
            open_east[r, min(c, nc)] = True
        else:
            open_south[min(r, nr), c] = True
        seen[nr, nc] = True
        stack.append((nr, nc))
    return open_east, open_south


def _lattice(side: int, n: int, wall: int) -> list[int]:
    """First cell of each of the ``n - 1`` walls that split ``side`` into ``n`` equal corridors."""
    corridor = (side - (n - 1) * wall) / n
    return [int(round(i * corridor + (i - 1) * wall)) for i in range(1, n)]


def mazes(
    shape: Shape,
    *,
    rng: np.random.Generator,
    cells: int | tuple[int, int] | None = None,
    wall: int | None = None,
    opening: tuple[float, float] = (0.4, 1.0),
) -> np.ndarray:
    """A perfect maze: randomized depth-first search on a lattice of cells, thin walls.

    The map is split into ``cells`` corridors per axis, separated by walls ``wall`` thick. The
    search picks a spanning tree of the cell lattice; each wall segment on the tree gets one
    opening, ``opening`` (a range of fractions of the segment, drawn uniformly) wide at a random
    place along it, so any two cells are joined by exactly one route. The dataset's mazes have
    3x3 cells at 201x201 with openings of part of a segment; the default keeps corridors about 10
    cells wide (3 cells per axis up to 39, more on larger maps). ``cells`` near ``side / 2``
    gives a classic maze with corridors 1 cell wide.

    Args:
        shape: map size, ``int`` or ``(H, W)``, sides >= 11.
        rng: the random source.
        cells: maze cells per axis, ``int`` or ``(rows, cols)`` (default ``max(3, side // 10)``).
        wall: wall thickness in cells (default ``max(1, side // 100)``).
        opening: ``(low, high)`` fractions of a segment, ``0 < low <= high <= 1``; ``(1, 1)``
            removes whole segments (the classic look).

    Returns:
        bool map ``(H, W)``, True = blocked.
    """
    hw = as_shape(shape)
    rng = _check_rng(rng)
    s = min(hw)
    wt = _int_param("wall", wall, max(1, s // 100), 1, s // 4)
    rows, cols = _maze_cells(hw, cells, wt)
    lo, hi = _fraction_range("opening", opening)
    open_east, open_south = _maze_passages(rows, cols, rng)
    grid = _empty(hw)
    r_edges = [0, *_lattice(hw[0], rows, wt), hw[0]]
    c_edges = [0, *_lattice(hw[1], cols, wt), hw[1]]
    for c0 in c_edges[1:-1]:  # full lattice lines first
        grid[:, c0 : c0 + wt] = True
    for r0 in r_edges[1:-1]:
        grid[r0 : r0 + wt, :] = True
    fractions = rng.uniform(lo, hi, size=(2, rows, cols))
    offsets = rng.random((2, rows, cols))
    for i in range(rows):
        r_lo, r_hi = r_edges[i] + (wt if i else 0), r_edges[i + 1]
        for j in range(cols):
            c_lo, c_hi = c_edges[j] + (wt if j else 0), c_edges[j + 1]
            if j + 1 < cols and open_east[i, j]:
                a, b = _opening(r_lo, r_hi, fractions[0, i, j], offsets[0, i, j])
                grid[a:b, c_hi : c_hi + wt] = False
            if i + 1 < rows and open_south[i, j]:
                a, b = _opening(c_lo, c_hi, fractions[1, i, j], offsets[1, i, j])
                grid[r_hi : r_hi + wt, a:b] = False
    return grid


def _maze_cells(
    hw: tuple[int, int], cells: int | tuple[int, int] | None, wall: int
) -> tuple[int, int]:
    if isinstance(cells, tuple):
        if len(cells) != 2:
            raise ConfigError(f"cells must be an int or a pair (rows, cols), got {cells!r}")
        req: tuple[object, object] = cells
    else:
        req = (cells, cells)
    counts = []
    for side, value, name in zip(hw, req, ("rows", "cols"), strict=True):
        top = (side + wall) // (1 + wall)  # corridors at least 1 cell wide
        counts.append(_int_param(f"cells ({name})", value, max(3, side // 10), 2, top))
    return counts[0], counts[1]


def _fraction_range(name: str, value: object) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in value)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be a pair (low, high), got {value!r}") from None
    if not 0.0 < lo <= hi <= 1.0:
        raise ConfigError(f"{name} must satisfy 0 < low <= high <= 1, got {value!r}")
    return lo, hi


def _opening(lo: int, hi: int, fraction: float, offset: float) -> tuple[int, int]:
    """An opening of ``fraction`` of the span ``[lo, hi)``, at relative position ``offset``."""
    width = max(1, int(round(fraction * (hi - lo))))
    start = lo + int(offset * (hi - lo - width + 1))
    return start, start + width


# --------------------------------------------------------------------------- beyond the dataset


def random_obstacles(
    shape: Shape,
    *,
    rng: np.random.Generator,
    density: float = 0.2,
) -> np.ndarray:
    """Each cell blocked independently with probability ``density``.

    Args:
        shape: map size, ``int`` or ``(H, W)``, sides >= 11.
        rng: the random source.
        density: blocking probability, in ``[0, 1)``.

    Returns:
        bool map ``(H, W)``, True = blocked.
    """
    hw = as_shape(shape)
    rng = _check_rng(rng)
    if not isinstance(density, (int, float)) or not 0.0 <= density < 1.0:
        raise ConfigError(f"density must be a number in [0, 1), got {density!r}")
    return np.ascontiguousarray(rng.random(hw) < density)


def _room_edges(side: int, n: int, wall: int, rng: np.random.Generator) -> list[int]:
    """Wall positions splitting ``side`` into ``n`` rooms, jittered by up to 1/4 room."""
    base = _lattice(side, n, wall)
    room = (side - (n - 1) * wall) / n
    jitter = int(room // 4)
    edges = []
    low = 2  # every room keeps at least 2 free cells across
    for i, e in enumerate(base):
        e = e + int(rng.integers(-jitter, jitter + 1))
        high = side - (n - 1 - i) * (wall + 2) - wall
        e = min(max(e, low), high)
        edges.append(e)
        low = e + wall + 2
    return edges


def rooms(
    shape: Shape,
    *,
    rng: np.random.Generator,
    room_size: int | None = None,
    wall: int = 1,
    door: int | None = None,
    extra_doors: float = 0.3,
) -> np.ndarray:
    """A lattice of rooms separated by walls; doors join every room to the others.

    Wall positions are jittered so rooms differ in size. Doors first follow a random spanning
    tree of the room lattice (so every room is reachable), then each remaining wall between two
    neighbouring rooms gets a door with probability ``extra_doors``, which makes loops.

    Args:
        shape: map size, ``int`` or ``(H, W)``, sides >= 11.
        rng: the random source.
        room_size: target room side in cells (default ``max(5, min(side // 4, 16))``).
        wall: wall thickness in cells.
        door: door width in cells (default ``max(1, room_size // 4)``, capped by the room).
        extra_doors: probability of a door on a wall outside the spanning tree, in ``[0, 1]``.

    Returns:
        bool map ``(H, W)``, True = blocked.
    """
    hw = as_shape(shape)
    rng = _check_rng(rng)
    s = min(hw)
    wt = _int_param("wall", wall, 1, 1, s // 5)
    rs = _int_param("room_size", room_size, max(5, min(s // 4, 16)), 3, s)
    if not isinstance(extra_doors, (int, float)) or not 0.0 <= extra_doors <= 1.0:
        raise ConfigError(f"extra_doors must be a probability in [0, 1], got {extra_doors!r}")
    n_r = max(1, (hw[0] + wt) // (rs + wt))
    n_c = max(1, (hw[1] + wt) // (rs + wt))
    r_edges = [0, *_room_edges(hw[0], n_r, wt, rng), hw[0]]
    c_edges = [0, *_room_edges(hw[1], n_c, wt, rng), hw[1]]
    grid = _empty(hw)
    for r0 in r_edges[1:-1]:
        grid[r0 : r0 + wt, :] = True
    for c0 in c_edges[1:-1]:
        grid[:, c0 : c0 + wt] = True
    tree_east, tree_south = _maze_passages(n_r, n_c, rng)
    extra = rng.random((2, n_r, n_c)) < extra_doors
    for i in range(n_r):
        for j in range(n_c):
            r_lo, r_hi = r_edges[i] + (wt if i else 0), r_edges[i + 1]
            c_lo, c_hi = c_edges[j] + (wt if j else 0), c_edges[j + 1]
            if j + 1 < n_c and (tree_east[i, j] or extra[0, i, j]):
                a, b = _door(rng, r_lo, r_hi, door, rs, s)
                grid[a:b, c_hi : c_hi + wt] = False
            if i + 1 < n_r and (tree_south[i, j] or extra[1, i, j]):
                a, b = _door(rng, c_lo, c_hi, door, rs, s)
                grid[r_hi : r_hi + wt, a:b] = False
    return grid


def _door(
    rng: np.random.Generator, lo: int, hi: int, door: int | None, room_size: int, side: int
) -> tuple[int, int]:
    """A door ``[a, b)`` at a random place along the wall span ``[lo, hi)``, at most the span."""
    d = min(_int_param("door", door, max(1, room_size // 4), 1, side), hi - lo)
    a = int(rng.integers(lo, hi - d + 1))
    return a, a + d


# --------------------------------------------------------------------------- registry

FAMILIES: Registry[np.ndarray] = Registry("map family", group="imipath.families")
"""Every map family by name; each is called as ``family(shape, *, rng, **params)``. Other
packages add families with ``FAMILIES.register(name, generator)`` or through the
``imipath.families`` entry-point group."""
_DATASET_GENERATORS = (
    alternating_gaps,
    shifting_gaps,
    single_bugtrap,
    multiple_bugtraps,
    forest,
    bugtrap_forest,
    gaps_and_forest,
    mazes,
)
for _generator in (*_DATASET_GENERATORS, random_obstacles, rooms):
    FAMILIES.register(_generator.__name__, _generator)

DATASET_FAMILIES: tuple[str, ...] = tuple(g.__name__ for g in _DATASET_GENERATORS)
"""The eight families of the motion planning dataset (Bhardwaj et al. 2017), named by their
generators (not by registration order, which plugins may extend)."""


def family_params(family: str) -> tuple[str, ...]:
    """Names of the keyword parameters ``family`` accepts besides ``rng``.

    Raises:
        ConfigError: when ``family`` is unknown.
    """
    fn = _lookup(family)
    return tuple(p for p in inspect.signature(fn).parameters if p not in ("shape", "rng"))


def _lookup(family: object) -> MapGenerator:
    if not isinstance(family, str):
        raise ConfigError(f"a map family is named by a string, got {family!r}")
    generator: MapGenerator = FAMILIES[family]
    return generator


def generate_map(
    family: str, size: Shape, *, rng: np.random.Generator, **params: object
) -> np.ndarray:
    """Draw one map of a named family.

    Args:
        family: a key of :data:`FAMILIES`.
        size: map size, ``int`` (square) or ``(H, W)``, sides >= 11.
        rng: the random source (the only one used).
        **params: family parameters (see each generator; :func:`family_params` lists them).

    Returns:
        C-contiguous bool map ``(H, W)``, True = blocked.

    Raises:
        ConfigError: unknown family, size below 11, unknown or out-of-range parameter.
    """
    fn = _lookup(family)
    allowed = family_params(family)
    unknown = sorted(set(params) - set(allowed))
    if unknown:
        raise ConfigError(
            f"unknown parameter(s) {', '.join(unknown)} for family {family!r}; "
            f"allowed: {', '.join(allowed) or 'none'}"
        )
    grid = fn(size, rng=rng, **params)
    return np.ascontiguousarray(grid, dtype=np.bool_)
