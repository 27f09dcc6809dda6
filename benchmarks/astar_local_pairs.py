"""A*_Local against ImiPath_A*_Local, like for like, on one suite (paired over both-solved).

Runs each planner on the first ``--limit`` instances of ``--suite`` in this process (one
thread; every planner warmed up once before timing) together with A*_Global (the optimum), and
prints:

- per planner: SR, mean explored nodes, ms per episode, APL / A*_Global (mean and median of the
  per-instance ratios over the instances it solves);
- per pair ``(baseline, other)``: instances both solve, APL ratio (mean and median of the
  per-instance ratios ``other / baseline``), explored ratio and time ratio (ratio of the sums over
  the paired instances) and the Wilcoxon signed-rank p of the paired lengths.

A planner is a spec, ``NAME`` or ``NAME@key=value@key=value`` (see :mod:`imipath.registry`),
e.g. ``astar_local@escape=unvisited``.

Usage (from the repository root)::

    OMP_NUM_THREADS=1 python benchmarks/astar_local_pairs.py --suite large \\
        --planners astar_local,imipath_astar_local [--limit 100] [--data-dir ../shared/data]

The first planner is the baseline of every pair.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from imipath.evaluation.builders import load_suite
from imipath.planners import make_planner
from imipath.planners.engine.base import Planner
from imipath.planners.engine.result import Status


def run(planner: Planner, instances: list[Any]) -> list[tuple[bool, float, int, float]]:
    """Per instance: solved, length, explored nodes, seconds (after one warm-up episode)."""
    grid = np.zeros((15, 15), dtype=bool)
    planner.plan(grid, (0, 0), (14, 14), rng=np.random.default_rng(0))
    rows = []
    for inst in instances:
        t0 = time.perf_counter()
        res = planner.plan(inst.grid, inst.start, inst.goal, rng=np.random.default_rng(inst.index))
        rows.append(
            (res.status == Status.SOLVED, res.length, res.explored, time.perf_counter() - t0)
        )
    return rows


def main() -> None:
    """Parse the arguments and print the two tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default="large")
    parser.add_argument("--planners", default="astar_local,imipath_astar_local")
    parser.add_argument("--limit", type=int, default=100)
    parser.add_argument("--data-dir", type=Path, default=None)
    args = parser.parse_args()
    suite = load_suite(args.suite, args.data_dir).head(args.limit)
    instances = list(suite.instances)
    specs = args.planners.split(",")
    results = {spec: run(make_planner(spec), instances) for spec in ["astar_global", *specs]}
    optimum = [length for _, length, _, _ in results["astar_global"]]
    print(f"\n{args.suite}, {len(instances)} instances\n")
    print("| planner | SR | explored | ms | APL / A*_Global | median |")
    print("|---|---:|---:|---:|---:|---:|")
    for spec in specs:
        rows = results[spec]
        ratios = [r[1] / o for r, o in zip(rows, optimum, strict=True) if r[0]]
        print(
            f"| {spec} | {100 * sum(r[0] for r in rows) / len(rows):.0f}% | "
            f"{statistics.fmean(r[2] for r in rows):.1f} | "
            f"{1000 * statistics.fmean(r[3] for r in rows):.2f} | "
            f"{statistics.fmean(ratios):.3f} | {statistics.median(ratios):.3f} |"
        )
    print("\n| pair | paired | APL ratio | median | explored ratio | time ratio | Wilcoxon p |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    base = results[specs[0]]
    for spec in specs[1:]:
        pairs = [(b, o) for b, o in zip(base, results[spec], strict=True) if b[0] and o[0]]
        ratios = [o[1] / b[1] for b, o in pairs]
        d = np.array([o[1] - b[1] for b, o in pairs])
        p = float(stats.wilcoxon(d).pvalue) if np.any(np.abs(d) > 1e-9) else 1.0
        print(
            f"| {spec} / {specs[0]} | {len(pairs)} | {statistics.fmean(ratios):.3f} | "
            f"{statistics.median(ratios):.3f} | "
            f"{sum(o[2] for _, o in pairs) / max(sum(b[2] for b, _ in pairs), 1):.2f} | "
            f"{sum(o[3] for _, o in pairs) / sum(b[3] for b, _ in pairs):.2f} | {p:.2g} |"
        )


if __name__ == "__main__":
    main()
