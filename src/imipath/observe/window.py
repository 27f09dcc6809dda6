"""The ``W x W`` view and what the agent knows.

The agent at ``p`` observes the true map inside the ``fov x fov`` window centred at ``p``
(``fov`` odd, at least 3; ``r_max = (fov - 1) / 2``). Window cell ``(i, j)`` is map cell
``(p_row - r_max + i, p_col - r_max + j)``; cells outside the map read as blocked.

Two pieces:

- :class:`WindowView` wraps the true map for one episode. It pads the map by ``r_max`` once, so
  every crop is one slice; the padding never leaves the class. It is the only thing the online
  loop reads the true map through.
- :class:`Knowledge` is what the agent knows. It is fed the cropped windows only, never the map,
  so a planner that reads the world through it cannot peek. Memory ``"none"`` (the paper) knows
  the current window and the agent's own trajectory; memory ``"seen"`` keeps every cell ever
  seen. Whatever the memory, it also keeps the seen layer (every cell ever observed, and which
  were blocked when last observed), the one map of what the agent has seen that the planners
  read. Unknown cells are free (the freespace assumption) wherever a value is needed.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from imipath.errors import ConfigError
from imipath.grid.core import Cell
from imipath.options import short_repr

MEMORY_MODES: tuple[str, ...] = ("none", "seen")
"""The knowledge modes: ``"none"`` (current window + own trajectory, the paper) or ``"seen"``."""


FOV_MAX = 2047
"""Largest ``fov``: a 2047-wide view sees a whole 1024x1024 map from any cell (4 MiB a window)."""


def check_fov(fov: object) -> int:
    """Validate a window size.

    Returns:
        ``fov`` as an ``int``.

    Raises:
        ConfigError: when ``fov`` is not an odd integer in ``3..FOV_MAX``.
    """
    rule = f"fov must be an odd integer in 3..{FOV_MAX} (e.g. 11)"
    if isinstance(fov, bool) or not isinstance(fov, int | np.integer):
        raise ConfigError(f"{rule}, got {fov!r}")
    if fov < 3 or fov > FOV_MAX or fov % 2 == 0:
        raise ConfigError(f"{rule}, got {short_repr(int(fov))}")
    return int(fov)


def check_memory(memory: object) -> str:
    """Validate a knowledge mode.

    Raises:
        ConfigError: when ``memory`` is not one of :data:`MEMORY_MODES`.
    """
    return check_choice("memory", memory, MEMORY_MODES)


def check_choice(name: str, value: object, allowed: tuple[str, ...]) -> str:
    """Validate a named option against the names it may take.

    Raises:
        ConfigError: when ``value`` is not in ``allowed`` (the message lists them).
    """
    if value not in allowed:
        raise ConfigError(f"{name} must be one of {', '.join(allowed)}; got {value!r}")
    return str(value)


def view_radius(fov: int) -> int:
    """``r_max = (fov - 1) // 2``, the window's half width in cells."""
    return (check_fov(fov) - 1) // 2


def window_origin(center: Cell, fov: int) -> Cell:
    """Map cell of window cell ``(0, 0)`` for a window centred at ``center``."""
    r = view_radius(fov)
    return center[0] - r, center[1] - r


def in_window(center: Cell, cell: Cell, fov: int) -> bool:
    """True when ``cell`` lies in the window centred at ``center`` (Chebyshev distance <= r_max)."""
    r = view_radius(fov)
    return abs(cell[0] - center[0]) <= r and abs(cell[1] - center[1]) <= r


def to_window(cell: Cell, origin: Cell) -> Cell:
    """Map cell -> window cell, for a window whose ``(0, 0)`` is map cell ``origin``."""
    return cell[0] - origin[0], cell[1] - origin[1]


def to_map(cell: Cell, origin: Cell) -> Cell:
    """Window cell -> map cell, for a window whose ``(0, 0)`` is map cell ``origin``."""
    return cell[0] + origin[0], cell[1] + origin[1]


def in_map(origin: Cell, fov: int, shape: tuple[int, int]) -> tuple[slice, slice, slice, slice]:
    """The part of the ``fov x fov`` window at ``origin`` (its cell ``(0, 0)``, map coords) that
    lies on a map of ``shape``: ``(map rows, map cols, window rows, window cols)``."""
    (r0, c0), (h, w) = origin, shape
    rs, cs = max(r0, 0), max(c0, 0)
    re, ce = max(min(r0 + fov, h), rs), max(min(c0 + fov, w), cs)  # empty when off the map
    return slice(rs, re), slice(cs, ce), slice(rs - r0, re - r0), slice(cs - c0, ce - c0)


def crop_window(grid: np.ndarray, center: Cell, fov: int) -> np.ndarray:
    """The ``fov x fov`` window of ``grid`` centred at ``center``; outside the map is blocked.

    A one-off crop (no padding kept). For repeated crops of one map, use :class:`WindowView`.

    Args:
        grid: map ``(H, W)`` bool, True = blocked.
        center: ``(row, col)``; may lie anywhere, even off the map.
        fov: odd window size >= 3.

    Returns:
        A new array ``(fov, fov)`` bool, True = blocked.
    """
    rows, cols, wr, wc = in_map(window_origin(center, fov), fov, grid.shape)
    out = np.ones((fov, fov), dtype=np.bool_)
    out[wr, wc] = grid[rows, cols]
    return out


