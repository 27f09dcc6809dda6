"""The local goal ``g_local`` (spec §7) and the window cells it may fall back on."""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from imipath.grid.core import Cell
from imipath.observe.encode import cue_cell

_SQRT2_M1 = math.sqrt(2.0) - 1.0
_FOUR = ndimage.generate_binary_structure(2, 1)


def window_reachable(window: np.ndarray, *, corner_cutting: bool = False) -> np.ndarray:
    """Window cells reachable from the centre by legal moves that stay inside the window.

    Under both corner rules a legal diagonal move has a free orthogonal side, so reachability
    equals 4-connectivity of the free cells.

    Args:
        window: ``(fov, fov)`` bool, True = blocked.
        corner_cutting: the diagonal-move rule (does not change the answer; kept for clarity).

    Returns:
        ``(fov, fov)`` bool, True = reachable (the centre always is).
    """
    del corner_cutting  # reachability is the same under both rules (see above)
    c = (window.shape[0] - 1) // 2
    labels, _ = ndimage.label(~window, structure=_FOUR)
    label = labels[c, c]
    if label == 0:  # the agent's own cell reads blocked (dynamic scenes): only itself
        out = np.zeros(window.shape, dtype=np.bool_)
        out[c, c] = True
        return out
    return labels == label


def _octile_field(fov: int, target: Cell) -> np.ndarray:
    """Octile distance of every window cell to ``target`` (window coords), ``(fov, fov)``."""
    dr = np.abs(np.arange(fov) - target[0])[:, None]
    dc = np.abs(np.arange(fov) - target[1])[None, :]
    return _SQRT2_M1 * np.minimum(dr, dc) + np.maximum(dr, dc)


def local_goal(
    window: np.ndarray,
    position: Cell,
    goal: Cell,
    *,
    reachable: np.ndarray | None = None,
    corner_cutting: bool = False,
    projection: str = "polar",
) -> Cell:
    """The local goal ``g_local`` of spec §7, in map coords.

    Args:
        window: ``(fov, fov)`` bool, True = blocked, centred at ``position``.
        position: agent cell, map coords.
        goal: true goal, map coords (may lie outside the window).
        reachable: :func:`window_reachable` of ``window`` when already computed.
        corner_cutting: the diagonal-move rule.
        projection: how an outside goal is drawn on the window (``"polar"``, the paper).

    Returns:
        A reachable free window cell (or the agent's cell when nothing else is reachable), map
        coords.
    """
    fov = int(window.shape[0])
    r = (fov - 1) // 2
    if reachable is None:
        reachable = window_reachable(window, corner_cutting=corner_cutting)
    target = cue_cell(position, goal, fov, projection)  # P'_g, or the goal itself when inside
    if reachable[target]:
        return position[0] - r + target[0], position[1] - r + target[1]
    goal_w = (goal[0] - position[0] + r, goal[1] - position[1] + r)  # may lie off the window
    i, j = nearest_reachable(reachable, target, goal_w)
    return position[0] - r + i, position[1] - r + j


def nearest_reachable(allowed: np.ndarray, target: Cell, goal: Cell) -> Cell:
    """The allowed window cell closest (octile) to ``target``, in window coords.

    Ties go to the cell closer (octile) to ``goal``, then to the first in row-major order.

    Args:
        allowed: ``(fov, fov)`` bool mask of candidate cells; at least one True.
        target: window coords of the cell to approach (e.g. P'_g).
        goal: window coords of the true goal (may lie outside the window).
    """
    fov = int(allowed.shape[0])
    cand = np.flatnonzero(allowed)
    d_target = _octile_field(fov, target).ravel()[cand]
    d_goal = _octile_field(fov, goal).ravel()[cand]
    best = int(cand[np.lexsort((cand, d_goal, d_target))[0]])
    i, j = divmod(best, fov)
    return i, j
