"""The compiled D* Lite against the pure-Python reference on long MovingAI queries.

Run from the repository root (maps are read from ``../shared/data/movingai``)::

    python benchmarks/dstar_lite_speed.py --out bench-out/dstar_lite_speed.md

Each query runs through ``imipath.planners.dstar_lite.DStarLite`` (11x11 view, the real planner
and episode loop) twice: once with the compiled search, once with the pure-Python reference of
``tests/dstar_lite_reference.py`` swapped in. The script fails unless both walk the same path
with the same expansions. Per-move latency is the wall time of each ``decide`` call of the
compiled planner (the observation step of the loop excluded; the episode's total time includes
it). One thread; the reference is skipped with ``--no-reference`` (it takes about 20 s a query).
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable, Iterator  # noqa: E402
from contextlib import contextmanager  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

from imipath.files import atomic_write  # noqa: E402
from imipath.grid.formats import load_map  # noqa: E402
from imipath.planners import dstar_lite as module  # noqa: E402
from imipath.planners.astar import AStarGlobal  # noqa: E402
from imipath.planners.dstar_lite import DStarLite  # noqa: E402
from imipath.planners.engine.result import PlanResult  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "movingai"
QUERIES = (("maze512-32-9.map", (5, 5), (500, 500)),)
"""``(map file, start, goal)``: the long query of the scale findings (optimum 1,562.2)."""


@contextmanager
def reference_search() -> Iterator[None]:
    """Swap the pure-Python reference search into the planner module."""
    sys.path.insert(0, str(ROOT / "tests"))
    from dstar_lite_reference import ReferenceDStarLite

    saved = module.DStarLiteSearch
    module.DStarLiteSearch = ReferenceDStarLite  # type: ignore[misc]
    try:
        yield
    finally:
        module.DStarLiteSearch = saved  # type: ignore[misc]


@contextmanager
def timed_decisions(times: list[float]) -> Iterator[None]:
    """Record the wall time of every ``DStarLitePlanner.decide`` call into ``times``."""
    saved: Callable[..., Any] = module.DStarLitePlanner.decide

    def decide(self: module.DStarLitePlanner, ctx: Any) -> Any:
        t0 = time.perf_counter()
        out = saved(self, ctx)
        times.append(time.perf_counter() - t0)
        return out

    module.DStarLitePlanner.decide = decide  # type: ignore[method-assign]
    try:
        yield
    finally:
        module.DStarLitePlanner.decide = saved  # type: ignore[method-assign]


def run(grid: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> PlanResult:
    return DStarLite().plan(grid, start, goal)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="write the markdown table here")
    parser.add_argument("--no-reference", action="store_true", help="skip the Python reference")
    args = parser.parse_args()
    warm = np.zeros((12, 24), dtype=bool)
    warm[2:10, 16] = True  # a wall seen late: every compiled function runs once, untimed
    run(warm, (6, 0), (6, 23))
    lines = [
        "| query | optimum | length | x optimum | steps | expanded | compiled s | reference s "
        "| speed-up | ms/move p50 | p99 | max |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for name, start, goal in QUERIES:
        grid = load_map(DATA / name)
        optimum = AStarGlobal().plan(grid, start, goal).length
        times: list[float] = []
        with timed_decisions(times):
            ours = run(grid, start, goal)
        ms = 1e3 * np.asarray(times)
        ref_s, speedup = "-", "-"
        if not args.no_reference:
            with reference_search():
                ref = run(grid, start, goal)
            if (ref.path, ref.explored) != (ours.path, ours.explored):
                print(f"{name}: the compiled and reference paths differ", file=sys.stderr)
                return 1
            ref_s, speedup = f"{ref.time_s:.2f}", f"{ref.time_s / ours.time_s:.0f}x"
        lines.append(
            f"| {name} {start}->{goal} | {optimum:,.1f} | {ours.length:,.1f} "
            f"| {ours.length / optimum:.2f} | {ours.steps:,} | {ours.explored:,} "
            f"| {ours.time_s:.3f} | {ref_s} | {speedup} | {np.median(ms):.3f} "
            f"| {np.percentile(ms, 99):.3f} | {ms.max():.2f} |"
        )
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if args.out:
        with atomic_write(args.out) as f:
            f.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
