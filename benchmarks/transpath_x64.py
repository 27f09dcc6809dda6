"""The TransPath baselines at TransPath's own scale (64x64) against A*_Global.

Two steps, each one command:

- ``select``: sweep ``w`` on VALIDATION queries (the ``val`` split of the TransPath dataset, maps
  drawn from validation seeds and the public datasets' validation split) and pick, per planner,
  the ``w`` of the fewest explored nodes among those that meet the goals (FS+PPM: optimal on
  >= 90% of queries and mean cost <= 1.01x; WA*+CF: mean cost <= 1.03x), or the ``w`` of the
  lowest mean cost when none does. Writes ``OUT/select.json`` and ``OUT/select.md``.
- ``test``: run A*_Global, the learned planners and the same search rules with the exact maps
  (``model=oracle``, the ceiling of each rule) on a TEST suite (``x64``), one CPU thread, and
  write ``OUT/test.md`` / ``OUT/test.json``.

Per planner, over the queries (A*_Global solves all of them; every ratio is paired per query):
cost ratio to the optimum (mean, max), optimal-found rate (cost within 1e-9 relative of A*'s),
explored-nodes ratio (mean of per-query ``explored / A* explored``, and the ratio of the
totals), time per query in ms with the network inference (mean, median) and the inference alone,
each query's time the fastest of ``--repeat`` runs (5; the searches are deterministic).

Usage::

    python benchmarks/transpath_x64.py select --dataset runs/transpath/data --out runs/tp_select
    python benchmarks/transpath_x64.py test --suite x64 --w-cf 1.0 --w-ppm 1.1 --out runs/tp_test
"""

from __future__ import annotations

import argparse
import json
import statistics
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from imipath.grid.core import Cell
from imipath.planners import make_planner
from imipath.planners.engine.base import warm_up

Query = tuple[np.ndarray, Cell, Cell]

W_GRID: dict[str, tuple[float, ...]] = {
    "wastar_cf": (1.0, 1.1, 1.25, 1.5, 2.0, 3.0),
    "fs_ppm": (1.0, 1.02, 1.05, 1.1, 1.25, 1.5, 2.0),
}
"""The ``w`` values swept on validation queries."""

GOALS: dict[str, tuple[float, float]] = {"wastar_cf": (0.0, 1.03), "fs_ppm": (0.90, 1.01)}
"""Per planner: (least optimal-found rate, largest mean cost ratio) that ``select`` requires."""


def run_rows(
    specs: Sequence[str], queries: Sequence[Query], repeat: int = 1
) -> dict[str, dict[str, Any]]:
    """Every spec on every query (after one warm-up each); metrics per spec, A*_Global first.

    Each query runs ``repeat`` times per planner (the searches are deterministic); its time is
    the fastest of them, which takes the scheduling noise of a shared machine out.
    """
    planners = [make_planner(s) for s in ("astar_global", *specs)]
    for p in planners:
        warm_up(p)
    results: dict[str, list[Any]] = {p.name: [] for p in planners}
    times: dict[str, list[tuple[float, float]]] = {p.name: [] for p in planners}
    for grid, start, goal in queries:
        for p in planners:
            runs = [p.plan(grid, start, goal) for _ in range(repeat)]
            results[p.name].append(runs[0])
            fastest = min(runs, key=lambda r: r.time_s)
            times[p.name].append((fastest.time_s, fastest.info.get("inference_s", 0.0)))
    reference = results["astar_global"]
    return {name: _metrics(res, reference, times[name]) for name, res in results.items()}


def _metrics(
    results: Sequence[Any], reference: Sequence[Any], times: Sequence[tuple[float, float]]
) -> dict[str, Any]:
    pairs = [(r, a) for r, a in zip(results, reference, strict=True) if r.solved and a.solved]
    cost = [r.length / a.length if a.length > 0 else 1.0 for r, a in pairs]
    explored = [r.explored / max(1, a.explored) for r, a in pairs]
    ms = [1e3 * t for t, _ in times]
    return {
        "queries": len(results),
        "sr_pct": 100.0 * sum(r.solved for r in results) / len(results),
        "cost_ratio_mean": float(np.mean(cost)),
        "cost_ratio_max": float(np.max(cost)),
        "optimal_pct": 100.0 * float(np.mean([c <= 1.0 + 1e-9 for c in cost])),
        "explored_ratio_mean": float(np.mean(explored)),
        "explored_ratio_total": sum(r.explored for r, _ in pairs)
        / max(1, sum(a.explored for _, a in pairs)),
        "explored_mean": float(np.mean([r.explored for r in results])),
        "time_ms_mean": float(np.mean(ms)),
        "time_ms_median": float(statistics.median(ms)),
        "inference_ms_mean": float(np.mean([1e3 * i for _, i in times])),
    }


