"""Episode animations: per decision the map as known, the window, the local plan and phi.

Frames come from a :class:`~imipath.planners.engine.navigator.Navigator` run with
``record=True`` (its history keeps the known map of every step). Each frame shows

- left: the map as the agent knows it then (unknown cells grey, known free white, known blocked
  black), the trajectory so far, the window outline, the local plan and ``g_local``;
- top right: the window itself (what the sensor sees), with the plan inside it;
- bottom right: phi, the prior's move probabilities at that step, as a 3x3 heat map.

GIFs are written with Pillow, MP4 with ffmpeg (when it is installed), both through matplotlib's
animation writers.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from imipath.errors import ConfigError
from imipath.files import atomic_write
from imipath.grid.core import Cell
from imipath.grid.moves import MOVE_NAMES
from imipath.planners.engine.navigator import NavStep
from imipath.planners.engine.online import OnlinePlanner
from imipath.planners.engine.result import PlanResult
from imipath.prior import Prior
from imipath.viz.closed_loop import step_trajectories
from imipath.viz.plot import draw_prior, pyplot

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

FORMATS: tuple[str, ...] = (".gif", ".mp4")
"""File types :func:`animate_episode` writes."""

MAX_FRAMES = 400
"""Longest animation; a longer episode shows every n-th decision (and the last)."""

Progress = Callable[[int, int], None]
"""``progress(frames_done, frames_total)``, called after each frame is drawn."""


def known_image(step: NavStep) -> np.ndarray:
    """``(H, W)`` float: 1 known free, 0 known blocked, 0.6 unknown (needs ``record=True``)."""
    if step.known is None or step.belief is None:
        raise ConfigError("the animation needs a navigator run with record=True")
    return np.where(step.known, np.where(step.belief, 0.0, 1.0), 0.6)


def _draw_frame(
    axes: tuple[Axes, Axes, Axes],
    step: NavStep,
    k: int,
    trajectory: Sequence[Cell],
    phi: np.ndarray | None,
    start: Cell,
    goal: Cell,
    phi_label: str,
) -> None:
    from matplotlib.patches import Rectangle

    ax_map, ax_win, ax_phi = axes
    for ax in axes:
        ax.clear()
    known = known_image(step)
    h, w = known.shape
    fov = step.window.shape[0]
    r0, c0 = step.position[0] - (fov - 1) // 2, step.position[1] - (fov - 1) // 2
    ax_map.imshow(known, cmap="gray", vmin=0, vmax=1, interpolation="nearest")
    pts = np.asarray(trajectory, dtype=float).reshape(-1, 2)
    ax_map.plot(pts[:, 1], pts[:, 0], "-", color="#1f77b4", lw=2, label="trajectory")
    ax_map.add_patch(Rectangle((c0 - 0.5, r0 - 0.5), fov, fov, fill=False, lw=1.5, ec="#17becf"))
    if step.plan:
        plan = np.asarray(step.plan, dtype=float)
        ax_map.plot(plan[:, 1], plan[:, 0], "-", color="#ff7f0e", lw=1.5, label="local plan")
    ax_map.plot(step.g_local[1], step.g_local[0], "X", color="#9467bd", ms=8, label="g_local")
    ax_map.plot(start[1], start[0], "o", color="#ff7f0e", ms=8, mec="black", label="start")
    ax_map.plot(goal[1], goal[0], "*", color="#d62728", ms=13, mec="black", label="goal")
    ax_map.plot(step.position[1], step.position[0], "o", color="#d62728", ms=6)
    ax_map.set_xlim(-0.5, w - 0.5)
    ax_map.set_ylim(h - 0.5, -0.5)
    move = "-" if step.move is None else MOVE_NAMES[step.move]
    ax_map.set_title(f"t={k}  at {step.position}  move {move}", fontsize=10)
    ax_win.imshow(~step.window, cmap="gray", vmin=0, vmax=1, interpolation="nearest")
    if step.plan:
        ax_win.plot(plan[:, 1] - c0, plan[:, 0] - r0, "-", color="#ff7f0e", lw=1.5)
    ax_win.plot(step.g_local[1] - c0, step.g_local[0] - r0, "X", color="#9467bd", ms=8)
    ax_win.plot((fov - 1) / 2, (fov - 1) / 2, "o", color="#d62728", ms=6)
    ax_win.set_xticks([])
    ax_win.set_yticks([])
    ax_win.set_title(f"window {fov}x{fov}", fontsize=9)
    if phi is None:
        ax_phi.axis("off")
        ax_phi.text(0.5, 0.5, "no prior", ha="center", va="center", fontsize=9)
    else:
        draw_prior(ax_phi, phi, phi_label)


def animate_episode(
    history: Sequence[NavStep],
    start: Cell,
    goal: Cell,
    out: str | os.PathLike[str],
    *,
    phis: np.ndarray | None = None,
    phi_label: str = "phi",
    fps: int = 6,
    title: str | None = None,
    progress: Progress | None = None,
) -> Path:
    """Write the animation of a recorded episode (``.gif``, or ``.mp4`` with ffmpeg).

    The frames are rendered into a private temporary folder, then copied to ``out`` with
    :func:`~imipath.files.atomic_write` (a link is followed, a FIFO is written into).

    Args:
        history: the navigator's decisions, recorded with ``record=True``.
        start, goal: the query cells.
        out: the file to write (atomically); its suffix picks the format.
        phis: ``(len(history), 8)`` move probabilities per decision, or ``None`` (no heat map).
        phi_label: the heat map's title.
        fps: frames per second.
        title: the figure's title.
        progress: called after each frame (see :data:`Progress`).

    Returns:
        The path written.

    Raises:
        ConfigError: an empty history, one recorded without ``record=True``, an unknown suffix,
            ``.mp4`` without ffmpeg, or ``phis`` of the wrong length.
    """
    from matplotlib import animation

    dest = Path(out)
    suffix = dest.suffix.lower()
    if suffix not in FORMATS:
        raise ConfigError(f"animations are {' or '.join(FORMATS)} files, got {dest.name!r}")
    if suffix == ".mp4" and not animation.writers.is_available("ffmpeg"):
        raise ConfigError("writing .mp4 needs ffmpeg on the PATH; write a .gif instead")
    if not history:
        raise ConfigError("the episode has no decision to animate")
    if phis is not None and len(phis) != len(history):
        raise ConfigError(f"phis has {len(phis)} rows for {len(history)} decisions")
    known_image(history[0])  # recorded with record=True?
    if isinstance(fps, bool) or not isinstance(fps, int) or fps < 1:
        raise ConfigError(f"fps must be an integer >= 1, got {fps!r}")
    every = -(-len(history) // MAX_FRAMES)
    frames = list(range(0, len(history), every))
    if frames[-1] != len(history) - 1:
        frames.append(len(history) - 1)
    trajectories = step_trajectories(history)
    plt = pyplot(writing=True)
    fig = _figure(plt, history[0].known.shape, title)  # type: ignore[union-attr]
    axes = tuple(fig.axes)

    def update(k: int) -> None:
        phi = None if phis is None else phis[k]
        _draw_frame(axes, history[k], k, trajectories[k], phi, start, goal, phi_label)  # type: ignore[arg-type]

    anim = animation.FuncAnimation(fig, update, frames=frames, blit=False)
    writer = animation.PillowWriter(fps=fps) if suffix == ".gif" else animation.FFMpegWriter(fps)

    def saved(i: int, n: int) -> None:
        if progress is not None:
            progress(i + 1, n)

    with tempfile.TemporaryDirectory(prefix="imipath-animation-") as folder:
        frames_file = Path(folder) / f"animation{suffix}"
        try:
            anim.save(frames_file, writer=writer, dpi=90, progress_callback=saved)
        finally:
            plt.close(fig)
        with frames_file.open("rb") as src, atomic_write(dest, "wb") as fh:
            shutil.copyfileobj(src, fh)
    return dest


def check_animation(planner: object, out: str | os.PathLike[str]) -> OnlinePlanner:
    """Fail early when :func:`animate_plan` cannot animate ``planner`` into ``out``.

    Returns:
        ``planner`` (an online planner).

    Raises:
        ConfigError: not an online planner, an unknown suffix, or ``.mp4`` without ffmpeg.
    """
    from matplotlib import animation

    if not isinstance(planner, OnlinePlanner):
        raise ConfigError(
            f"--animate needs an online planner (one under the fov view); "
            f"{getattr(planner, 'name', planner)!r} sees the whole map"
        )
    suffix = Path(out).suffix.lower()
    if suffix not in FORMATS:
        raise ConfigError(f"animations are {' or '.join(FORMATS)} files, got {Path(out).name!r}")
    if suffix == ".mp4" and not animation.writers.is_available("ffmpeg"):
        raise ConfigError("writing .mp4 needs ffmpeg on the PATH; write a .gif instead")
    return planner


def planner_prior(planner: object) -> tuple[Prior, str]:
    """The prior whose phi an animation shows, and the heat map's title.

    A learned planner's own prior; for any other planner the shipped model's, labelled as not
    used by the planner.
    """
    from imipath.prior import resolve

    own = getattr(planner, "prior", None)
    if callable(own):
        return own(), "phi"
    model = getattr(planner, "model", None)
    if getattr(planner, "fusion", "none") != "none":
        return (model if isinstance(model, Prior) else resolve(model)), "phi"
    return resolve(None), "phi of the shipped model\n(not used by this planner)"


def animate_plan(
    planner: object,
    grid: np.ndarray,
    start: Cell,
    goal: Cell,
    out: str | os.PathLike[str],
    *,
    rng: np.random.Generator | None = None,
    fps: int = 6,
    progress: Progress | None = None,
) -> PlanResult:
    """Run an online planner's episode through a recording navigator and animate it.

    The episode is the one ``planner.plan(grid, start, goal, rng=rng)`` runs (the navigator's
    results equal ``plan()``'s), so its result is returned in place of ``plan()``'s.

    Returns:
        The episode's result.

    Raises:
        ConfigError: see :func:`check_animation` and :func:`animate_episode`.
    """
    from imipath.planners.engine.navigator import Navigator, SimulatedRobot, drive
    from imipath.viz.closed_loop import phi_along

    planner = check_animation(planner, out)
    nav = Navigator(planner, grid.shape, record=True)
    result = drive(
        nav,
        SimulatedRobot(grid, start, fov=planner.fov, corner_cutting=planner.corner_cutting),
        goal,
        rng=rng,
    )
    prior, label = planner_prior(planner)
    title = f"{result.planner}: {result.status.value}, {result.steps} moves"
    phis = phi_along(nav.history, prior, start, goal)
    animate_episode(
        nav.history,
        start,
        goal,
        out,
        phis=phis,
        phi_label=label,
        fps=fps,
        title=title,
        progress=progress,
    )
    return result


def _figure(plt: object, shape: tuple[int, int], title: str | None) -> Figure:
    h, w = shape
    side = 5.0
    fig: Figure = plt.figure(figsize=(side * w / max(h, w) + 3.2, side + 0.9))  # type: ignore[attr-defined]
    spec = fig.add_gridspec(2, 2, width_ratios=(3.0, 1.2), height_ratios=(1.0, 1.0))
    fig.add_subplot(spec[:, 0])
    fig.add_subplot(spec[0, 1])
    fig.add_subplot(spec[1, 1])
    if title:
        fig.suptitle(title, fontsize=11)
    fig.legend(handles=_legend_handles(), loc="lower center", ncol=6, fontsize=8, frameon=False)
    fig.subplots_adjust(left=0.07, right=0.97, top=0.9, bottom=0.13, wspace=0.15, hspace=0.3)
    return fig


def _legend_handles() -> list[object]:
    """Proxy artists for the figure legend (the axes are redrawn every frame)."""
    from matplotlib.lines import Line2D

    def mark(marker: str, colour: str, size: float, label: str) -> Line2D:
        return Line2D([], [], ls="", marker=marker, color=colour, ms=size, mec="black", label=label)

    return [
        Line2D([], [], color="#1f77b4", lw=2, label="trajectory"),
        Line2D([], [], color="#ff7f0e", lw=1.5, label="local plan"),
        Line2D([], [], color="#17becf", lw=1.5, label="window"),
        mark("X", "#9467bd", 8, "g_local"),
        mark("o", "#ff7f0e", 8, "start"),
        mark("*", "#d62728", 12, "goal"),
    ]


__all__ = [
    "FORMATS",
    "MAX_FRAMES",
    "Progress",
    "animate_episode",
    "animate_plan",
    "check_animation",
    "known_image",
    "planner_prior",
]
