"""Draw maps, planned or executed paths, and the view windows along them."""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np

from imipath.atomic import atomic_write
from imipath.grid.core import Cell
from imipath.planners.result import PlanResult

PATH_COLOURS = ("#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")


def window_corners(path: Sequence[Cell], fov: int, every: int) -> list[Cell]:
    """Top-left map cells of the ``fov`` windows at every ``every``-th position of ``path``."""
    r = (fov - 1) // 2
    picks = list(path[::every])
    if path and picks[-1] != path[-1]:
        picks.append(path[-1])
    return [(p[0] - r, p[1] - r) for p in picks]


def plot_results(
    grid: np.ndarray,
    start: Cell,
    goal: Cell,
    results: Sequence[PlanResult],
    out: str | os.PathLike[str],
    *,
    fov: int | None = None,
    window_every: int | None = None,
    title: str | None = None,
) -> None:
    """Save a PNG of the map with each result's path.

    Args:
        grid: the map ``(H, W)``, True = blocked.
        start, goal: the query cells.
        results: one path each, drawn in its own colour with its planner name and length.
        out: PNG path (written atomically).
        fov: when given, the ``fov x fov`` windows along the first result's path are outlined.
        window_every: draw a window every N steps (default: about 8 windows along the path).
        title: figure title (default: map size).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    h, w = grid.shape
    size = max(4.0, min(10.0, max(h, w) / 6))
    fig, ax = plt.subplots(figsize=(size * w / max(h, w) + 2.5, size * h / max(h, w) + 0.8))
    ax.imshow(~grid, cmap="gray", vmin=0, vmax=1, interpolation="nearest")
    if fov is not None and results and results[0].path:
        path = results[0].path
        every = window_every or max(1, len(path) // 8)
        for r0, c0 in window_corners(path, fov, every):
            ax.add_patch(
                Rectangle(
                    (c0 - 0.5, r0 - 0.5), fov, fov, fill=False, lw=1.0, ec="#2ca02c", alpha=0.6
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
            lw=2.0,
            label=f"{res.planner}: {res.status.value}, length {res.length:.2f}",
        )
    ax.plot(start[1], start[0], "o", color="#ff7f0e", ms=9, label="start")
    ax.plot(goal[1], goal[0], "*", color="#d62728", ms=13, label="goal")
    ax.set_xlim(-0.5, w - 0.5)
    ax.set_ylim(h - 0.5, -0.5)
    ax.set_xlabel("col")
    ax.set_ylabel("row")
    ax.set_title(title or f"{h}x{w} map")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    fig.tight_layout()
    with atomic_write(out, "wb") as fh:
        fig.savefig(fh, format="png", dpi=110)
    plt.close(fig)
