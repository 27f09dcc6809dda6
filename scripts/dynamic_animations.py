"""Write the animations of docs/dynamic.md: one GIF per scenario (ImiPath) and A*_Local's
collision in the crossing, and a strip of frames of each (``NAME_frames.png``).

Usage::

    python scripts/dynamic_animations.py      # into docs/images/dynamic/
"""

from __future__ import annotations

from pathlib import Path

from PIL import Image

from imipath.evaluation.dynamic import SCENARIOS
from imipath.grid.scene import read_scene
from imipath.planners import make_planner
from imipath.viz.dynamic import animate_scene

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "images" / "dynamic"
RUNS = [(stem, "dynamic_imipath_astar_local", stem) for _, stem in SCENARIOS]
RUNS.append(("crossing", "dynamic_astar_local", "crossing_astar_local"))


def strip(gif: Path, frames: int = 4) -> Path:
    """``frames`` evenly spaced frames of ``gif`` (the last included), side by side, as PNG."""
    im = Image.open(gif)
    n = im.n_frames
    picks = sorted({round(i * (n - 1) / (frames - 1)) for i in range(frames)})
    tiles = []
    for k in picks:
        im.seek(k)
        tiles.append(im.convert("RGB"))
    sheet = Image.new("RGB", (sum(t.width for t in tiles), max(t.height for t in tiles)), "white")
    x = 0
    for tile in tiles:
        sheet.paste(tile, (x, 0))
        x += tile.width
    out = gif.with_name(f"{gif.stem}_frames.png")
    sheet.save(out)
    return out


def main() -> None:
    for stem, planner, name in RUNS:
        gif = OUT / f"{name}.gif"
        scene = read_scene(ROOT / "examples" / "scenes" / f"{stem}.json")
        res = animate_scene(make_planner(planner), scene, gif)
        print(f"{gif.name}: {res.status.value}, {res.steps} steps, {strip(gif).name}")


if __name__ == "__main__":
    main()
