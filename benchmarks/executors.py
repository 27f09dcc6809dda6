"""Throughput of ``imipath bench`` under the local pool and Ray, side by side in one run.

For each configuration (executor, workers) it runs the same suite and planners into a fresh
folder and prints the wall time, rows per second, the summed in-planner time of the rows (what
the work itself costs) and the overhead per row: ``(wall * workers - summed row time) / rows``,
i.e. start-up (processes, imports, compilation, the Ray runtime) and dispatch spread over the rows.
``ray-warm:N`` joins a Ray runtime started before the clock starts (what a cluster user sees).

Usage (from the repository root)::

    python benchmarks/executors.py --suite movingai256 --planners astar_global,astar_local \\
        [--configs local:1,local:2,ray:1,ray:2,ray-warm:2] [--data-dir ../shared/data]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from imipath.evaluation.builders import load_suite
from imipath.evaluation.runner import read_instances, run_bench
from imipath.parallel import Executor, session


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default="movingai256")
    parser.add_argument("--planners", default="astar_global,astar_local")
    parser.add_argument("--configs", default="local:1,local:2,ray:1,ray:2,ray-warm:2")
    parser.add_argument("--limit", type=int, default=None)
    parser.add_argument("--data-dir", default=None)
    args = parser.parse_args()
    suite = load_suite(args.suite, data_dir=args.data_dir)
    if args.limit:
        suite = suite.head(args.limit)
    planners = args.planners.split(",")
    print(f"suite {args.suite}: {len(suite)} instances x {len(planners)} planners")
    print(
        "| executor | workers | wall (s) | rows/s | summed row time (s) | overhead per row (ms) |"
    )
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for k, config in enumerate(args.configs.split(",")):
            kind, workers = config.split(":")
            out = Path(tmp) / f"run{k}"
            executor = Executor(kind=kind.removesuffix("-warm"))
            with session(executor if kind.endswith("-warm") else None, int(workers)):
                t0 = time.perf_counter()
                run_bench(suite, planners, out, workers=int(workers), executor=executor)
                wall = time.perf_counter() - t0
            rows = read_instances(out / "instances.csv")
            work = sum(r.time_s for r in rows)
            overhead = (wall * int(workers) - work) / len(rows) * 1e3
            print(f"| {kind} | {workers} | {wall:.1f} | {len(rows) / wall:.1f} | {work:.1f} | "
                  f"{overhead:.0f} |")  # fmt: skip


if __name__ == "__main__":
    main()