class WindowView:
    """The true map seen through the ``fov x fov`` window, for one episode.

    The map is padded by ``r_max`` blocked cells once, here; crops are plain slices.

    Args:
        grid: the true map ``(H, W)`` bool, True = blocked.
        fov: odd window size >= 3.
    """

    def __init__(self, grid: np.ndarray, fov: int) -> None:
        self.fov = check_fov(fov)
        self.radius = (self.fov - 1) // 2
        self.shape: tuple[int, int] = (int(grid.shape[0]), int(grid.shape[1]))
        self._padded = np.pad(
            np.asarray(grid, dtype=np.bool_), self.radius, mode="constant", constant_values=True
        )

    def crop(self, center: Cell) -> np.ndarray:
        """The window centred at the in-map cell ``center``: a new ``(fov, fov)`` bool array."""
        r, c = center
        if not (0 <= r < self.shape[0] and 0 <= c < self.shape[1]):
            raise ConfigError(f"window centre {center} is outside the {self.shape} map")
        return self._padded[r : r + self.fov, c : c + self.fov].copy()


@dataclass(frozen=True, slots=True)
class SeenPart:
    """A part of the seen layer: map slices and, over them, ``(rows, cols)`` bool arrays.

    Attributes:
        rows, cols: the map rows and columns.
        seen: True = observed at least once.
        blocked: True = blocked when last observed.
    """

    rows: slice
    cols: slice
    seen: np.ndarray
    blocked: np.ndarray


def _read_only(a: np.ndarray) -> np.ndarray:
    view = a.view()
    view.flags.writeable = False
    return view


