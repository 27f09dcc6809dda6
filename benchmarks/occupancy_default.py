"""Which ImiPath+ rule should be the default? The move field against the occupancy prior and its
twin, on VALIDATION instances only (docs/occupancy.md).

Prints a table: per ImiPath+ spec and validation set (50 generated 30x30 maps and 50 maps of
the MP dataset's validation split, as ``benchmarks/recovery_validation.py``), the ratio of summed
path lengths against ``astar_local`` over the same instances.

Usage (from the repository root, one thread)::

    OMP_NUM_THREADS=1 python benchmarks/occupancy_default.py [--n 50] [--first 0]
        [--specs SPEC,...] [--data-dir ../shared/data]

``--held-out`` takes validation maps held out by content instead (generated maps whose content
is a ``val`` map, MP validation maps equal to no train map up to rotation and reflection:
``recovery_validation.generated_val`` and ``mpd_validation(held_out=True)``): the first stream
holds windows of training maps, and a third of the MP validation split equals train maps.
``--first K`` starts both sets at their instance ``K`` (generated instances 50..149 calibrated
the occupancy network; 150.. are a fresh part of the validation stream).
"""

from __future__ import annotations

import argparse

import numpy as np
from recovery_validation import add_set_arguments, validation_sets

from imipath.planners.engine.registry import make_planner

SPECS = (
    "imipath_astar_local_plus@prior=moves",
    "imipath_astar_local_plus@prior=occupancy",
    "imipath_astar_local_plus@prior=occupancy@model=uniform",
)


def main() -> None:
    """Parse the arguments; print one line per validation set."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_set_arguments(parser)
    parser.add_argument("--specs", default=",".join(SPECS), help="the ImiPath+ specs to compare")
    args = parser.parse_args()
    sets = validation_sets(args)
    specs = args.specs.split(",")
    ratios: dict[str, list[str]] = {spec: [] for spec in specs}
    for instances in sets.values():
        lengths = {
            spec: np.array([make_planner(spec).plan(g, s, t).length for g, s, t in instances])
            for spec in ("astar_local", *specs)
        }
        base = lengths["astar_local"].sum()
        for spec in specs:
            ratios[spec].append(f"{lengths[spec].sum() / base:.3f}")
    heads = [f"{name} ({len(instances)})" for name, instances in sets.items()]
    print(f"| spec | {' | '.join(heads)} |")
    print("|---|" + "---:|" * len(heads))
    for spec in specs:
        print(f"| `{spec}` | {' | '.join(ratios[spec])} |")


if __name__ == "__main__":
    main()
