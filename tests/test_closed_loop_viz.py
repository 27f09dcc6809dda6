"""Pictures of closed-loop runs: the window composite (Fig. 7a), animations, the backend rule."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from oracle import LinearPrior

from imipath.errors import ConfigError
from imipath.planners import make_planner
from imipath.planners.engine.navigator import Navigator, SimulatedRobot, drive
from imipath.viz.animate import animate_episode, animate_plan, check_animation
from imipath.viz.closed_loop import (
    UNSEEN,
    composite,
    phi_along,
    pick_steps,
    plot_window_composite,
    step_trajectories,
)

SRC = Path(__file__).resolve().parents[1] / "src"


def _run(record: bool = True) -> tuple[np.ndarray, Navigator, tuple]:
    grid = np.zeros((12, 14), dtype=bool)
    grid[4:7, 6] = True
    nav = Navigator("astar_local", grid.shape, fov=5, record=record)
    result = drive(nav, SimulatedRobot(grid, (5, 1), fov=5), (5, 12))
    assert result.solved
    return grid, nav, result.path


def test_pick_steps() -> None:
    assert pick_steps(0, 8) == []
    assert pick_steps(3, 8) == [0, 1, 2]
    assert pick_steps(100, 5) == [0, 25, 50, 74, 99]


def test_composite_is_made_of_the_windows_only() -> None:
    grid, nav, _ = _run()
    steps = [0, len(nav.history) - 1]
    img = composite(grid.shape, nav.history, steps)
    for k in steps:
        r, c = nav.history[k].position
        np.testing.assert_array_equal(
            img[r - 2 : r + 3, max(c - 2, 0) : c + 3] == 0.0,
            grid[r - 2 : r + 3, max(c - 2, 0) : c + 3],
        )
    assert img[0, 7] == UNSEEN  # no chosen window reached it
    assert set(np.unique(img)) <= {0.0, 1.0, UNSEEN}


def test_step_trajectories_and_phi() -> None:
    grid, nav, path = _run()
    trajs = step_trajectories(nav.history)
    assert trajs[-1] == tuple(path[:-1])
    phis = phi_along(nav.history, LinearPrior(7), (5, 1), (5, 12))  # 5x5 windows padded to 7
    assert phis.shape == (len(nav.history), 8)
    np.testing.assert_allclose(phis.sum(axis=1), 1.0, rtol=1e-5)


def test_composite_figure_is_returned_and_written(tmp_path: Path) -> None:
    grid, nav, path = _run(record=False)
    fig = plot_window_composite(grid, nav.history, path, (5, 1), (5, 12), windows=4)
    assert len(fig.axes) == 2
    out = tmp_path / "fig7.png"
    image = np.kron(np.where(grid, 40, 200), np.ones((4, 4)))
    plot_window_composite(grid, nav.history, path, (5, 1), (5, 12), out, image=image, cell_px=4)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_gif_animation(tmp_path: Path) -> None:
    _, nav, _ = _run()
    out = tmp_path / "run.gif"
    phis = phi_along(nav.history, LinearPrior(5), (5, 1), (5, 12))
    animate_episode(nav.history, (5, 1), (5, 12), out, phis=phis)
    from PIL import Image

    with Image.open(out) as im:
        assert im.format == "GIF" and im.n_frames == len(nav.history)


def test_animation_errors(tmp_path: Path) -> None:
    _, nav, _ = _run(record=False)
    with pytest.raises(ConfigError, match="record=True"):
        animate_episode(nav.history, (5, 1), (5, 12), tmp_path / "a.gif")
    with pytest.raises(ConfigError, match="gif"):
        animate_episode(nav.history, (5, 1), (5, 12), tmp_path / "a.avi")
    with pytest.raises(ConfigError, match="online"):
        check_animation(make_planner("astar_global"), tmp_path / "a.gif")
    assert not list(tmp_path.iterdir())


def test_mp4_needs_ffmpeg(tmp_path: Path) -> None:
    from matplotlib import animation

    grid, _, _ = _run()
    planner = make_planner("astar_local", fov=5)
    if not animation.writers.is_available("ffmpeg"):
        with pytest.raises(ConfigError, match="ffmpeg"):
            check_animation(planner, tmp_path / "run.mp4")
        return
    animate_plan(planner, grid, (5, 1), (5, 12), tmp_path / "run.mp4")
    assert (tmp_path / "run.mp4").stat().st_size > 0


def _backend_after(code: str) -> str:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["PYTHONPATH"] = str(SRC)
    prelude = (
        "import numpy as np\n"
        "from imipath.planners import make_planner\n"
        "from imipath.viz.plot import plot_results\n"
        "g = np.zeros((12, 12), bool)\n"
        "r = make_planner('astar_global').plan(g, (0, 0), (11, 11))\n"
    )
    out = subprocess.run(
        [
            sys.executable,
            "-c",
            prelude + code + "\nimport matplotlib\nprint(matplotlib.get_backend().lower())",
        ],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return out.stdout.split()[-1]


def test_backend_left_alone_unless_writing_headless(tmp_path: Path) -> None:
    out = tmp_path / "p.png"
    assert _backend_after(f"plot_results(g, (0, 0), (11, 11), [r], {str(out)!r})") == "agg"
    assert out.is_file()
    chosen = "import matplotlib; matplotlib.use('svg')\nimport matplotlib.pyplot\n"
    fig = f"f = plot_results(g, (0, 0), (11, 11), [r], {str(out)!r})\nassert f.axes\n"
    assert _backend_after(chosen + fig) == "svg"
