"""Paired ratios of ImiPath colonies over their classical colonies from an ``imipath bench`` run.

For each ``IMIPATH/BASELINE`` pair: success rates, and over the instances both solved the APL
ratio (sum of lengths, :func:`imipath.evaluation.tables.paired_apl_ratio`), the median of the
per-instance length ratios and the time ratio (sum of episode times).

    python benchmarks/aco_pairs.py RUN_DIR imipath_pfaco/pfaco imipath_pfaco_light/pfaco_light
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from imipath.evaluation.metrics import InstanceRecord
from imipath.evaluation.tables import paired_apl_ratio


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="folder written by imipath bench")
    parser.add_argument("pairs", nargs="+", help="IMIPATH/BASELINE planner names")
    args = parser.parse_args()
    with (args.run / "instances.csv").open(newline="") as f:
        records = [InstanceRecord.from_row(row) for row in csv.DictReader(f)]
    rows = {(r.planner, r.instance): r for r in records}
    print("| pair | n paired | SR base / imipath | APL ratio | median ratio | time ratio |")
    print("|---|---|---|---|---|---|")
    for pair in args.pairs:
        imi, base = pair.split("/")
        ratio, n = paired_apl_ratio(records, imi, base)
        both = [i for (p, i), r in rows.items() if p == imi and r.solved and rows[(base, i)].solved]
        per = [rows[(imi, i)].length / rows[(base, i)].length for i in both]
        t_imi = sum(rows[(imi, i)].time_s for i in both)
        t_base = sum(rows[(base, i)].time_s for i in both)
        sr = [
            100 * np.mean([rows[(p, i)].solved for (q, i) in rows if q == p]) for p in (base, imi)
        ]
        print(
            f"| {imi} / {base} | {n} | {sr[0]:.0f} / {sr[1]:.0f} | {ratio:.3f} | "
            f"{np.median(per):.3f} | {t_imi / t_base:.2f} |"
        )


if __name__ == "__main__":
    main()
