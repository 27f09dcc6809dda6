"""Render a contact sheet of every map family at a few sizes.

Usage: python scripts/families_sheet.py OUT.png [--sizes 30 64] [--seed 0] [--per-family 2]
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from imipath.grid.generators import FAMILIES, generate_map  # noqa: E402


def render_sheet(out: Path, sizes: list[int], seed: int, per_family: int) -> None:
    """Draw ``per_family`` maps per family and size (rows: families) and save to ``out``."""
    n_cols = len(sizes) * per_family
    fig, axes = plt.subplots(
        len(FAMILIES), n_cols, figsize=(1.6 * n_cols, 1.6 * len(FAMILIES)), squeeze=False
    )
    for i, family in enumerate(FAMILIES):
        for j, size in enumerate(sizes):
            seeds = np.random.SeedSequence(seed).spawn(per_family)
            for k, ss in enumerate(seeds):
                grid = generate_map(family, size, rng=np.random.default_rng(ss))
                ax = axes[i, j * per_family + k]
                ax.imshow(~grid, cmap="gray", vmin=0, vmax=1, interpolation="nearest")
                ax.set_xticks([])
                ax.set_yticks([])
                ax.set_title(f"{size}x{size} {grid.mean():.0%}", fontsize=6)
        axes[i, 0].set_ylabel(family, fontsize=7)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=out.suffix, dir=out.parent)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110)
        os.replace(tmp, out)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.unlink(tmp)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="PNG file to write")
    parser.add_argument("--sizes", type=int, nargs="+", default=[30, 64])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--per-family", type=int, default=2)
    args = parser.parse_args()
    render_sheet(args.out, args.sizes, args.seed, args.per_family)


if __name__ == "__main__":
    main()
