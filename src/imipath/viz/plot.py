"""Draw maps, planned or executed paths, the view windows along them, and the prior phi.

The ``plot_*`` functions return their :class:`~matplotlib.figure.Figure`. They leave
matplotlib's backend alone (a notebook shows the figure), except when they write a file on a
machine without a display before pyplot was imported: then they pick the non-interactive Agg
backend, so nothing tries to open a window.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING

import numpy as np

from imipath.errors import ConfigError
from imipath.extras import needs
from imipath.files import atomic_write
from imipath.grid.core import Cell
from imipath.grid.moves import MOVES
from imipath.planners.engine.result import PlanResult

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

PATH_COLOURS = ("#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")

FIGURE_FORMATS = {".png": "png", ".pdf": "pdf", ".svg": "svg", ".jpg": "jpeg", ".jpeg": "jpeg"}
"""Figure file suffixes and the format each is written in."""


def figure_format(out: str | os.PathLike[str]) -> str:
    """The format a figure file's suffix asks for; PNG for a name without one (``/dev/stdout``).

    Raises:
        ConfigError: a suffix not in :data:`FIGURE_FORMATS`.
    """
    suffix = Path(out).suffix.lower()
    if suffix and suffix not in FIGURE_FORMATS:
        raise ConfigError(f"figures are {', '.join(FIGURE_FORMATS)} files, got {Path(out).name!r}")
    return FIGURE_FORMATS.get(suffix, "png")


def window_corners(path: Sequence[Cell], fov: int, every: int) -> list[Cell]:
    """Top-left map cells of the ``fov`` windows at every ``every``-th position of ``path``."""
    r = (fov - 1) // 2
    picks = list(path[::every])
    if path and picks[-1] != path[-1]:
        picks.append(path[-1])
    return [(p[0] - r, p[1] - r) for p in picks]


def has_display() -> bool:
    """True when figures can open windows here (macOS, Windows, or an X / Wayland display)."""
    return sys.platform in ("darwin", "win32") or bool(
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    )


def pyplot(*, writing: bool = False) -> ModuleType:
    """matplotlib's pyplot, on the Agg backend only to write a file headless (see the module
    docstring); an explicit backend choice (``MPLBACKEND``, an earlier import) is kept.

    Raises:
        MissingExtraError: matplotlib is not installed (``imipath[viz]``).
    """
    with needs("viz"):
        if writing and "matplotlib.pyplot" not in sys.modules and not has_display():
            import matplotlib

            if "MPLBACKEND" not in os.environ:
                matplotlib.use("Agg")
        import matplotlib.pyplot as plt

    return plt


def draw_map(
    ax: Axes,
    grid: np.ndarray,
    start: Cell,
    goal: Cell,
    results: Sequence[PlanResult],
    *,
    fov: int | None = None,
    window_every: int | None = None,
    title: str | None = None,
) -> None:
    """Draw the map, each result's path, and (with ``fov``) the windows along the first path."""
    with needs("viz"):
        from matplotlib.patches import Rectangle

    h, w = grid.shape
    ax.imshow(~grid, cmap="gray", vmin=0, vmax=1, interpolation="nearest")
    if fov is not None and results and results[0].path:
        path = results[0].path
        every = window_every or max(1, len(path) // 8)
        for r0, c0 in window_corners(path, fov, every):
            ax.add_patch(
                Rectangle(
                    (c0 - 0.5, r0 - 0.5), fov, fov, fill=False, lw=1.0, ec="#17becf", alpha=0.7
                )
            )
    for i, res in enumerate(results):
        if not res.path:
            continue
        pts = np.asarray(res.path)
        ax.plot(
            pts[:, 1],
            pts[:, 0],
            "-",
            color=PATH_COLOURS[i % len(PATH_COLOURS)],
            lw=max(1.0, 3.5 - 0.8 * i),
            alpha=0.9,
            label=f"{res.planner}: {res.status.value}, length {res.length:.2f}",
        )
    ax.plot(start[1], start[0], "o", color="#ff7f0e", ms=9, label="start")
    ax.plot(goal[1], goal[0], "*", color="#d62728", ms=13, label="goal")
    ax.set_xlim(-0.5, w - 0.5)
    ax.set_ylim(h - 0.5, -0.5)
    ax.set_xlabel("col")
    ax.set_ylabel("row")
    ax.set_title(title or f"{h}x{w} map")


def draw_prior(ax: Axes, phi: np.ndarray, title: str) -> None:
    """Draw one phi ``(8,)`` as a 3x3 heat map: the agent in the centre, each move in its place."""
    board = np.full((3, 3), np.nan)
    for k, (dr, dc) in enumerate(MOVES):
        board[1 + dr, 1 + dc] = phi[k]
    ax.imshow(board, cmap="viridis", vmin=0.0, vmax=1.0)
    for (r, c), v in np.ndenumerate(board):
        if not np.isnan(v):
            colour = "white" if v < 0.5 else "black"
            ax.text(c, r, f"{v:.2f}", ha="center", va="center", fontsize=7, color=colour)
    ax.text(1, 1, "agent", ha="center", va="center", fontsize=6)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title, fontsize=8)


