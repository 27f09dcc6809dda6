"""Camera image -> occupancy grid: threshold (Otsu or given) and cell size in millimetres."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from imipath.errors import ConfigError, QueryError
from imipath.grid.image import fov_cells, image_to_grid, otsu_threshold, read_grey


def _synthetic() -> np.ndarray:
    """A 60x90 px image of a 30 mm x 20 mm scene at 3 px/mm: dark walls (grey 40) around a
    bright channel (grey 200), with noise; the channel fills cells of rows 1..4, cols 2..25 of
    the 1 mm grid, plus one cell 1/3 bright (blocked at free_fraction 0.5)."""
    rng = np.random.default_rng(0)
    img = np.full((60, 90), 40.0)
    img[3:15, 6:78] = 200.0  # rows 1..4 (px 3..14), cols 2..25 (px 6..77)
    img[30:33, 30] = 200.0  # a third of cell (10, 10): 3 of its 9 px... one column of three
    img[30:33, 31] = 200.0  # ... two columns: 6 of 9 px, free at 0.5
    img[45:48, 45] = 200.0  # cell (15, 15): 3 of 9 px, blocked at 0.5
    return img + rng.normal(0.0, 8.0, img.shape)


def test_otsu_separates_the_two_levels() -> None:
    t = otsu_threshold(_synthetic())
    assert 55 < t < 185  # between the levels 40 and 200 (noise sd 8)
    assert otsu_threshold(np.array([[10, 10, 250, 250]])) in range(11, 251)


def test_cells_of_one_millimetre() -> None:
    out = image_to_grid(_synthetic(), width_mm=30, cell_mm=1)
    assert out.otsu and out.cell_px == pytest.approx(3.0)
    assert out.grid.shape == (20, 30)
    expected = np.ones((20, 30), dtype=bool)
    expected[1:5, 2:26] = False
    expected[10, 10] = False
    np.testing.assert_array_equal(out.grid, expected)
    strict = image_to_grid(_synthetic(), width_mm=30, cell_mm=1, free_fraction=0.9)
    assert strict.grid[10, 10] and not strict.grid[2, 5]
    inverted = image_to_grid(_synthetic(), width_mm=30, cell_mm=1, threshold=120, invert=True)
    assert inverted.threshold == 120 and not inverted.otsu
    assert inverted.grid[2, 5] and not inverted.grid[12, 20]


def test_cell_size_and_pixels() -> None:
    coarse = image_to_grid(_synthetic(), width_mm=30, cell_mm=2)  # 6 px cells: 10 x 15
    assert coarse.grid.shape == (10, 15)
    assert coarse.cell_of_pixel((4, 7)) == (0, 1)
    assert coarse.pixel_of_cell((0, 1)) == (3.0, 9.0)
    odd = image_to_grid(_synthetic(), width_mm=30, cell_mm=1.4)  # 4.2 px: 14 x 21, strips dropped
    assert odd.grid.shape == (14, 21)
    with pytest.raises(QueryError, match="partial strip"):
        odd.cell_of_pixel((59, 0))
    with pytest.raises(QueryError, match="outside"):
        odd.cell_of_pixel((60, 0))


def test_fov_cells() -> None:
    assert fov_cells(11, 1) == 11
    assert fov_cells(11, 1.1) == 11
    assert fov_cells(12, 1) == 13
    with pytest.raises(ConfigError, match="3"):
        fov_cells(1, 1)


def test_bad_inputs() -> None:
    img = _synthetic()
    with pytest.raises(ConfigError, match="width_mm"):
        image_to_grid(img, width_mm=0, cell_mm=1)
    with pytest.raises(ConfigError, match="threshold"):
        image_to_grid(img, width_mm=30, cell_mm=1, threshold=300)
    with pytest.raises(ConfigError, match="pixel"):
        image_to_grid(img, width_mm=30, cell_mm=0.1)
    with pytest.raises(ConfigError, match="single grey"):
        otsu_threshold(np.full((4, 4), 7))


def test_read_grey_matches_the_png(tmp_path: Path) -> None:
    from PIL import Image

    img = np.clip(_synthetic(), 0, 255).astype(np.uint8)
    Image.fromarray(img).save(tmp_path / "a.png")
    np.testing.assert_array_equal(read_grey(tmp_path / "a.png"), img.astype(np.float64))
    rgb = np.stack([img] * 3, axis=-1)
    Image.fromarray(rgb).save(tmp_path / "b.png")
    np.testing.assert_allclose(read_grey(tmp_path / "b.png"), img, atol=1e-9)


def test_shipped_example_image() -> None:
    import importlib.util
    import json

    from scipy import ndimage

    root = Path(__file__).resolve().parents[1]
    meta = json.loads((root / "examples/images/channels.json").read_text())
    grey = read_grey(root / "examples/images/channels.png")
    grid = image_to_grid(grey, width_mm=meta["width_mm"], cell_mm=meta["cell_mm"]).grid
    start, goal = tuple(meta["start"]), tuple(meta["goal"])
    labels, _ = ndimage.label(~grid)
    assert not grid[start] and not grid[goal] and labels[start] == labels[goal]
    assert fov_cells(meta["fov_mm"], meta["cell_mm"]) == 11
    spec = importlib.util.spec_from_file_location("mk", root / "scripts/make_channels_image.py")
    assert spec is not None and spec.loader is not None
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    drawn, _, _ = script.make_image(np.random.default_rng(script.SEED))
    np.testing.assert_array_equal(drawn, grey)  # the script draws the shipped image
