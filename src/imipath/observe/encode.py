"""The 4-channel observation, the network input.

An observation at position ``p`` is a float32 array ``(4, W, W)`` with channels, in this order,
:data:`CHANNELS` = ``(M_S, M_O, M_G, M_T)``:

- ``M_S`` / ``M_G``: a single 1 at the start / goal cue. Inside the window (Chebyshev distance from
  ``p`` <= ``r_max``) the cue is the true cell. Outside, ``projection="polar"`` (the paper's P'_g)
  puts it on the circle of radius ``r_max``: with ``dx = col offset``, ``dy = -row offset`` (y up),
  ``theta = atan2(dy, dx)``, ``x~ = c + r_max cos(theta)``, ``y~ = c - r_max sin(theta)``, the cue
  is window cell ``(floor(y~ + 0.5), floor(x~ + 0.5))``; ``projection="clamp"`` clamps each axis of
  the offset to ``[-r_max, r_max]`` instead (POGEMA's choice).
- ``M_O``: 1 where blocked (outside the map included), 0 where free or unknown: what the agent
  knows, not the true map.
- ``M_T``: decayed visit history, ``M_T(i, j) = sum_k gamma^(T - k) [p_k == cell (i, j)]`` over
  the trajectory ``p_0..p_T`` (``p_T = p``), revisits adding up.

Window cell ``(i, j)`` is map cell ``(p_row - r_max + i, p_col - r_max + j)``; centre ``c = r_max``.
The channel order and :data:`OBS_VERSION` live here and nowhere else; :func:`encoding_spec` gives
the dict to store with every dataset and checkpoint.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from imipath.errors import ConfigError, QueryError
from imipath.grid.core import Cell
from imipath.grid.moves import MOVES_VERSION
from imipath.observe.window import check_choice, check_fov

CHANNELS: tuple[str, ...] = ("M_S", "M_O", "M_G", "M_T")
"""Channel order of an observation (the paper's order)."""

OBS_VERSION = 1
"""Version of the observation encoding; bump it whenever a channel's meaning changes."""

PROJECTIONS: tuple[str, ...] = ("polar", "clamp")
"""How a cue outside the window is drawn on it: the paper's circle, or per-axis clamping."""

CH_START, CH_OBSTACLE, CH_GOAL, CH_HISTORY = 0, 1, 2, 3
"""Indices of the channels in :data:`CHANNELS`."""


@njit(cache=True)
def _history_core(
    traj: np.ndarray, r0: int, c0: int, fov: int, gamma: float, out: np.ndarray
) -> None:
    """Add ``gamma**(T - k)`` at each trajectory cell ``p_k`` inside the window to ``out``.

    ``traj`` is ``(T + 1, 2)`` int64 map cells, ``(r0, c0)`` the map cell of window ``(0, 0)``,
    ``out`` a ``(fov, fov)`` float32 array (weights computed in float64).
    """
    weight = 1.0
    for k in range(traj.shape[0] - 1, -1, -1):
        i = traj[k, 0] - r0
        j = traj[k, 1] - c0
        if 0 <= i < fov and 0 <= j < fov:
            out[i, j] += weight
        weight *= gamma


def project_offset(drow: int, dcol: int, fov: int, projection: str = "polar") -> Cell:
    """Window cell of a cue at map offset ``(drow, dcol)`` from the window centre.

    Args:
        drow: cue row minus agent row (cells).
        dcol: cue column minus agent column (cells).
        fov: odd window size >= 3.
        projection: ``"polar"`` (the paper's P'_g) or ``"clamp"`` (per-axis clamping).

    Returns:
        ``(row, col)`` in window coordinates, each in ``[0, fov)``.
    """
    r = (fov - 1) // 2
    if abs(drow) <= r and abs(dcol) <= r:
        return r + drow, r + dcol
    if projection == "clamp":
        return r + min(max(drow, -r), r), r + min(max(dcol, -r), r)
    theta = math.atan2(-drow, dcol)  # dy = -drow (y up), dx = dcol
    x = r + r * math.cos(theta)
    y = r - r * math.sin(theta)
    return math.floor(y + 0.5), math.floor(x + 0.5)


def cue_cell(position: Cell, target: Cell, fov: int, projection: str = "polar") -> Cell:
    """Window cell where ``target`` (start or goal, map coords) is drawn, seen from ``position``."""
    return project_offset(
        target[0] - position[0], target[1] - position[1], fov, projection=projection
    )


def check_projection(projection: object) -> str:
    """Validate a projection name.

    Raises:
        ConfigError: when ``projection`` is not one of :data:`PROJECTIONS`.
    """
    return check_choice("projection", projection, PROJECTIONS)


def check_gamma(gamma: object) -> float:
    """Validate the history decay.

    Raises:
        ConfigError: when ``gamma`` is not a number in ``(0, 1]``.
    """
    try:
        value = float(gamma)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ConfigError(f"gamma must be a number in (0, 1], got {gamma!r}") from None
    if not 0.0 < value <= 1.0:
        raise ConfigError(f"gamma must be in (0, 1] (e.g. 0.9), got {value}")
    return value


def encoding_spec(fov: int = 11, gamma: float = 0.9, projection: str = "polar") -> dict[str, Any]:
    """What to store with a dataset or model so an observation can be rebuilt exactly.

    Returns:
        A JSON-ready dict: ``channels``, ``obs_version``, ``fov``, ``gamma``, ``projection``,
        ``moves_version``.
    """
    return {
        "channels": list(CHANNELS),
        "obs_version": OBS_VERSION,
        "fov": check_fov(fov),
        "gamma": check_gamma(gamma),
        "projection": check_projection(projection),
        "moves_version": MOVES_VERSION,
    }


@dataclass(frozen=True, kw_only=True)
class ObservationEncoder:
    """Builds ``(4, fov, fov)`` float32 observations.

    Attributes:
        fov: window size, odd, 3..2047.
        gamma: history decay in ``(0, 1]``; a visit ``j`` steps ago weighs ``gamma**j``.
        projection: ``"polar"`` (the paper) or ``"clamp"`` for cues outside the window.
    """

    fov: int = 11
    gamma: float = 0.9
    projection: str = "polar"

    def __post_init__(self) -> None:
        check_fov(self.fov)
        object.__setattr__(self, "gamma", check_gamma(self.gamma))
        check_projection(self.projection)

    def spec(self) -> dict[str, Any]:
        """:func:`encoding_spec` of this encoder."""
        return encoding_spec(self.fov, self.gamma, self.projection)

    def encode(
        self,
        window: np.ndarray,
        position: Cell,
        start: Cell,
        goal: Cell,
        trajectory: Sequence[Cell] | np.ndarray,
        *,
        out: np.ndarray | None = None,
    ) -> np.ndarray:
        """One observation.

        Args:
            window: ``(fov, fov)`` bool, True = blocked, centred at ``position``: what the agent
                knows there (out-of-map blocked, unknown free).
            position: agent cell ``(row, col)``, map coords.
            start: start cell, map coords.
            goal: goal cell, map coords.
            trajectory: ``p_0..p_T``, map coords, a sequence of cells or an int array
                ``(T + 1, 2)``; its last cell must be ``position``.
            out: optional ``(4, fov, fov)`` float32 array to fill (avoids an allocation).

        Returns:
            ``(4, fov, fov)`` float32, channels :data:`CHANNELS`.

        Raises:
            QueryError: a window of the wrong shape, or a trajectory that does not end at
                ``position``.
        """
        fov = self.fov
        if window.shape != (fov, fov):
            raise QueryError(f"window must have shape ({fov}, {fov}), got {window.shape}")
        if out is None:
            obs = np.zeros((4, fov, fov), dtype=np.float32)
        else:
            obs = out
            obs.fill(0.0)
        pr, pc = int(position[0]), int(position[1])
        obs[CH_OBSTACLE] = window
        sr, sc = cue_cell((pr, pc), start, fov, self.projection)
        obs[CH_START, sr, sc] = 1.0
        gr, gc = cue_cell((pr, pc), goal, fov, self.projection)
        obs[CH_GOAL, gr, gc] = 1.0
        traj = self._checked_trajectory((pr, pc), trajectory)
        r = (fov - 1) // 2
        _history_core(traj, pr - r, pc - r, fov, self.gamma, obs[CH_HISTORY])
        return obs

    def history(self, position: Cell, trajectory: Sequence[Cell] | np.ndarray) -> np.ndarray:
        """The ``M_T`` channel alone: ``(fov, fov)`` float32 decayed visit counts.

        Raises:
            QueryError: when ``trajectory`` is empty or does not end at ``position``.
        """
        traj = self._checked_trajectory(position, trajectory)
        fov = self.fov
        r = (fov - 1) // 2
        out = np.zeros((fov, fov), dtype=np.float32)
        _history_core(traj, position[0] - r, position[1] - r, fov, self.gamma, out)
        return out

    @staticmethod
    def _checked_trajectory(position: Cell, trajectory: Sequence[Cell] | np.ndarray) -> np.ndarray:
        """``trajectory`` as a C-contiguous int64 ``(T + 1, 2)`` array ending at ``position``."""
        traj = np.ascontiguousarray(trajectory, dtype=np.int64)
        if traj.ndim != 2 or traj.shape[0] == 0 or traj.shape[1] != 2:
            raise QueryError("trajectory must hold at least the current position as (row, col)")
        if traj[-1, 0] != position[0] or traj[-1, 1] != position[1]:
            raise QueryError(
                f"trajectory ends at {tuple(traj[-1].tolist())}, not at the position {position}"
            )
        return traj


def encode_observation(
    window: np.ndarray,
    position: Cell,
    start: Cell,
    goal: Cell,
    trajectory: Sequence[Cell] | np.ndarray,
    *,
    gamma: float = 0.9,
    projection: str = "polar",
) -> np.ndarray:
    """One ``(4, W, W)`` float32 observation; ``W`` is the window's side.

    A convenience over :class:`ObservationEncoder` (build the encoder once in loops).
    """
    encoder = ObservationEncoder(fov=int(window.shape[0]), gamma=gamma, projection=projection)
    return encoder.encode(window, position, start, goal, trajectory)
