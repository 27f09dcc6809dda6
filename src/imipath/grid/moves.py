"""The 8-connected move set, in the one fixed order used everywhere (network output included).

Index order: ``0 N, 1 NE, 2 E, 3 SE, 4 S, 5 SW, 6 W, 7 NW`` as ``(drow, dcol)``;
``8 STOP`` exists only in dynamic scenes. The order carries :data:`MOVES_VERSION`, stored in
every dataset and checkpoint.
"""

from __future__ import annotations

import math

import numpy as np

MOVES_VERSION = 1
"""Version of the move order; bump it if :data:`MOVES` ever changes."""

MOVE_NAMES: tuple[str, ...] = ("N", "NE", "E", "SE", "S", "SW", "W", "NW")
MOVES: np.ndarray = np.array(
    [(-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1)], dtype=np.int64
)
"""Move offsets ``(drow, dcol)``, shape ``(8, 2)``."""
MOVES.setflags(write=False)

NUM_MOVES = 8
STOP = 8
"""Index of the STOP action (dynamic scenes only)."""

SQRT2 = math.sqrt(2.0)
MOVE_COST: np.ndarray = np.array([1.0, SQRT2] * 4, dtype=np.float64)
"""Step cost of each move: 1 straight, sqrt(2) diagonal, shape ``(8,)``."""
MOVE_COST.setflags(write=False)

DIAGONAL: np.ndarray = np.array([False, True] * 4)
"""True for the diagonal moves, shape ``(8,)``."""
DIAGONAL.setflags(write=False)


def move_index(drow: int, dcol: int) -> int:
    """Index of the move ``(drow, dcol)`` in :data:`MOVES`.

    Raises:
        ValueError: when the offset is not one of the eight moves.
    """
    for k in range(NUM_MOVES):
        if MOVES[k, 0] == drow and MOVES[k, 1] == dcol:
            return k
    raise ValueError(f"({drow}, {dcol}) is not an 8-connected move")


def octile(a: tuple[int, int], b: tuple[int, int]) -> float:
    """Octile distance between two cells (exact cost on an empty grid)."""
    dr = abs(a[0] - b[0])
    dc = abs(a[1] - b[1])
    return (SQRT2 - 1.0) * min(dr, dc) + max(dr, dc)


def moved(cell: tuple[int, int], move: int) -> tuple[int, int]:
    """The cell one move ``move`` (index into :data:`MOVES`) from ``cell``, ``(row, col)``."""
    return cell[0] + int(MOVES[move, 0]), cell[1] + int(MOVES[move, 1])


__all__ = [
    "DIAGONAL",
    "MOVES",
    "MOVES_VERSION",
    "MOVE_COST",
    "MOVE_NAMES",
    "NUM_MOVES",
    "SQRT2",
    "STOP",
    "move_index",
    "moved",
    "octile",
]
