"""References the tests share: ASCII maps, random solvable instances, a scipy shortest-path oracle.

The oracle builds its graph from its own move list and corner rule, not from ``imipath.grid``, and
solves it with ``scipy.sparse.csgraph.dijkstra``, so planners are checked against code they do not
share.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

Cell = tuple[int, int]

OFFSETS: list[Cell] = [(-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1)]
"""The eight moves as ``(drow, dcol)``, in the order N NE E SE S SW W NW, written out here."""


def ascii_map(rows: str) -> np.ndarray:
    """A bool map ``(H, W)`` from whitespace-separated rows, ``#`` = blocked."""
    return np.array([[ch == "#" for ch in line] for line in rows.split()], dtype=np.bool_)


def _free(grid: np.ndarray, r: int, c: int) -> bool:
    return 0 <= r < grid.shape[0] and 0 <= c < grid.shape[1] and not grid[r, c]


def oracle_distances(grid: np.ndarray, source: Cell, *, corner_cutting: bool) -> np.ndarray:
    """Shortest path cost between ``source`` and every cell, ``(H, W)``, inf = unreachable.

    Moves cost 1 (straight) or sqrt(2) (diagonal); a diagonal needs both side cells free, or one
    of them with ``corner_cutting``. The graph is symmetric, so the costs hold both ways.
    """
    h, w = grid.shape
    rows, cols, cost = [], [], []
    for r, c in np.argwhere(~grid):
        for dr, dc in OFFSETS:
            if not _free(grid, r + dr, c + dc):
                continue
            if dr and dc:
                sides = (_free(grid, r + dr, c), _free(grid, r, c + dc))
                if not (any(sides) if corner_cutting else all(sides)):
                    continue
            rows.append(r * w + c)
            cols.append((r + dr) * w + c + dc)
            cost.append(math.sqrt(2.0) if dr and dc else 1.0)
    graph = coo_matrix((cost, (rows, cols)), shape=(h * w, h * w)).tocsr()
    return np.asarray(dijkstra(graph, indices=source[0] * w + source[1])).reshape(h, w)


@st.composite
def queries(draw: st.DrawFn) -> tuple[np.ndarray, Cell, Cell]:
    """A random map up to 20x20 (density 0..0.5) with two free cells (maybe the same one)."""
    h = draw(st.integers(1, 20))
    w = draw(st.integers(1, 20))
    density = draw(st.floats(0.0, 0.5))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    grid = rng.random((h, w)) < density
    free = np.argwhere(~grid)
    if len(free) == 0:
        grid[0, 0] = False
        free = np.argwhere(~grid)
    a = free[draw(st.integers(0, len(free) - 1))]
    b = free[draw(st.integers(0, len(free) - 1))]
    return grid, (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))


def solvable_instance(
    rng: np.random.Generator, shape: tuple[int, int], density: float, min_cells: int = 2
) -> tuple[np.ndarray, Cell, Cell]:
    """A random map and a start/goal pair in its largest 4-connected component (solvable), redrawn
    until that component has at least ``min_cells`` cells."""
    while True:
        grid = rng.random(shape) < density
        labels, n = ndimage.label(~grid)
        if n == 0:
            continue
        sizes = np.bincount(labels.ravel())
        sizes[0] = 0
        cells = np.argwhere(labels == sizes.argmax())
        if len(cells) < min_cells:
            continue
        a, b = rng.choice(len(cells), size=2, replace=False)
        return grid, (int(cells[a][0]), int(cells[a][1])), (int(cells[b][0]), int(cells[b][1]))


class LinearPrior:
    """A fake decision prior (no torch): softmax of a fixed random linear map of the observation."""

    def __init__(self, fov: int) -> None:
        from imipath.observe.encode import ObservationEncoder

        self.encoder = ObservationEncoder(fov=fov)
        self.weights = np.random.default_rng(0).normal(size=(4 * fov * fov, 8))

    def probs(self, obs: np.ndarray) -> np.ndarray:
        """``(B, 8)`` float32 move probabilities of ``(B, 4, W, W)`` observations."""
        z = obs.reshape(len(obs), -1) @ self.weights
        e = np.exp(z - z.max(axis=1, keepdims=True))
        return (e / e.sum(axis=1, keepdims=True)).astype(np.float32)