def save_figure(fig: Figure, out: str | os.PathLike[str], *, dpi: int = 110) -> None:
    """Write ``fig`` atomically in the format of its suffix (:func:`figure_format`), and close it
    (it stays usable, e.g. to save again).

    Raises:
        ConfigError: an unknown suffix.
    """
    kind = figure_format(out)
    with atomic_write(out, "wb") as fh:
        fig.savefig(fh, format=kind, dpi=dpi, bbox_inches="tight")
    pyplot(writing=True).close(fig)


def plot_results(
    grid: np.ndarray,
    start: Cell,
    goal: Cell,
    results: Sequence[PlanResult],
    out: str | os.PathLike[str] | None = None,
    *,
    fov: int | None = None,
    window_every: int | None = None,
    title: str | None = None,
) -> Figure:
    """The map with each result's path; saved as a PNG when ``out`` is given.

    Args:
        grid: the map ``(H, W)``, True = blocked.
        start, goal: the query cells.
        results: one path each, drawn in its own colour with its planner name and length.
        out: PNG path (written atomically; the figure is then closed), or ``None``.
        fov: when given, the ``fov x fov`` windows along the first result's path are outlined.
        window_every: draw a window every N steps (default: about 8 windows along the path).
        title: figure title (default: map size).

    Returns:
        The figure.
    """
    plt = pyplot(writing=out is not None)
    h, w = grid.shape
    size = max(4.0, min(10.0, max(h, w) / 6))
    fig, ax = plt.subplots(figsize=(size * w / max(h, w) + 2.5, size * h / max(h, w) + 0.8))
    draw_map(ax, grid, start, goal, results, fov=fov, window_every=window_every, title=title)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    fig.tight_layout()
    if out is not None:
        save_figure(fig, out)
    return fig


def plot_with_prior(
    grid: np.ndarray,
    start: Cell,
    goal: Cell,
    results: Sequence[PlanResult],
    phis: np.ndarray,
    steps: Sequence[int],
    out: str | os.PathLike[str] | None = None,
    *,
    fov: int,
    title: str | None = None,
) -> Figure:
    """The map panel of :func:`plot_results` above a row of phi heat maps (saved when ``out``).

    Args:
        phis: ``(len(steps), 8)`` move probabilities at ``results[0].path[k]`` for k in ``steps``.
        steps: the step indices of ``phis``; their cells are marked on the map.

    Returns:
        The figure.
    """
    plt = pyplot(writing=out is not None)
    n = len(steps)
    fig = plt.figure(figsize=(max(8.0, 1.8 * n), 9.5))
    grid_spec = fig.add_gridspec(2, max(n, 1), height_ratios=(4.0, 1.0))
    ax = fig.add_subplot(grid_spec[0, :])
    draw_map(ax, grid, start, goal, results, fov=fov, title=title)
    path = results[0].path
    for k in steps:
        ax.annotate(f"t={k}", (path[k][1], path[k][0]), color="#9467bd", fontsize=8,
                    xytext=(4, -4), textcoords="offset points")  # fmt: skip
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    for i, (k, phi) in enumerate(zip(steps, phis, strict=True)):
        draw_prior(fig.add_subplot(grid_spec[1, i]), phi, f"phi at t={k} {tuple(path[k])}")
    fig.tight_layout()
    if out is not None:
        save_figure(fig, out)
    return fig
