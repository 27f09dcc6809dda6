"""Animations of dynamic episodes: the agent, its window, the moving obstacles and the plan.

Each frame (one per decision, and the final state) shows the true static map, the obstacles at
that time (purple squares; the ones inside the window, i.e. seen, outlined in black) with the
trail of each since ``t = 0`` (green), the agent's trajectory so far (orange, a wait marked by a
ring), the ``fov x fov`` window (cyan), the planner's current plan (dashed) and start and goal,
with the time and the action in the title. Frames are drawn by matplotlib (Agg) and the GIF is
assembled and written atomically by Pillow.
"""

from __future__ import annotations

import io
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from imipath.errors import ConfigError
from imipath.files import atomic_write
from imipath.grid.moves import MOVE_NAMES, STOP
from imipath.grid.scene import Scene
from imipath.planners.dynamic.episode import DynamicStep
from imipath.planners.dynamic.planners import DynamicOnlinePlanner
from imipath.planners.engine.result import PlanResult
from imipath.viz.animate import Progress
from imipath.viz.plot import pyplot

MAX_FRAMES = 300
"""Longest animation; a longer episode shows every n-th decision (and the last)."""


def _frame(
    scene: Scene, steps: Sequence[DynamicStep], k: int, fov: int, result: PlanResult
) -> bytes:
    """PNG bytes of frame ``k`` (``k == len(steps)``: the final state)."""
    plt = pyplot(writing=True)
    h, w = scene.shape
    fig, ax = plt.subplots(figsize=(0.25 * w + 1.2, 0.25 * h + 1.0), dpi=80)
    try:
        ax.imshow(~scene.grid, cmap="gray", vmin=0, vmax=1, interpolation="nearest")
        t = steps[k].time if k < len(steps) else result.steps
        trail = np.array([[s.obstacles[i] for i in range(len(scene.obstacles))] for s in steps])
        final = scene.positions(t)
        for i in range(len(scene.obstacles)):
            cells = (
                np.vstack([trail[: k + 1, i], [final[i]]]) if k >= len(steps) else trail[: k + 1, i]
            )
            ax.plot(cells[:, 1], cells[:, 0], color="#2ca02c", lw=1.0, alpha=0.7)
        seen = set(steps[k].seen) if k < len(steps) else set()
        for i, (r, c) in enumerate(final if k >= len(steps) else steps[k].obstacles):
            ax.add_patch(
                plt.Rectangle(
                    (c - 0.45, r - 0.45),
                    0.9,
                    0.9,
                    facecolor="#7b3294",
                    edgecolor="black" if i in seen else "none",
                    lw=1.5,
                )
            )
        path = np.array(result.path[: k + 1])
        ax.plot(path[:, 1], path[:, 0], color="#ff7f0e", lw=2.0)
        waits = [a for a, b in zip(result.path[:k], result.path[1 : k + 1], strict=True) if a == b]
        for r, c in waits:
            ax.plot(c, r, "o", ms=9, mfc="none", mec="#ff7f0e")
        if k < len(steps):
            r0, c0 = steps[k].position
            half = (fov - 1) / 2 + 0.5
            ax.add_patch(
                plt.Rectangle((c0 - half, r0 - half), fov, fov, fill=False, ec="#17becf", lw=1.5)
            )
            if steps[k].plan:
                plan = np.array(steps[k].plan)
                ax.plot(plan[:, 1], plan[:, 0], "--", color="#d62728", lw=1.2)
            a = steps[k].action
            title = f"t = {t}: {'STOP' if a == STOP else MOVE_NAMES[a]}"
        else:
            title = f"t = {t}: {result.status.value}"
        ax.plot(scene.start[1], scene.start[0], "o", color="#1f77b4", ms=8, mec="black")
        ax.plot(scene.goal[1], scene.goal[0], "*", color="#d62728", ms=14, mec="black")
        ax.set_xlim(-0.5, w - 0.5)
        ax.set_ylim(h - 0.5, -0.5)
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(f"{scene.name} - {result.planner}\n{title}", fontsize=8)
        fig.tight_layout()
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png")
        return buffer.getvalue()
    finally:
        plt.close(fig)


def animate_scene(
    planner: object,
    scene: Scene,
    out: str | os.PathLike[str],
    *,
    rng: int | None = None,
    fps: int = 4,
    progress: Progress | None = None,
) -> PlanResult:
    """Run ``planner`` in ``scene``, write the episode's GIF to ``out``; returns the result.

    ``progress(frames_done, frames_total)`` is called after each frame is drawn.

    Raises:
        ConfigError: a planner without a view (the oracle), or a file that is not ``.gif``.
    """
    from PIL import Image

    if not isinstance(planner, DynamicOnlinePlanner):
        raise ConfigError(f"{getattr(planner, 'name', planner)} has no view to animate")
    dest = Path(out)
    if dest.suffix.lower() != ".gif":
        raise ConfigError(f"dynamic animations are .gif files, got {dest.name!r}")
    steps: list[DynamicStep] = []
    result = planner.plan_scene(scene, rng=rng, record=steps)
    every = -(-(len(steps) + 1) // MAX_FRAMES)
    frames = [*range(0, len(steps), every), len(steps)]
    images = []
    for k in frames:
        images.append(Image.open(io.BytesIO(_frame(scene, steps, k, planner.fov, result))))
        if progress is not None:
            progress(len(images), len(frames))
    buffer = io.BytesIO()
    images[0].save(
        buffer, format="GIF", save_all=True, append_images=images[1:], duration=1000 // fps, loop=0
    )
    with atomic_write(dest, "wb") as fh:
        fh.write(buffer.getvalue())
    return result
