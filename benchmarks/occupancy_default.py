"""Which ImiPath+ rule should be the default? The move field against the occupancy prior and its
twin, on VALIDATION instances only (docs/occupancy.md).

Prints, per validation set (50 generated 30x30 maps and 50 maps of the MP dataset's validation
split, as ``benchmarks/recovery_validation.py``), the ratio of summed path lengths of each
ImiPath+ spec against ``astar_local`` over the same instances.

Usage (from the repository root, one thread)::

    OMP_NUM_THREADS=1 python benchmarks/occupancy_default.py [--n 50] [--data-dir ../shared/data]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from recovery_validation import generated, mpd_validation

from imipath.planners.registry import make_planner

SPECS = (
    "imipath_astar_local_plus",
    "imipath_astar_local_plus@prior=occupancy",
    "imipath_astar_local_plus@prior=occupancy@model=uniform",
)


def main() -> None:
    """Parse the arguments; print one line per validation set."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=50)
    parser.add_argument("--data-dir", type=Path, default=Path("../shared/data"))
    args = parser.parse_args()
    sets = {
        "generated 30x30": list(generated(30, args.n)),
        "MP validation 32x32": list(mpd_validation(args.n, args.data_dir)),
    }
    for name, instances in sets.items():
        lengths = {
            spec: np.array([make_planner(spec).plan(g, s, t).length for g, s, t in instances])
            for spec in ("astar_local", *SPECS)
        }
        base = lengths["astar_local"].sum()
        ratios = ", ".join(f"{spec}: {lengths[spec].sum() / base:.3f}" for spec in SPECS)
        print(f"{name} ({len(instances)}): {ratios}")


if __name__ == "__main__":
    main()
