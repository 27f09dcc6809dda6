"""Pictures of a closed-loop run: the composite of the local windows (the paper's Fig. 7a).

The input is a :class:`~imipath.planners.engine.navigator.Navigator`'s ``history``: the cell and the
``fov x fov`` window the robot saw at each decision. The composite rebuilds the workspace from
those windows only (cells no chosen window covered stay grey) and outlines each window in its own
colour, labelled with its step; beside it, the executed trajectory over the camera image (or the
map), as in the paper's Fig. 7b.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from imipath.grid.core import Cell
from imipath.planners.engine.navigator import NavStep
from imipath.prior import Prior
from imipath.viz.plot import pyplot, save_figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

UNSEEN = 0.55
"""Grey level of cells no drawn window covered (free = 1, blocked = 0)."""

_WINDOW_COLOURS = (0, 1, 2, 3, 4, 5, 6, 8, 9)
"""tab10 indices of the window outlines (7, grey, would vanish on the unseen cells)."""


def pick_steps(n: int, count: int) -> list[int]:
    """About ``count`` step indices spread evenly over ``0 .. n - 1``, first and last included."""
    if n <= 0:
        return []
    return sorted({int(round(v)) for v in np.linspace(0, n - 1, max(1, min(count, n)))})


def composite(
    shape: tuple[int, int], history: Sequence[NavStep], steps: Sequence[int]
) -> np.ndarray:
    """The workspace rebuilt from the windows of ``steps``: ``(H, W)`` float, 1 free, 0 blocked,
    :data:`UNSEEN` where no such window reached (later windows drawn over earlier ones)."""
    h, w = shape
    out = np.full((h, w), UNSEEN)
    for k in steps:
        s = history[k]
        fov = s.window.shape[0]
        r0, c0 = s.position[0] - (fov - 1) // 2, s.position[1] - (fov - 1) // 2
        rs, cs = max(r0, 0), max(c0, 0)
        re, ce = min(r0 + fov, h), min(c0 + fov, w)
        out[rs:re, cs:ce] = 1.0 - s.window[rs - r0 : re - r0, cs - c0 : ce - c0]
    return out


def step_trajectories(history: Sequence[NavStep]) -> list[tuple[Cell, ...]]:
    """The trajectory ``p_0..p_t`` at each decision (a cell repeated in a row counted once)."""
    out: list[tuple[Cell, ...]] = []
    cells: list[Cell] = []
    for s in history:
        if not cells or cells[-1] != s.position:
            cells.append(s.position)
        out.append(tuple(cells))
    return out


def phi_along(history: Sequence[NavStep], prior: Prior, start: Cell, goal: Cell) -> np.ndarray:
    """phi at every decision, from the window the robot saw there: ``(len(history), 8)`` float32.

    Windows of another size than the prior's are cropped or padded (blocked) to its ``fov``.
    """
    enc = prior.encoder
    if not history:
        return np.zeros((0, 8), dtype=np.float32)
    obs = np.stack(
        [
            enc.encode(_fit(s.window, enc.fov), s.position, start, goal, traj)
            for s, traj in zip(history, step_trajectories(history), strict=True)
        ]
    )
    return prior.probs(obs)[:, :8]


def _fit(window: np.ndarray, fov: int) -> np.ndarray:
    """``window`` centred in a ``(fov, fov)`` array: cropped, or padded with blocked cells."""
    n = window.shape[0]
    if n == fov:
        return window
    if n > fov:
        d = (n - fov) // 2
        return window[d : d + fov, d : d + fov]
    d = (fov - n) // 2
    return np.pad(window, d, constant_values=True)


def window_colour(i: int) -> tuple[float, float, float, float]:
    """The colour of the ``i``-th outlined window (matplotlib's tab10 without its grey)."""
    from matplotlib import colormaps

    return colormaps["tab10"](_WINDOW_COLOURS[i % len(_WINDOW_COLOURS)])


def draw_composite(
    ax: Axes,
    shape: tuple[int, int],
    history: Sequence[NavStep],
    steps: Sequence[int],
    start: Cell,
    goal: Cell,
) -> None:
    """Fig. 7a on ``ax``: the windows of ``steps``, each outlined and labelled ``t=k``."""
    from matplotlib.patches import Rectangle

    ax.imshow(
        composite(shape, history, steps), cmap="gray", vmin=0, vmax=1, interpolation="nearest"
    )
    for i, k in enumerate(steps):
        s = history[k]
        fov = s.window.shape[0]
        r0, c0 = s.position[0] - (fov - 1) // 2, s.position[1] - (fov - 1) // 2
        colour = window_colour(i)
        ax.add_patch(Rectangle((c0 - 0.5, r0 - 0.5), fov, fov, fill=False, lw=1.8, ec=colour))
        ax.plot(s.position[1], s.position[0], "s", color=colour, ms=4)
        label = {"boxstyle": "round,pad=0.15", "fc": "white", "ec": colour, "lw": 1.5}
        ax.annotate(
            f"t={k}",
            (c0 - 0.5, r0 - 0.5),
            xytext=(1, 1),
            textcoords="offset points",
            fontsize=8,
            va="bottom",
            zorder=5,
            bbox=label,
        )
    _marks(ax, start, goal, shape)


def _marks(ax: Axes, start: Cell, goal: Cell, shape: tuple[int, int]) -> None:
    ax.plot(start[1], start[0], "o", color="#ff7f0e", ms=9, mec="black", label="start", zorder=6)
    ax.plot(goal[1], goal[0], "*", color="#d62728", ms=14, mec="black", label="goal", zorder=6)
    ax.set_xlim(-0.5, shape[1] - 0.5)
    ax.set_ylim(shape[0] - 0.5, -0.5)
    ax.set_xlabel("col (cells)")
    ax.set_ylabel("row (cells)")


def plot_window_composite(
    grid: np.ndarray,
    history: Sequence[NavStep],
    path: Sequence[Cell],
    start: Cell,
    goal: Cell,
    out: str | os.PathLike[str] | None = None,
    *,
    windows: int = 8,
    image: np.ndarray | None = None,
    cell_px: float = 1.0,
    title: str | None = None,
) -> Figure:
    """The paper's Fig. 7: (a) the composite of local windows, (b) the executed trajectory.

    Args:
        grid: the map ``(H, W)`` bool, True = blocked (drawn in (b) when there is no image).
        history: the navigator's decisions (:attr:`Navigator.history`).
        path: the executed trajectory, map cells.
        start, goal: the query cells.
        out: PNG to write (atomically; the figure is then closed), or ``None``.
        windows: about how many windows (a) outlines, spread evenly over the decisions.
        image: ``(height_px, width_px)`` grey camera image for (b), or ``None``.
        cell_px: image pixels per cell side (with ``image``).
        title: the figure's title.

    Returns:
        The figure.
    """
    plt = pyplot(writing=out is not None)
    h, w = grid.shape
    size = 5.5
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(2 * size * w / max(h, w) + 1.2, size + 0.9))
    steps = pick_steps(len(history), windows)
    draw_composite(ax_a, grid.shape, history, steps, start, goal)
    pts = np.asarray(path, dtype=float).reshape(-1, 2)
    ax_a.plot(pts[:, 1], pts[:, 0], ":", color="#1f77b4", lw=1.2)
    ax_a.set_title("(a) local windows along the path", fontsize=10)
    if image is not None:
        extent = (-0.5, image.shape[1] / cell_px - 0.5, image.shape[0] / cell_px - 0.5, -0.5)
        ax_b.imshow(image, cmap="gray", vmin=0, vmax=255, extent=extent, interpolation="nearest")
    else:
        ax_b.imshow(~grid, cmap="gray", vmin=0, vmax=1, interpolation="nearest")
    ax_b.plot(pts[:, 1], pts[:, 0], "-", color="#1f77b4", lw=2.2, label="trajectory")
    _marks(ax_b, start, goal, grid.shape)
    ax_b.set_title("(b) executed trajectory", fontsize=10)
    ax_b.legend(loc="lower right", fontsize=8, framealpha=0.85)
    if title:
        fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    if out is not None:
        save_figure(fig, out)
    return fig


__all__ = [
    "composite",
    "draw_composite",
    "phi_along",
    "pick_steps",
    "plot_window_composite",
    "step_trajectories",
]
