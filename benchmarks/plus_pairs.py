"""Like-for-like pairs from an ``imipath bench`` folder: each plus planner against its baseline.

Reads ``OUT/instances.csv`` and prints, per pair ``BASELINE:OTHER`` (``--pairs``), over the
instances both solve: the mean and the median of the per-instance length ratios
``other / baseline`` (the measure the ImiPath+ targets are set in), the ratio of the summed
lengths (the ratio of the APLs, what the paper's tables compare), the two-sided Wilcoxon
signed-rank p of the paired lengths with the sign of the mean difference, and the explored and
time ratios (ratios of sums), with both SRs and both recovery rules (a like-for-like pair shares
its rule; ``astar_local:astar_global`` is the optimum's row, a reference).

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
from scipy import stats

from imipath.evaluation.fair import recovery_rule
from imipath.evaluation.runner import read_instances
from imipath.evaluation.stats import paired_differences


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
        "| pair | recovery | paired | SR base / other | APL ratio (mean of ratios) | median "
        "| ratio of APLs | Wilcoxon p | explored ratio | time ratio |"
    )
    print("|---|---|---:|---|---:|---:|---:|---:|---:|---:|")
    for pair in args.pairs.split(","):
        baseline, other = pair.split(":", 1)
        base = {r.instance: r for r in records if r.planner == baseline}
        mine = {r.instance: r for r in records if r.planner == other}
        common = sorted(i for i in base.keys() & mine.keys() if base[i].solved and mine[i].solved)
        if not common:
            print(f"| {other} / {baseline} | | 0 | | | | | | | |")
            continue
        lb = {i: base[i].length for i in common}
        lo = {i: mine[i].length for i in common}
        d = paired_differences(lb, lo)
        p = float(stats.wilcoxon(d, zero_method="wilcox").pvalue) if np.any(d != 0) else 1.0
        ratios = np.array([lo[i] / lb[i] for i in common if lb[i] > 0])
        sign = "-" if ratios.mean() < 1 else ("+" if ratios.mean() > 1 else "=")
        sr_b = 100 * sum(r.solved for r in base.values()) / len(base)
        sr_o = 100 * sum(r.solved for r in mine.values()) / len(mine)
        explored = sum(mine[i].explored for i in common) / sum(base[i].explored for i in common)
        time = sum(mine[i].time_s for i in common) / sum(base[i].time_s for i in common)
        rules = f"{recovery_rule(baseline)} / {recovery_rule(other)}"
        print(
            f"| {other} / {baseline} | {rules} | {len(common)} | {sr_b:.0f}% / {sr_o:.0f}% | "
            f"{ratios.mean():.3f} | {np.median(ratios):.3f} | "
            f"{sum(lo.values()) / sum(lb.values()):.3f} | {p:.2g} ({sign}) | {explored:.2f} | "
            f"{time:.1f} |"
        )


if __name__ == "__main__":
    main()
