"""Like-for-like pairs from an ``imipath bench`` folder: each plus planner against its baseline.

Reads ``OUT/instances.csv`` and prints, per pair ``BASELINE:OTHER`` (``--pairs``), over the
instances both solve: the mean and the median of the per-instance length ratios ``other / baseline``
(the measure the ImiPath+ targets are set in), the ratio of the summed lengths (the ratio of the
APLs, what the paper's tables compare), the two-sided Wilcoxon signed-rank p of the paired lengths
with the side its ranks lean to (``-``: OTHER shorter), the instances where OTHER is shorter /
longer, and the explored and time ratios (ratios of sums), with both SRs and both recovery rules (a
like-for-like pair shares its rule; ``astar_local:astar_global`` is the optimum's row, a reference).
``--split`` repeats the table for each half of the instances and for each map family;
``--outside MODEL`` adds the instances whose map lies inside none of that shipped model's training
maps, turned or not (:mod:`imipath.evaluation.provenance`; docs/data.md).

Usage (from the repository root)::

    imipath bench --suite large --out runs/plus_large --reference astar_local --planners \\
        astar_local,imipath_astar_local_plus,imipath_astar_local_plus@model=uniform,\\
pfaco,imipath_pfaco_plus,imipath_pfaco_plus@model=uniform
    python benchmarks/plus_pairs.py runs/plus_large --pairs astar_local:imipath_astar_local_plus,\\
astar_local:imipath_astar_local_plus@model=uniform,pfaco:imipath_pfaco_plus,\\
pfaco:imipath_pfaco_plus@model=uniform [--split halves|family|both] [--outside occupancy]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from scipy import stats

from imipath.evaluation.fair import recovery_rule
from imipath.evaluation.metrics import InstanceRecord
from imipath.evaluation.runner import read_instances
from imipath.evaluation.stats import paired_differences

PAIR_HEADER = (
    "| pair | recovery | paired | SR base / other | APL ratio (mean of ratios) | median "
    "| ratio of APLs | Wilcoxon p | shorter / longer | explored ratio | time ratio |",
    "|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|",
)
"""The header of a pair table (:func:`pair_row` writes its rows)."""


def rank_direction(d: np.ndarray) -> str:
    """The direction of the signed ranks of ``d = baseline - other``: ``-`` where the ranks of
    the instances OTHER is shorter on outweigh the others (the side the Wilcoxon test leans
    to), ``+`` the other way, ``=`` on a tie or no difference."""
    nonzero = d[d != 0]
    ranks = stats.rankdata(np.abs(nonzero))
    shorter, longer = ranks[nonzero > 0].sum(), ranks[nonzero < 0].sum()
    return "-" if shorter > longer else ("+" if shorter < longer else "=")


def pair_row(records: list[InstanceRecord], baseline: str, other: str, keep: set[int]) -> str:
    """One table row: ``other`` against ``baseline`` over the instances in ``keep`` both solve."""
    base = {r.instance: r for r in records if r.planner == baseline and r.instance in keep}
    mine = {r.instance: r for r in records if r.planner == other and r.instance in keep}
    common = sorted(i for i in base.keys() & mine.keys() if base[i].solved and mine[i].solved)
    if not common:
        return f"| {other} / {baseline} | | 0 | | | | | | | | |"
    lb = {i: base[i].length for i in common}
    lo = {i: mine[i].length for i in common}
    d = paired_differences(lb, lo)
    p = float(stats.wilcoxon(d, zero_method="wilcox").pvalue) if np.any(d != 0) else 1.0
    ratios = np.array([lo[i] / lb[i] for i in common if lb[i] > 0])
    sign = rank_direction(d)
    shorter, longer = int((d > 0).sum()), int((d < 0).sum())  # d = baseline - other
    sr_b = 100 * sum(r.solved for r in base.values()) / len(base)
    sr_o = 100 * sum(r.solved for r in mine.values()) / len(mine)
    explored = sum(mine[i].explored for i in common) / max(sum(base[i].explored for i in common), 1)
    time = sum(mine[i].time_s for i in common) / sum(base[i].time_s for i in common)
    rules = f"{recovery_rule(baseline)} / {recovery_rule(other)}"
    return (
        f"| {other} / {baseline} | {rules} | {len(common)} | {sr_b:.0f}% / {sr_o:.0f}% | "
        f"{ratios.mean():.3f} | {np.median(ratios):.3f} | "
        f"{sum(lo.values()) / sum(lb.values()):.3f} | {p:.2g} ({sign}) | {shorter} / {longer} | "
        f"{explored:.2f} | {time:.1f} |"
    )


def groups(
    records: list[InstanceRecord], split: str, data_dir: Path | None, outside: str | None = None
) -> dict[str, set[int]]:
    """The instance sets to report: ``all``; ``halves`` adds the first and the last half;
    ``family`` adds one set per map family (read from the suite); ``outside`` a set of the
    instances inside none of that model's training maps."""
    ids = sorted({r.instance for r in records})
    out = {"all": set(ids)}
    if outside:
        from imipath.data.holdout import ContentIndex
        from imipath.data.sources import default_data_dir
        from imipath.evaluation.builders import load_suite
        from imipath.evaluation.provenance import model_maps

        folder = data_dir or default_data_dir()
        index = ContentIndex(model_maps(outside, "train", folder))
        suite = load_suite(records[0].suite, folder)
        inside = {i for i in ids if index.holds(suite.instances[i].grid) is True}
        out[f"outside {outside}'s training maps (inside: {sorted(inside)})"] = set(ids) - inside
    if split in ("halves", "both"):
        half = len(ids) // 2
        out[f"first {half}"] = set(ids[:half])
        out[f"last {len(ids) - half}"] = set(ids[half:])
    if split in ("family", "both"):
        from imipath.evaluation.builders import load_suite

        suite = load_suite(records[0].suite, data_dir)
        for i in ids:
            out.setdefault(f"family {suite.instances[i].family}", set()).add(i)
    return out


def main() -> None:
    """Parse the arguments; print one table row per pair (and group)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="an imipath bench output folder")
    parser.add_argument("--pairs", required=True, help="BASELINE:OTHER,...")
    parser.add_argument(
        "--split", choices=("none", "halves", "family", "both"), default="none",
        help="also report the first and last half of the instances, or each map family",
    )  # fmt: skip
    parser.add_argument("--outside", help="also the instances outside this model's training maps")
    parser.add_argument("--data-dir", type=Path, default=None, help="for --split family")
    args = parser.parse_args()
    records = read_instances(args.out / "instances.csv")
    suite = records[0].suite if records else "?"
    print(f"suite {suite}, {args.out}\n")
    for name, keep in groups(records, args.split, args.data_dir, args.outside).items():
        if args.split != "none" or args.outside:
            print(f"\n{name} ({len(keep)} instances)\n")
        print("\n".join(PAIR_HEADER))
        for pair in args.pairs.split(","):
            baseline, other = pair.split(":", 1)
            print(pair_row(records, baseline, other, keep))


if __name__ == "__main__":
    main()