def markdown(rows: dict[str, dict[str, Any]], title: str) -> str:
    """One table row per planner."""
    lines = [
        f"{title}\n",
        "| Planner | SR (%) | cost / optimum (mean, max) | optimal found (%) | explored / A* "
        "(mean, total) | time per query ms (mean, median) | inference ms |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, m in rows.items():
        lines.append(
            f"| `{name}` | {m['sr_pct']:.0f} | {m['cost_ratio_mean']:.4f}, "
            f"{m['cost_ratio_max']:.3f} | {m['optimal_pct']:.0f} | {m['explored_ratio_mean']:.3f}, "
            f"{m['explored_ratio_total']:.3f} | {m['time_ms_mean']:.2f}, {m['time_ms_median']:.2f}"
            f" | {m['inference_ms_mean']:.2f} |"
        )
    return "\n".join(lines) + "\n"


def validation_queries(dataset: str, limit: int) -> list[Query]:
    """The first ``limit`` queries of the dataset's ``val`` split (64x64 canvases)."""
    from imipath.data.transpath import load_split

    data = load_split(dataset, "val")
    return [
        (
            np.ascontiguousarray(data["grids"][i]),
            (int(data["starts"][i, 0]), int(data["starts"][i, 1])),
            (int(data["goals"][i, 0]), int(data["goals"][i, 1])),
        )
        for i in range(min(limit, len(data["grids"])))
    ]


def select(dataset: str, out: Path, limit: int) -> dict[str, float]:
    """The ``w`` sweep on validation queries; returns the chosen ``w`` per planner."""
    queries = validation_queries(dataset, limit)
    specs = [f"{name}@w={w}" for name, grid in W_GRID.items() for w in grid]
    rows = run_rows(specs, queries)
    chosen: dict[str, float] = {}
    for name, grid in W_GRID.items():
        least_optimal, most_cost = GOALS[name]
        cands = [(w, rows[f"{name}@w={w}"]) for w in grid]
        ok = [
            (m["explored_ratio_mean"], w)
            for w, m in cands
            if m["optimal_pct"] >= 100 * least_optimal and m["cost_ratio_mean"] <= most_cost
        ]
        chosen[name] = min(ok)[1] if ok else min((m["cost_ratio_mean"], w) for w, m in cands)[1]
    out.mkdir(parents=True, exist_ok=True)
    (out / "select.json").write_text(json.dumps({"chosen": chosen, "rows": rows}, indent=2))
    title = f"w sweep on {len(queries)} validation queries of {dataset}; chosen: {chosen}"
    (out / "select.md").write_text(markdown(rows, title))
    return chosen


def test(
    suite: str,
    w_cf: float,
    w_ppm: float,
    out: Path,
    limit: int | None,
    repeat: int,
    extra: Sequence[str] = (),
) -> None:
    """The learned and the oracle rows on a test suite."""
    from imipath.evaluation.builders import load_suite

    loaded = load_suite(suite)
    if limit is not None:
        loaded = loaded.head(limit)
    queries = [(inst.grid, inst.start, inst.goal) for inst in loaded.instances]
    specs = [
        f"wastar_cf@w={w_cf}",
        f"fs_ppm@w={w_ppm}",
        f"wastar_cf@model=oracle@w={w_cf}",
        f"fs_ppm@model=oracle@w={w_ppm}",
    ]
    if w_cf != 1.0:
        specs.insert(0, "wastar_cf")  # the paper's rule, f = g + h / max(cf, 0.1)
    specs += [s for s in extra if s not in specs]
    rows = run_rows(specs, queries, repeat)
    out.mkdir(parents=True, exist_ok=True)
    (out / "test.json").write_text(json.dumps(rows, indent=2))
    title = f"suite `{suite}`, {len(queries)} queries, time: fastest of {repeat} runs per query"
    (out / "test.md").write_text(markdown(rows, title))


def main() -> None:
    """Parse and run one step."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="step", required=True)
    s = sub.add_parser("select")
    s.add_argument("--dataset", required=True)
    s.add_argument("--limit", type=int, default=300)
    s.add_argument("--out", required=True)
    t = sub.add_parser("test")
    t.add_argument("--suite", default="x64")
    t.add_argument("--w-cf", type=float, required=True)
    t.add_argument("--w-ppm", type=float, required=True)
    t.add_argument("--limit", type=int, default=None)
    t.add_argument("--repeat", type=int, default=5, help="runs per query; the fastest is timed")
    t.add_argument("--extra", default="", help="more planner specs, comma-separated")
    t.add_argument("--out", required=True)
    args = p.parse_args()
    if args.step == "select":
        print(select(args.dataset, Path(args.out), args.limit))
        print((Path(args.out) / "select.md").read_text())
    else:
        extra = [x for x in args.extra.split(",") if x]
        test(args.suite, args.w_cf, args.w_ppm, Path(args.out), args.limit, args.repeat, extra)
        print((Path(args.out) / "test.md").read_text())


if __name__ == "__main__":
    main()
