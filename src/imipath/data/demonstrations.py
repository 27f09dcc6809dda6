"""From an expert trajectory to (observation, target) samples.

A demonstration is one expert trajectory ``p_0..p_n`` on a training map. It yields ``n``
samples; sample ``k`` (``0 <= k < n``) is what the online agent would have at ``p_k`` in paper
mode (the current window of the true map and its own executed trajectory, no memory of
earlier windows):

- the observation ``(4, W, W)`` float32 from :class:`~imipath.observe.encode.ObservationEncoder`,
  with the window of the true map at ``p_k`` and the history ``p_0..p_k``;
- the expert move ``p_k -> p_{k+1}``, an index into :data:`~imipath.grid.moves.MOVES`;
- the optimal-move mask: bit ``j`` (``mask >> j & 1``) is set when move ``j`` is legal at ``p_k``
  and keeps an optimal path, i.e. ``cost(j) + d(p_k + MOVES[j]) == d(p_k)`` for the exact
  cost-to-go field ``d`` of the goal (Dijkstra on the full map).

Two targets come from the same sample (:data:`TARGETS`): ``"onehot"`` (the expert's move) and
``"soft"`` (uniform over the set bits of the mask). For an optimal expert (A*) the expert move is
always in the mask.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from imipath.data.shards import MoveArrays
from imipath.errors import ConfigError, PathError
from imipath.grid.core import Cell
from imipath.grid.moves import DIAGONAL, MOVE_COST, MOVES, NUM_MOVES
from imipath.observe.encode import ObservationEncoder
from imipath.observe.window import WindowView
from imipath.search.dijkstra import distance_field

TARGETS: tuple[str, ...] = ("onehot", "soft")
"""Training targets a dataset provides: the expert move, or uniform over optimal moves."""

OPTIMAL_TOL = 1e-9
"""Relative tolerance when comparing cost-to-go values (as in ``dijkstra.optimal_moves``)."""

# Move code of each (drow + 1, dcol + 1); -1 for the zero offset.
_MOVE_CODE = np.full((3, 3), -1, dtype=np.int64)
_MOVE_CODE[MOVES[:, 0] + 1, MOVES[:, 1] + 1] = np.arange(NUM_MOVES)


def cost_to_go(grid: np.ndarray, goal: Cell, *, corner_cutting: bool = False) -> np.ndarray:
    """Exact cost-to-go field of ``goal`` (Dijkstra from the goal on the full map).

    See :func:`imipath.search.dijkstra.distance_field`: ``(H, W)`` float64, ``inf`` on
    blocked cells and on cells that cannot reach the goal.
    """
    return distance_field(grid, goal, corner_cutting=corner_cutting)


def optimal_move_masks(
    grid: np.ndarray, field: np.ndarray, cells: np.ndarray, *, corner_cutting: bool = False
) -> np.ndarray:
    """8-bit masks of the optimal moves at ``cells``.

    Args:
        grid: ``(H, W)`` bool, True = blocked.
        field: ``(H, W)`` cost-to-go from :func:`cost_to_go`.
        cells: ``(N, 2)`` int cells ``(row, col)``.
        corner_cutting: the diagonal-move rule (the one ``field`` was computed with).

    Returns:
        ``(N,)`` uint8; bit ``j`` set when move ``j`` is legal and
        ``|MOVE_COST[j] + field[next] - field[cell]| <= OPTIMAL_TOL * max(1, field[cell])``, with
        ``next = cell + MOVES[j]`` (the rule of
        :func:`imipath.search.dijkstra.optimal_moves`,
        vectorised over cells). Zero at the goal and at cells that cannot reach it.
    """
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    blocked = np.pad(np.asarray(grid, dtype=np.bool_), 1, constant_values=True)
    dist = np.pad(field, 1, constant_values=np.inf)
    r = cells[:, 0] + 1
    c = cells[:, 1] + 1
    here = dist[r, c]
    masks = np.zeros(cells.shape[0], dtype=np.uint8)
    for k in range(NUM_MOVES):
        dr, dc = int(MOVES[k, 0]), int(MOVES[k, 1])
        ok = ~blocked[r + dr, c + dc]
        if DIAGONAL[k]:
            side_a, side_b = blocked[r + dr, c], blocked[r, c + dc]
            ok &= ~(side_a & side_b) if corner_cutting else ~(side_a | side_b)
        there = dist[r + dr, c + dc]
        ok &= np.isfinite(here) & np.isfinite(there)
        with np.errstate(invalid="ignore"):
            ok &= np.abs(MOVE_COST[k] + there - here) <= OPTIMAL_TOL * np.maximum(1.0, here)
        masks |= ok.astype(np.uint8) << np.uint8(k)
    return masks


def trajectory_moves(trajectory: np.ndarray | list[Cell]) -> np.ndarray:
    """Move indices of the steps of a trajectory.

    Args:
        trajectory: ``(n + 1, 2)`` cells ``p_0..p_n``.

    Returns:
        ``(n,)`` uint8, entry ``k`` the index of ``p_{k+1} - p_k`` in :data:`MOVES`.

    Raises:
        PathError: a step that is not one of the eight moves.
    """
    traj = np.asarray(trajectory, dtype=np.int64).reshape(-1, 2)
    steps = np.diff(traj, axis=0)
    if steps.size and np.abs(steps).max() > 1:
        k = int(np.flatnonzero(np.abs(steps).max(axis=1) > 1)[0])
        raise PathError(f"step {k} of the trajectory jumps from {traj[k]} to {traj[k + 1]}")
    codes = _MOVE_CODE[steps[:, 0] + 1, steps[:, 1] + 1]
    if (codes < 0).any():
        k = int(np.flatnonzero(codes < 0)[0])
        raise PathError(f"step {k} of the trajectory stays at {tuple(traj[k].tolist())}")
    return codes.astype(np.uint8)


def replay(start: Cell, moves: np.ndarray) -> np.ndarray:
    """The trajectory ``(n + 1, 2)`` int64 that ``moves`` ``(n,)`` trace from ``start``."""
    offsets = MOVES[np.asarray(moves, dtype=np.int64)]
    return np.concatenate(([start], start + np.cumsum(offsets, axis=0))).astype(np.int64)


def unpack_masks(masks: np.ndarray) -> np.ndarray:
    """``(N,)`` uint8 masks -> ``(N, 8)`` bool, column ``j`` = bit ``j`` (move ``j``)."""
    m = np.asarray(masks, dtype=np.uint8).reshape(-1, 1)
    return np.unpackbits(m, axis=1, bitorder="little").astype(bool)


def pack_masks(flags: np.ndarray) -> np.ndarray:
    """``(N, 8)`` bool -> ``(N,)`` uint8, the inverse of :func:`unpack_masks`."""
    f = np.asarray(flags, dtype=bool).reshape(-1, NUM_MOVES)
    return np.packbits(f, axis=1, bitorder="little").reshape(-1)


def targets(moves: np.ndarray, masks: np.ndarray, kind: str = "soft") -> np.ndarray:
    """Training target distributions ``pi``.

    Args:
        moves: ``(N,)`` expert move indices.
        masks: ``(N,)`` uint8 optimal-move masks.
        kind: ``"onehot"`` (the expert move) or ``"soft"`` (uniform over the optimal moves; a
            sample with an empty mask falls back to its one-hot target).

    Returns:
        ``(N, 8)`` float32 rows summing to 1.

    Raises:
        ConfigError: unknown ``kind``.
    """
    if kind not in TARGETS:
        raise ConfigError(f"target must be one of {', '.join(TARGETS)}, got {kind!r}")
    moves = np.asarray(moves, dtype=np.int64).reshape(-1)
    onehot = np.zeros((moves.shape[0], NUM_MOVES), dtype=np.float32)
    onehot[np.arange(moves.shape[0]), moves] = 1.0
    if kind == "onehot":
        return onehot
    flags = unpack_masks(masks).astype(np.float32)
    count = flags.sum(axis=1, keepdims=True)
    return np.where(count > 0, flags / np.maximum(count, 1.0), onehot).astype(np.float32)


@dataclass(frozen=True, kw_only=True, eq=False)
class Samples(MoveArrays):
    """The samples of one demonstration (or a concatenation of several).

    Attributes:
        obs: ``(n, 4, W, W)`` float32 observations, channels ``M_S, M_O, M_G, M_T``.
        moves: ``(n,)`` uint8 expert move indices.
        masks: ``(n,)`` uint8 optimal-move masks (bit ``j`` = move ``j``).
        steps: ``(n,)`` int32, ``k`` of each sample (its index along the trajectory).
    """

    obs: np.ndarray
    masks: np.ndarray
    steps: np.ndarray


def demonstration_samples(
    grid: np.ndarray,
    trajectory: np.ndarray | list[Cell],
    *,
    encoder: ObservationEncoder,
    field: np.ndarray | None = None,
    corner_cutting: bool = False,
    limit: int | None = None,
) -> Samples:
    """The samples of one expert trajectory.

    Args:
        grid: the true map ``(H, W)`` bool, True = blocked.
        trajectory: ``(n + 1, 2)`` cells ``p_0 = start .. p_n = goal``.
        encoder: the observation encoder (its ``fov``, ``gamma`` and ``projection``).
        field: the goal's cost-to-go (:func:`cost_to_go`); computed when None.
        corner_cutting: the diagonal-move rule.
        limit: keep only the first ``limit`` samples (None: all ``n``).

    Returns:
        :class:`Samples` with ``min(n, limit)`` entries.

    Raises:
        PathError: a trajectory step that is not a move.
    """
    traj = np.ascontiguousarray(trajectory, dtype=np.int64).reshape(-1, 2)
    moves = trajectory_moves(traj)
    n = moves.shape[0] if limit is None else min(moves.shape[0], int(limit))
    start: Cell = (int(traj[0, 0]), int(traj[0, 1]))
    goal: Cell = (int(traj[-1, 0]), int(traj[-1, 1]))
    if field is None:
        field = cost_to_go(grid, goal, corner_cutting=corner_cutting)
    view = WindowView(grid, encoder.fov)
    obs = np.empty((n, 4, encoder.fov, encoder.fov), dtype=np.float32)
    for k in range(n):
        cell: Cell = (int(traj[k, 0]), int(traj[k, 1]))
        encoder.encode(view.crop(cell), cell, start, goal, traj[: k + 1], out=obs[k])
    return Samples(
        obs=obs,
        moves=moves[:n].copy(),
        masks=optimal_move_masks(grid, field, traj[:n], corner_cutting=corner_cutting),
        steps=np.arange(n, dtype=np.int32),
    )


__all__ = [
    "OPTIMAL_TOL",
    "TARGETS",
    "Samples",
    "cost_to_go",
    "demonstration_samples",
    "optimal_move_masks",
    "pack_masks",
    "replay",
    "targets",
    "trajectory_moves",
    "unpack_masks",
]
