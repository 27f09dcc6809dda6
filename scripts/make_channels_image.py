"""Draw the example camera image ``examples/images/channels.png`` and its ``channels.json``.

A top view of a 76 mm x 76 mm channel workspace (the size of the paper's microrobot arena) at
5 px/mm: bright vessel-like branching channels on a dark floor, lit unevenly and with sensor
noise, so that the threshold has work to do. The start is the trunk's root and the goal the
branch tip farthest from it along the channels, both in cells of ``cell_mm``.

Run from the repository root: ``python scripts/make_channels_image.py`` (seeded: the same
image every time).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw
from scipy import ndimage

from imipath.files import atomic_write
from imipath.grid.image import image_to_grid
from imipath.planners import make_planner

WIDTH_MM = 76.0
PX_PER_MM = 5
CELL_MM = 1.0
FOV_MM = 11.0
SEED = 3
OUT = Path(__file__).resolve().parents[1] / "examples" / "images"


def _branch(
    draw: ImageDraw.ImageDraw,
    rng: np.random.Generator,
    x: float,
    y: float,
    angle: float,
    length: float,
    width: float,
    depth: int,
    tips: list[tuple[float, float]],
) -> None:
    """Draw one wiggly channel segment from ``(x, y)`` px, then its two children."""
    points = [(x, y)]
    r = width / 2
    draw.ellipse((x - r, y - r, x + r, y + r), fill=255)
    steps = max(int(length / 12), 2)
    for _ in range(steps):
        angle += float(rng.normal(0.0, 0.12))
        x += length / steps * math.cos(angle)
        y -= length / steps * math.sin(angle)
        points.append((x, y))
    draw.line(points, fill=255, width=int(width), joint="curve")
    draw.ellipse((x - r, y - r, x + r, y + r), fill=255)
    if depth == 0:
        tips.append((x, y))
        return
    spread = float(rng.uniform(0.45, 0.8))
    for side in (-1, 1):
        child = angle + side * spread + float(rng.normal(0.0, 0.1))
        _branch(
            draw,
            rng,
            x,
            y,
            child,
            length * float(rng.uniform(0.6, 0.8)),
            max(width * 0.8, 2.6 * PX_PER_MM),
            depth - 1,
            tips,
        )


def make_image(rng: np.random.Generator) -> tuple[np.ndarray, tuple[float, float], list]:
    """The grey image ``(380, 380)`` uint8, the trunk root and the branch tips (px, x/y)."""
    side = int(WIDTH_MM * PX_PER_MM)
    mask = Image.new("L", (side, side), 0)
    draw = ImageDraw.Draw(mask)
    root = (0.45 * side, side - 3.0 * PX_PER_MM)
    tips: list[tuple[float, float]] = []
    _branch(draw, rng, *root, math.radians(80), 22 * PX_PER_MM, 4.4 * PX_PER_MM, 4, tips)
    # a cross channel between the two tips closest to each other across the trunk: a loop
    left = [t for t in tips if t[0] < root[0]]
    right = [t for t in tips if t[0] >= root[0]]
    if left and right:
        a, b = min(((p, q) for p in left for q in right), key=lambda pq: math.dist(*pq))
        draw.line([a, b], fill=255, width=int(2.8 * PX_PER_MM))
    channels = ndimage.gaussian_filter(np.asarray(mask, dtype=np.float64) / 255.0, 2.0)
    yy, xx = np.mgrid[0:side, 0:side] / side
    light = 0.85 + 0.15 * np.cos(2.2 * (xx - 0.3)) * np.cos(1.8 * (yy - 0.6))  # uneven lighting
    grey = (45.0 + 170.0 * channels) * light + rng.normal(0.0, 9.0, (side, side))
    return np.clip(np.rint(grey), 0, 255).astype(np.uint8), root, tips


def main() -> None:
    """Write the image and its JSON; print the grid size and the query."""
    rng = np.random.default_rng(SEED)
    grey, root, tips = make_image(rng)
    grid = image_to_grid(grey, width_mm=WIDTH_MM, cell_mm=CELL_MM).grid
    cell_px = CELL_MM * PX_PER_MM
    start = (int(root[1] // cell_px), int(root[0] // cell_px))
    labels, _ = ndimage.label(~grid)
    if grid[start]:
        raise SystemExit(f"the start {start} is blocked on the grid; change SEED")
    h, w = grid.shape
    cells = [(int(y // cell_px), int(x // cell_px)) for x, y in tips]
    cells = [c for c in cells if 0 <= c[0] < h and 0 <= c[1] < w]  # tips inside the image
    reachable = [c for c in cells if labels[c] == labels[start] and labels[c] > 0]
    planner = make_planner("astar_global")
    goal = max(reachable, key=lambda c: planner.plan(grid, start, c).length)  # longest way
    OUT.mkdir(parents=True, exist_ok=True)
    with atomic_write(OUT / "channels.png", "wb") as fh:
        Image.fromarray(grey).save(fh, format="png", optimize=True)
    meta = {
        "width_mm": WIDTH_MM,
        "cell_mm": CELL_MM,
        "fov_mm": FOV_MM,
        "start": list(start),
        "goal": list(goal),
    }
    with atomic_write(OUT / "channels.json", "w") as fh:
        fh.write(json.dumps(meta, indent=2) + "\n")
    print(f"grid {grid.shape}, free {1 - grid.mean():.2f}, start {start}, goal {goal}")


if __name__ == "__main__":
    main()
