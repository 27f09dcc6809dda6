"""``imipath navigate`` (camera image -> closed loop -> Fig. 7) and ``imipath plan --animate``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from imipath.cli.main import main
from imipath.grid.formats import parse_ascii, write_ascii

PX_PER_MM = 3


@pytest.fixture()
def photo(tmp_path: Path) -> Path:
    """A 30 mm x 24 mm top view, 3 px/mm: a bright U-shaped channel, 3 mm wide, on dark."""
    img = np.full((24 * PX_PER_MM, 30 * PX_PER_MM), 50, dtype=np.uint8)
    for r0, r1, c0, c1 in ((2, 5, 2, 28), (2, 22, 25, 28), (19, 22, 2, 28)):  # mm
        img[r0 * PX_PER_MM : r1 * PX_PER_MM, c0 * PX_PER_MM : c1 * PX_PER_MM] = 210
    noise = np.random.default_rng(0).integers(-15, 16, img.shape)
    path = tmp_path / "photo.png"
    Image.fromarray(np.clip(img + noise, 0, 255).astype(np.uint8)).save(path)
    return path


def _navigate(capsys: pytest.CaptureFixture[str], photo: Path, *extra: str) -> tuple[int, str, str]:
    argv = [
        "navigate",
        "--image",
        str(photo),
        "--width-mm",
        "30",
        "--cell-mm",
        "1",
        "--fov-mm",
        "5",
        "--planner",
        "dstar_lite",
        "--start",
        "3,3",
        "--goal",
        "20,3",
        *extra,
    ]
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_navigate_json(capsys: pytest.CaptureFixture[str], photo: Path) -> None:
    code, out, _ = _navigate(capsys, photo, "--json")
    assert code == 0
    res = json.loads(out)
    assert res["status"] == "solved" and res["otsu"] and res["fov"] == 5
    assert res["grid"] == [24, 30] and res["cell_px"] == pytest.approx(3.0)
    assert res["path"][0] == [3, 3] and res["path"][-1] == [20, 3]
    assert all(c[1] >= 2 and (c[0] < 5 or c[0] >= 19 or c[1] >= 25) for c in res["path"])
    assert res["length_mm"] == pytest.approx(res["length_cells"])


def test_pixels_give_the_same_run(capsys: pytest.CaptureFixture[str], photo: Path) -> None:
    _, cells, _ = _navigate(capsys, photo, "--json")
    # the same two cells in pixels (3 px per cell); later flags override _navigate's defaults
    _, pixels_out, _ = _navigate(
        capsys, photo, "--start", "10,10", "--goal", "61,11", "--pixels", "--json"
    )
    pixels = json.loads(pixels_out)
    assert pixels["path"] == json.loads(cells)["path"]


def test_slip_is_seeded(capsys: pytest.CaptureFixture[str], photo: Path) -> None:
    runs = [
        json.loads(_navigate(capsys, photo, "--slip", "0.4", "--seed", "3", "--json")[1])
        for _ in range(2)
    ]
    assert runs[0]["path"] == runs[1]["path"] and runs[0]["slips"] > 0
    other = json.loads(_navigate(capsys, photo, "--slip", "0.4", "--seed", "4", "--json")[1])
    assert other["path"] != runs[0]["path"]


def test_navigate_writes_figure_and_gif(
    capsys: pytest.CaptureFixture[str], photo: Path, tmp_path: Path
) -> None:
    fig, gif = tmp_path / "fig7.png", tmp_path / "run.gif"
    code, out, _ = _navigate(capsys, photo, "--out", str(fig), "--animate", str(gif))
    assert code == 0 and "solved" in out and f"wrote {fig}" in out
    assert fig.read_bytes()[:4] == b"\x89PNG"
    assert gif.read_bytes()[:6] == b"GIF89a"


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (("--start", "0,0"), "blocked"),
        (("--threshold", "300"), "threshold"),
        (("--fov", "4"), "fov"),
        (("--fov-mm", "1"), "3"),
        (("--goal", "500,500", "--pixels"), "outside"),
        (("--animate", "run.avi"), "gif"),
        (("--slip", "2"), "slip"),
    ],
)
def test_navigate_bad_input_exits_2(
    capsys: pytest.CaptureFixture[str], photo: Path, extra: tuple[str, ...], message: str
) -> None:
    code, out, err = _navigate(capsys, photo, *extra)
    assert code == 2 and out == ""
    assert err.startswith("imipath: error:") and message in err and len(err.splitlines()) == 1


def test_navigate_missing_image_exits_2(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, _, err = _navigate(capsys, tmp_path / "none.png")
    assert code == 2 and "none.png" in err


def test_plan_animate(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    grid = write_ascii(tmp_path / "m.txt", parse_ascii("........\n..####..\n........\n"))
    gif = tmp_path / "run.gif"
    query = ["plan", "--map", str(grid), "--start", "0,0", "--goal", "2,7"]
    argv = [*query, "--planner", "astar_local", "--fov", "3", "--json"]
    assert main(argv) == 0
    plain = json.loads(capsys.readouterr().out)
    assert main([*argv, "--animate", str(gif)]) == 0
    animated = json.loads(capsys.readouterr().out)
    assert animated["path"] == plain["path"] and animated["status"] == plain["status"]
    assert gif.read_bytes()[:6] == b"GIF89a"
    code = main([*query, "--animate", str(tmp_path / "g.gif")])  # astar_global: not online
    _, err = capsys.readouterr()
    assert code == 2 and "online planner" in err