class Knowledge:
    """What the agent knows about the map.

    Feed it the windows the agent observes with :meth:`observe`; it never sees the map itself.

    Attributes:
        shape: map shape ``(H, W)``.
        fov: window size.
        memory: ``"none"`` or ``"seen"``.
        belief: ``(H, W)`` bool, True = known blocked; unknown cells are free. A read-only view.
        known: ``(H, W)`` bool, True = cell known (memory ``"none"``: the current window and the
            cells of the trajectory; ``"seen"``: every cell ever observed). A read-only view.
        changed: map cells whose ``belief`` changed at the last :meth:`observe`, row-major
            order (what an incremental planner such as D* Lite must update).
        seen: ``(H, W)`` bool, True = observed at least once, whatever the memory. A read-only
            view.
        seen_blocked: ``(H, W)`` bool, True = blocked when last observed (the other agents of
            :meth:`observe` included); never-seen cells free. A read-only view.
        seen_before: the last window's in-map part as the seen layer held it before the last
            :meth:`observe`.

    Args:
        shape: map shape ``(H, W)``.
        fov: odd window size >= 3.
        memory: one of :data:`MEMORY_MODES`.
    """

    def __init__(self, shape: tuple[int, int], fov: int, memory: str = "none") -> None:
        self.shape: tuple[int, int] = (int(shape[0]), int(shape[1]))
        self.fov = check_fov(fov)
        self.memory = check_memory(memory)
        self.radius = (self.fov - 1) // 2
        r, (h, w) = self.radius, self.shape
        # Padded by r_max so that window crops are slices; the border is blocked (outside the map).
        self._border = np.ones((h + 2 * r, w + 2 * r), dtype=np.bool_)
        self._border[r : r + h, r : r + w] = False
        self._border.flags.writeable = False
        self._belief_p = self._border.copy()
        self._seen = np.zeros((h, w), dtype=np.bool_)
        self._seen_blocked = np.zeros((h, w), dtype=np.bool_)
        # Memory "seen" knows the seen cells: one array.
        self._known = self._seen if self.memory == "seen" else np.zeros((h, w), dtype=np.bool_)
        self._visited = np.zeros((h, w), dtype=np.bool_)
        self._last: Cell | None = None
        self._before: tuple[np.ndarray, int, int] | None = None
        nothing = np.zeros((0, 0), dtype=np.bool_)
        self._seen_before = SeenPart(slice(0, 0), slice(0, 0), nothing, nothing)

    @property
    def belief(self) -> np.ndarray:
        """``(H, W)`` bool, True = known blocked, unknown = free (read-only view)."""
        r, (h, w) = self.radius, self.shape
        view = self._belief_p[r : r + h, r : r + w]
        view.flags.writeable = False
        return view

    @property
    def known(self) -> np.ndarray:
        """``(H, W)`` bool, True = known cell (read-only view)."""
        return _read_only(self._known)

    @property
    def seen(self) -> np.ndarray:
        """``(H, W)`` bool, True = observed at least once, whatever the memory (read-only view)."""
        return _read_only(self._seen)

    @property
    def seen_blocked(self) -> np.ndarray:
        """``(H, W)`` bool, True = blocked when last observed, never-seen cells free (read-only
        view)."""
        return _read_only(self._seen_blocked)

    @property
    def seen_before(self) -> SeenPart:
        """The in-map part of the last observed window as the seen layer held it before that
        :meth:`observe` (empty before the first)."""
        return self._seen_before

    @property
    def position(self) -> Cell | None:
        """Where the last window was observed (``None`` before the first observation)."""
        return self._last

    def observe(
        self, window: np.ndarray, position: Cell, *, others: np.ndarray | None = None
    ) -> None:
        """Take in the window the agent sees at ``position``.

        Args:
            window: ``(fov, fov)`` bool, True = blocked, centred at ``position`` (as returned by
                :meth:`WindowView.crop`; out-of-map cells blocked).
            position: the agent's map cell ``(row, col)``.
            others: ``(fov, fov)`` bool, the cells other agents hold now: blocked in the seen
                layer (until seen free), never in ``belief``; ``None``: none.

        Raises:
            ConfigError: when the window has the wrong shape or ``position`` is off the map.
        """
        if window.shape != (self.fov, self.fov):
            raise ConfigError(
                f"window must have shape ({self.fov}, {self.fov}), got {window.shape}"
            )
        pr, pc = int(position[0]), int(position[1])
        if not (0 <= pr < self.shape[0] and 0 <= pc < self.shape[1]):
            raise ConfigError(f"position {position} is outside the {self.shape} map")
        fov, r = self.fov, self.radius
        # Padded coordinates: the window centred at map cell (pr, pc) is [pr:pr+fov, pc:pc+fov].
        last = self._last if self._last is not None else (pr, pc)
        r0, r1 = min(last[0], pr), max(last[0], pr) + fov
        c0, c1 = min(last[1], pc), max(last[1], pc) + fov
        before = self._belief_p[r0:r1, c0:c1].copy()
        if self.memory == "none":
            lr, lc = last
            self._belief_p[lr : lr + fov, lc : lc + fov] = self._border[
                lr : lr + fov, lc : lc + fov
            ]
            self._known[:] = self._visited
        self._belief_p[pr : pr + fov, pc : pc + fov] = (
            window | self._border[pr : pr + fov, pc : pc + fov]
        )
        self._visited[pr, pc] = True
        rows, cols, wr, wc = in_map((pr - r, pc - r), fov, self.shape)
        part = window[wr, wc] if others is None else (window | others)[wr, wc]
        self._seen_before = SeenPart(
            rows, cols, self._seen[rows, cols].copy(), self._seen_blocked[rows, cols].copy()
        )
        self._known[rows, cols] = True
        self._seen[rows, cols] = True
        self._seen_blocked[rows, cols] = part
        self._last = (pr, pc)
        self._before = (before, r0, c0)

    @property
    def changed(self) -> list[Cell]:
        """Map cells whose ``belief`` changed at the last :meth:`observe`, row-major (computed on
        first use: most planners never ask)."""
        if self._before is None:
            return []
        before, r0, c0 = self._before
        h, w = before.shape
        diff = np.argwhere(before != self._belief_p[r0 : r0 + h, c0 : c0 + w])
        r = self.radius
        return [(int(i) + r0 - r, int(j) + c0 - r) for i, j in diff]

    def window_at(self, center: Cell) -> np.ndarray:
        """The belief inside the window centred at ``center``: a new ``(fov, fov)`` bool array.

        Out-of-map cells are blocked, unknown cells free. At the agent's position this equals the
        observed window; at other cells it is what the agent would expect to see there.
        """
        r, c = center
        if not (0 <= r < self.shape[0] and 0 <= c < self.shape[1]):
            raise ConfigError(f"window centre {center} is outside the {self.shape} map")
        return self._belief_p[r : r + self.fov, c : c + self.fov].copy()


def seen_obstacles(positions: list[Cell], center: Cell, fov: int) -> dict[int, Cell]:
    """``id -> window cell`` of the obstacles inside the window centred at ``center``."""
    r = (fov - 1) // 2
    out = {}
    for i, (orow, ocol) in enumerate(positions):
        dr, dc = orow - center[0], ocol - center[1]
        if abs(dr) <= r and abs(dc) <= r:
            out[i] = (dr + r, dc + r)
    return out


def agent_window(static: np.ndarray, seen: Mapping[int, Cell], pos: Cell, goal: Cell) -> np.ndarray:
    """The static-assumption window: ``static`` with the ``seen`` obstacles' window cells blocked,
    except the goal's (the goal is never a wall of this view; static planners need it free)."""
    out = static.copy()
    for i, j in seen.values():
        out[i, j] = True
    fov = static.shape[0]
    r = (fov - 1) // 2
    gi, gj = goal[0] - pos[0] + r, goal[1] - pos[1] + r
    if 0 <= gi < fov and 0 <= gj < fov:
        out[gi, gj] = False
    return out
