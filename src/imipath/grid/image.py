"""A top-down camera image -> an occupancy grid (spec §12): threshold, then cells of C mm.

The image covers ``width_mm`` millimetres across its width, so one millimetre is
``px_per_mm = width_px / width_mm`` pixels and a cell of ``cell_mm`` is ``cell_px = cell_mm *
px_per_mm`` pixels (square pixels). Steps:

1. Grey levels (``0..255``; colour by ITU-R 601 luminance, as :func:`~imipath.grid.formats.
   read_png`). A pixel is free when its grey level is ``>= threshold`` (bright channels on a dark
   background; ``invert=True`` for dark channels on a bright one). The threshold is given, or
   Otsu's (the level that maximises the between-class variance of the histogram).
2. Cells: cell ``(i, j)`` covers pixel rows ``[round(i cell_px), round((i + 1) cell_px))`` and
   the same columns; it is free when at least ``free_fraction`` of its pixels are free. The grid
   has ``floor(height_px / cell_px)`` rows and ``floor(width_px / cell_px)`` columns (a partial
   strip at the bottom or right is dropped).

The field of view of ``fov_mm`` becomes :func:`fov_cells`: ``round(fov_mm / cell_mm)``, made odd
by adding one when even (the window needs a centre cell).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from imipath.errors import ConfigError, QueryError
from imipath.grid.core import Cell

PathLike = str | os.PathLike[str]


@dataclass(frozen=True, kw_only=True)
class ImageGrid:
    """An occupancy grid made from an image.

    Attributes:
        grid: ``(H, W)`` bool, True = blocked.
        free_pixels: ``(height_px, width_px)`` bool, True = free pixel (after the threshold).
        threshold: the grey level from which a pixel is free (before ``invert``).
        otsu: whether the threshold came from Otsu's method.
        cell_px: cell side in pixels (may be fractional).
        cell_mm: cell side in millimetres.
    """

    grid: np.ndarray
    free_pixels: np.ndarray
    threshold: int
    otsu: bool
    cell_px: float
    cell_mm: float

    def cell_of_pixel(self, pixel: Cell) -> Cell:
        """The cell holding image pixel ``(row, col)``.

        Raises:
            QueryError: a pixel outside the image, or in the dropped partial strip.
        """
        h_px, w_px = self.free_pixels.shape
        r, c = int(pixel[0]), int(pixel[1])
        if not (0 <= r < h_px and 0 <= c < w_px):
            raise QueryError(f"pixel {pixel} is outside the {h_px}x{w_px} image")
        cell = int(r // self.cell_px), int(c // self.cell_px)
        h, w = self.grid.shape
        if not (cell[0] < h and cell[1] < w):
            raise QueryError(f"pixel {pixel} lies in the partial strip beyond the {h}x{w} grid")
        return cell

    def pixel_of_cell(self, cell: Cell) -> tuple[float, float]:
        """The image pixel ``(row, col)`` at the centre of ``cell`` (fractional)."""
        return (cell[0] + 0.5) * self.cell_px, (cell[1] + 0.5) * self.cell_px


def read_grey(path: PathLike) -> np.ndarray:
    """Grey levels of an image file, ``(height_px, width_px)`` float64 in ``0..255``.

    Raises:
        MapFormatError: a missing or unreadable image.
    """
    from imipath.grid.formats import _existing, _grey_levels

    level, scale = _grey_levels(_existing(path))
    return level.astype(np.float64) / scale


def otsu_threshold(grey: np.ndarray) -> int:
    """Otsu's threshold of grey levels ``0..255``: pixels ``>= t`` form the upper class.

    Args:
        grey: grey levels, any shape, values in ``[0, 255]``.

    Returns:
        ``t`` in ``1..255`` maximising the between-class variance (the smallest such ``t``).

    Raises:
        ConfigError: an empty image, or one with a single grey level (nothing to separate).
    """
    levels = np.clip(np.rint(np.asarray(grey, dtype=np.float64)), 0, 255).astype(np.int64)
    hist = np.bincount(levels.ravel(), minlength=256).astype(np.float64)
    total = hist.sum()
    if total == 0 or np.count_nonzero(hist) < 2:
        raise ConfigError("the image has a single grey level; give --threshold explicitly")
    p = hist / total
    omega = np.cumsum(p)[:-1]  # weight of the lower class {0..t-1} for t = 1..255
    mu = np.cumsum(p * np.arange(256))[:-1]
    mu_t = float((p * np.arange(256)).sum())
    with np.errstate(divide="ignore", invalid="ignore"):
        between = (mu_t * omega - mu) ** 2 / (omega * (1.0 - omega))
    between[~np.isfinite(between)] = -1.0
    return int(np.argmax(between)) + 1


def fov_cells(fov_mm: float, cell_mm: float) -> int:
    """Window size in cells for a field of view of ``fov_mm``: odd, >= 3.

    Raises:
        ConfigError: non-positive sizes, or a view narrower than 3 cells.
    """
    _positive("fov_mm", fov_mm)
    _positive("cell_mm", cell_mm)
    n = int(round(fov_mm / cell_mm))
    n += 1 - n % 2
    if n < 3:
        raise ConfigError(
            f"a {fov_mm} mm view is {fov_mm / cell_mm:.2f} cells of {cell_mm} mm; it needs >= 3"
        )
    return n


def image_to_grid(
    grey: np.ndarray,
    *,
    width_mm: float,
    cell_mm: float,
    threshold: int | None = None,
    invert: bool = False,
    free_fraction: float = 0.5,
) -> ImageGrid:
    """Threshold an image and cut it into cells (see the module docstring).

    Args:
        grey: ``(height_px, width_px)`` grey levels in ``0..255`` (:func:`read_grey`).
        width_mm: physical width the image covers, millimetres.
        cell_mm: cell side, millimetres.
        threshold: grey level from which a pixel is free, ``1..255``; ``None`` = Otsu's.
        invert: free pixels are the dark ones (``< threshold``) instead.
        free_fraction: smallest share of free pixels in a free cell, in ``(0, 1]``.

    Returns:
        The :class:`ImageGrid`.

    Raises:
        ConfigError: bad sizes, threshold or fraction, or cells larger than the image.
    """
    grey = np.asarray(grey, dtype=np.float64)
    if grey.ndim != 2 or grey.size == 0:
        raise ConfigError(f"the image must be 2-D grey levels, got shape {grey.shape}")
    _positive("width_mm", width_mm)
    _positive("cell_mm", cell_mm)
    if not (isinstance(free_fraction, int | float) and 0 < free_fraction <= 1):
        raise ConfigError(f"free_fraction must lie in (0, 1], got {free_fraction!r}")
    otsu = threshold is None
    if threshold is None:
        threshold = otsu_threshold(grey)
    elif isinstance(threshold, bool) or not isinstance(threshold, int) or not 1 <= threshold <= 255:
        raise ConfigError(f"threshold must be an integer in 1..255, got {threshold!r}")
    free_px = (grey >= threshold) != bool(invert)
    h_px, w_px = grey.shape
    cell_px = float(cell_mm) * w_px / float(width_mm)
    h, w = int(math.floor(h_px / cell_px + 1e-9)), int(math.floor(w_px / cell_px + 1e-9))
    if h < 1 or w < 1 or cell_px < 1:
        raise ConfigError(
            f"cells of {cell_mm} mm are {cell_px:.2f} px: they must span at least one pixel "
            f"and fit the {h_px}x{w_px} px image"
        )
    rows = np.rint(np.arange(h + 1) * cell_px).astype(np.int64)
    cols = np.rint(np.arange(w + 1) * cell_px).astype(np.int64)
    inside = free_px[: rows[-1], : cols[-1]].astype(np.int64)
    counts = np.add.reduceat(np.add.reduceat(inside, rows[:-1], axis=0), cols[:-1], axis=1)
    areas = np.diff(rows)[:, None] * np.diff(cols)[None, :]
    grid = counts < free_fraction * areas
    return ImageGrid(
        grid=np.ascontiguousarray(grid),
        free_pixels=free_px,
        threshold=int(threshold),
        otsu=otsu,
        cell_px=cell_px,
        cell_mm=float(cell_mm),
    )


def _positive(name: str, value: object) -> None:
    if (
        isinstance(value, bool)
        or not isinstance(value, int | float)
        or not (math.isfinite(value) and value > 0)
    ):
        raise ConfigError(f"{name} must be a positive number (millimetres), got {value!r}")


__all__ = ["ImageGrid", "fov_cells", "image_to_grid", "otsu_threshold", "read_grey"]
