"""Does the prior pay inside A*_Local? ImiPath_A*_Local variants against A*_Local, like for like.

Every variant runs the same episode loop, recovery rule and cadence as its baseline (the first
spec); only the search's evaluation ``f'`` (and where asked, the recovery's search) changes. A
spec ``oracle:SPEC`` runs ``SPEC`` with the ORACLE prior of :mod:`oracle_prior` (phi uniform
over the optimal moves on the true map): the bound on what any network gives under that rule.

Instances: validation only, never a benchmark suite: ``--sizes`` generated maps as in
``benchmarks/recovery_validation.py`` (seed tag 7_000_000, the suites' family mix), or with
``--suite S`` a benchmark suite (for the final like-for-like table only, never for choosing).

Columns per spec: SR; APL / A*_Global (mean over solved); paired over the instances both the
baseline and the spec solve: APL ratio (mean and median of per-instance ``spec / baseline``),
the Wilcoxon signed-rank p with the sign of the mean difference, explored ratio and time ratio
(ratios of sums); ms per episode; network calls per executed step (0 with the prior off).

Usage (from the repository root, one thread)::

    OMP_NUM_THREADS=1 nice -n 10 python benchmarks/prior_levers.py --sizes 30 --per-size 50 \\
        --planners astar_local,imipath_astar_local,oracle:imipath_astar_local
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from oracle_prior import oracle_plan
from recovery_validation import Instance, generated
from scipy import stats

from imipath.evaluation.builders import load_suite
from imipath.planners import make_planner
from imipath.planners.engine.result import PlanResult, Status
from imipath.planners.imipath_astar import ImiPathAStarLocal
from imipath.search.astar import astar

ORACLE = "oracle:"


@dataclass(frozen=True)
class Row:
    """One episode: solved, length, explored nodes, seconds, network calls, steps."""

    solved: bool
    length: float
    explored: int
    seconds: float
    calls: int
    steps: int


Episode = Callable[[np.ndarray, tuple[int, int], tuple[int, int]], PlanResult]


def episode_fn(spec: str) -> Episode:
    """``(grid, start, goal) -> PlanResult`` for ``spec`` (``oracle:`` runs the oracle prior)."""
    planner = make_planner(spec.removeprefix(ORACLE))
    if not spec.startswith(ORACLE):
        return lambda grid, start, goal: planner.plan(grid, start, goal)
    if not isinstance(planner, ImiPathAStarLocal):
        raise SystemExit(f"{spec}: the oracle runs ImiPath_A*_Local specs only")
    return lambda grid, start, goal: oracle_plan(planner, grid, start, goal)


def run(specs: list[str], instances: list[Instance]) -> dict[str, list[Row]]:
    """Every instance with every spec, interleaved per instance (so load drift on a shared
    machine hits every spec alike), after one warm-up episode each."""
    episodes = {spec: episode_fn(spec) for spec in specs}
    for play in episodes.values():
        play(np.zeros((15, 15), dtype=bool), (0, 0), (14, 14))
    rows: dict[str, list[Row]] = {spec: [] for spec in specs}
    for grid, start, goal in instances:
        for spec, play in episodes.items():
            t0 = time.perf_counter()
            res = play(grid, start, goal)
            dt = time.perf_counter() - t0
            calls = int(res.info.get("prior", {}).get("network_calls", 0))
            solved = res.status == Status.SOLVED
            rows[spec].append(Row(solved, res.length, res.explored, dt, calls, res.steps))
    return rows


def table(
    specs: list[str], instances: list[Instance], labels: list[str] | None = None
) -> dict[str, list[Row]]:
    """Print the like-for-like table of ``specs`` (the first is the baseline), rows named by
    ``labels`` (default the specs); returns the episodes per spec."""
    optimum = [astar(g, s, t).length for g, s, t in instances]
    results = run(specs, instances)
    base = results[specs[0]]
    print(
        "| planner | SR | APL/opt | paired | APL ratio | median | Wilcoxon p | explored ratio "
        "| time ratio | ms/episode | calls/step |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for spec, label in zip(specs, labels or specs, strict=True):
        rows = results[spec]
        sr = 100 * sum(r.solved for r in rows) / len(rows)
        solved = [(r, o) for r, o in zip(rows, optimum, strict=True) if r.solved]
        apl_opt = statistics.fmean(r.length / o for r, o in solved)
        pairs = [(b, o) for b, o in zip(base, rows, strict=True) if b.solved and o.solved]
        ratios = [o.length / b.length for b, o in pairs]
        d = np.array([o.length - b.length for b, o in pairs])
        p = float(stats.wilcoxon(d).pvalue) if np.any(np.abs(d) > 1e-9) else 1.0
        sign = "-" if d.mean() < 0 else "+"
        explored = sum(o.explored for _, o in pairs) / max(sum(b.explored for b, _ in pairs), 1)
        t = sum(o.seconds for _, o in pairs) / sum(b.seconds for b, _ in pairs)
        per_step = sum(r.calls for r in rows) / max(sum(r.steps for r in rows), 1)
        print(
            f"| {label} | {sr:.0f}% | {apl_opt:.3f} | {len(pairs)} | "
            f"{statistics.fmean(ratios):.3f} | "
            f"{statistics.median(ratios):.3f} | {p:.2g} ({sign}) | {explored:.2f} | {t:.2f} | "
            f"{1000 * statistics.fmean(r.seconds for r in rows):.1f} | {per_step:.2f} |",
            flush=True,
        )
    return results


def main() -> None:
    """Parse the arguments and print one table per instance set."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[30])
    parser.add_argument("--per-size", type=int, default=50)
    parser.add_argument("--suite", default=None, help="a benchmark suite (final table only)")
    parser.add_argument("--limit", type=int, default=100)
    parser.add_argument("--data-dir", type=Path, default=None)
    parser.add_argument(
        "--planners",
        default="astar_local,imipath_astar_local,oracle:imipath_astar_local",
        help="comma-separated specs; the first is the baseline; oracle:SPEC for the bound",
    )
    args = parser.parse_args()
    specs = args.planners.split(",")
    if args.suite:
        suite = load_suite(args.suite, args.data_dir).head(args.limit)
        sets = [(args.suite, [(x.grid, x.start, x.goal) for x in suite.instances])]
    else:
        sets = [(f"validation {s}x{s}", list(generated(s, args.per_size))) for s in args.sizes]
    for label, instances in sets:
        print(f"\n{label} ({len(instances)} instances)\n")
        table(specs, instances)


if __name__ == "__main__":
    main()
