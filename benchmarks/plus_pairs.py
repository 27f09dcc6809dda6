"""Like-for-like pairs from an ``imipath bench`` folder: each plus planner against its baseline.

Reads ``OUT/instances.csv`` and prints, per pair ``BASELINE:OTHER`` (``--pairs``), over the
instances both solve: the mean and the median of the per-instance length ratios
``other / baseline`` (the measure the ImiPath+ targets are set in), the ratio of the summed
lengths (the ratio of the APLs, what the paper's tables compare), the two-sided Wilcoxon
signed-rank p of the paired lengths with the sign of the mean difference, and the explored and
time ratios (ratios of sums), with both SRs (:func:`imipath.evaluation.fair.fair_row`).

Usage (from the repository root)::

    imipath bench --suite large --out runs/plus_large --reference astar_local --planners \\
        astar_local,imipath_astar_local_plus,imipath_astar_local_plus@model=uniform,\\
pfaco,imipath_pfaco_plus,imipath_pfaco_plus@model=uniform
    python benchmarks/plus_pairs.py runs/plus_large --pairs astar_local:imipath_astar_local_plus,\\
astar_local:imipath_astar_local_plus@model=uniform,pfaco:imipath_pfaco_plus,\\
pfaco:imipath_pfaco_plus@model=uniform
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from imipath.evaluation.fair import fair_row
from imipath.evaluation.runner import read_instances


def main() -> None:
    """Parse the arguments; print one table row per pair."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="an imipath bench output folder")
    parser.add_argument("--pairs", required=True, help="BASELINE:OTHER,...")
    args = parser.parse_args()
    records = read_instances(args.out / "instances.csv")
    suite = records[0].suite if records else "?"
    print(f"suite {suite}, {args.out}\n")
    print(
        "| pair | paired | SR base / other | APL ratio (mean of ratios) | median | ratio of APLs "
        "| Wilcoxon p | explored ratio | time ratio |"
    )
    print("|---|---:|---|---:|---:|---:|---:|---:|---:|")
    for pair in args.pairs.split(","):
        baseline, other = pair.split(":", 1)
        row = fair_row(suite, baseline, other, records)
        if row is None:
            print(f"| {other} / {baseline} | not run | | | | | | | |")
            continue
        base = {r.instance: r for r in records if r.planner == baseline and r.solved}
        mine = {r.instance: r for r in records if r.planner == other and r.solved}
        common = sorted(base.keys() & mine.keys())
        ratios = np.array([mine[i].length / base[i].length for i in common if base[i].length])
        sign = "-" if ratios.mean() < 1 else ("+" if ratios.mean() > 1 else "=")
        print(
            f"| {other} / {baseline} | {row.n_paired} | {row.sr_baseline:.0f}% / "
            f"{row.sr_imipath:.0f}% | {ratios.mean():.3f} | {row.apl_median_ratio:.3f} | "
            f"{row.apl_ratio:.3f} | {row.wilcoxon_p:.2g} ({sign}) | {row.explored_ratio:.2f} | "
            f"{row.time_ratio:.1f} |"
        )


if __name__ == "__main__":
    main()
