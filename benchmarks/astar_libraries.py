"""A*_Global per query against two Python libraries: ``pathfinding`` and ``networkx``.

Run from the repository root (the MovingAI files are read from ``../shared/data/movingai``)::

    python benchmarks/astar_libraries.py --rows 50 --out bench-out/astar_libraries.json \
        --out bench-out/astar_libraries.md

For each map (Berlin_1_256 and den312d) a fixed sample of ``--rows`` scenario rows, spread evenly
over the rows sorted by bucket, is solved by

- ``imipath``: :class:`imipath.planners.astar.AStarGlobal` (``plan``, validation included),
- ``pathfinding``: ``AStarFinder`` with ``DiagonalMovement.only_when_no_obstacle`` and the octile
  heuristic; its search state lives on the grid, so the grid is cleaned before every query,
  outside the timed region,
- ``networkx``: ``astar_path`` on a graph built once per map (untimed) with the same moves, corner
  rule and weights (1 straight, sqrt(2) diagonal) and the octile heuristic.

All three must return the same path length (to 1e-6) on every row, or the script fails. Every
query is timed ``--repeats`` times for each implementation and the median kept, so the machine's
noise hits all three alike. The table gives the median over rows of each implementation's
per-query time and the ratios of those medians (how many times faster A*_Global is). Everything
runs on one thread.
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

from requires import require  # noqa: E402

require("test")  # networkx and pathfinding

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from importlib.metadata import version  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import networkx as nx  # noqa: E402
import numpy as np  # noqa: E402
from pathfinding.core.diagonal_movement import DiagonalMovement  # noqa: E402
from pathfinding.core.grid import Grid  # noqa: E402
from pathfinding.core.heuristic import octile as pf_octile  # noqa: E402
from pathfinding.finder.a_star import AStarFinder  # noqa: E402

from imipath.grid.core import Cell, move_allowed  # noqa: E402
from imipath.grid.formats import load_map  # noqa: E402
from imipath.grid.moves import MOVE_COST, MOVES, NUM_MOVES, octile  # noqa: E402
from imipath.grid.paths import path_length  # noqa: E402
from imipath.grid.scenarios import Scenario, read_scen, resolve_scen_map  # noqa: E402
from imipath.planners.astar import AStarGlobal  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
DEFAULT_DATA = REPO.parent / "shared" / "data" / "movingai"
SCENARIOS = ("Berlin_1_256-random-1.scen", "den312d-random-1.scen")
LENGTH_TOL = 1e-6
CLOCKS = {"wall": time.perf_counter, "cpu": time.thread_time}
"""``wall``: elapsed time; ``cpu``: this thread's CPU time (steadier on a shared machine)."""
_clock = time.perf_counter


@dataclass(frozen=True, kw_only=True)
class MapTiming:
    """Per-query times (seconds) of the three implementations on one map's sample."""

    scen: str
    shape: tuple[int, int]
    rows: int
    ours: list[float]
    networkx: list[float]
    pathfinding: list[float]

    def summary(self) -> dict[str, Any]:
        med = {k: statistics.median(getattr(self, k)) for k in ("ours", "networkx", "pathfinding")}
        return {
            "scen": self.scen,
            "shape": list(self.shape),
            "rows": self.rows,
            "median_s": med,
            "speedup_vs_networkx": med["networkx"] / med["ours"],
            "speedup_vs_pathfinding": med["pathfinding"] / med["ours"],
            "median_of_ratios_networkx": statistics.median(
                t / o for t, o in zip(self.networkx, self.ours, strict=True)
            ),
            "median_of_ratios_pathfinding": statistics.median(
                t / o for t, o in zip(self.pathfinding, self.ours, strict=True)
            ),
        }


def sample_rows(rows: list[Scenario], n: int) -> list[Scenario]:
    """``n`` rows spread evenly over the rows sorted by (bucket, index); all rows if fewer."""
    ordered = sorted(rows, key=lambda s: (s.bucket, s.index))
    if n >= len(ordered):
        return ordered
    picks = np.linspace(0, len(ordered) - 1, n).round().astype(int)
    return [ordered[i] for i in picks]


def build_networkx_graph(grid: np.ndarray) -> nx.Graph:
    """Undirected grid graph with the library's moves and corner rule (no cutting)."""
    graph = nx.Graph()
    free = [(int(r), int(c)) for r, c in np.argwhere(~grid)]
    graph.add_nodes_from(free)
    for cell in free:
        for k in range(NUM_MOVES):
            if move_allowed(grid, cell, k):
                nxt = (cell[0] + int(MOVES[k, 0]), cell[1] + int(MOVES[k, 1]))
                graph.add_edge(cell, nxt, weight=float(MOVE_COST[k]))
    return graph


def _time_ours(planner: AStarGlobal, grid: np.ndarray, row: Scenario, repeats: int) -> tuple:
    times = []
    result = None
    for _ in range(repeats):
        t0 = _clock()
        result = planner.plan(grid, row.start, row.goal)
        times.append(_clock() - t0)
    assert result is not None
    return (result.length if result.solved else None), statistics.median(times)


def _time_networkx(graph: nx.Graph, row: Scenario, repeats: int) -> tuple:
    times = []
    path = None
    for _ in range(repeats):
        t0 = _clock()
        try:
            path = nx.astar_path(graph, row.start, row.goal, heuristic=octile, weight="weight")
        except nx.NetworkXNoPath:
            path = None
        times.append(_clock() - t0)
    return (path_length(path) if path is not None else None), statistics.median(times)


def _time_pathfinding(pf_grid: Grid, finder: AStarFinder, row: Scenario, repeats: int) -> tuple:
    times = []
    path: list = []
    for _ in range(repeats):
        pf_grid.cleanup()
        pf_grid.dirty = False  # cleaned above, outside the timed region
        start = pf_grid.node(row.start[1], row.start[0])  # pathfinding takes (x, y) = (col, row)
        goal = pf_grid.node(row.goal[1], row.goal[0])
        t0 = _clock()
        path, _ = finder.find_path(start, goal, pf_grid)
        times.append(_clock() - t0)
    if not path:
        return None, statistics.median(times)
    cells: list[Cell] = [(node.y, node.x) for node in path]
    return path_length(cells), statistics.median(times)


def _same(a: float | None, b: float | None) -> bool:
    if a is None or b is None:
        return a is b
    return abs(a - b) <= LENGTH_TOL


def run_map(data: Path, scen: str, n_rows: int, repeats: int) -> MapTiming:
    """Solve the sampled rows of one scenario file with all three; check lengths; time them."""
    scen_path = data / scen
    rows = sample_rows(read_scen(scen_path), n_rows)
    grid = load_map(resolve_scen_map(scen_path, rows[0]))
    planner = AStarGlobal()
    planner.plan(grid, rows[0].start, rows[0].goal)  # compile / load the numba cache
    graph = build_networkx_graph(grid)
    pf_grid = Grid(matrix=(~grid).astype(int).tolist())
    finder = AStarFinder(
        heuristic=pf_octile,
        diagonal_movement=DiagonalMovement.only_when_no_obstacle,
        time_limit=math.inf,
        max_runs=math.inf,
    )
    ours, theirs_nx, theirs_pf = [], [], []
    for row in rows:
        len_ours, t_ours = _time_ours(planner, grid, row, repeats)
        len_nx, t_nx = _time_networkx(graph, row, repeats)
        len_pf, t_pf = _time_pathfinding(pf_grid, finder, row, repeats)
        if not (_same(len_ours, len_nx) and _same(len_ours, len_pf)):
            raise SystemExit(
                f"{scen} row {row.index}: lengths differ: imipath {len_ours}, "
                f"networkx {len_nx}, pathfinding {len_pf} (scenario optimum {row.optimal})"
            )
        ours.append(t_ours)
        theirs_nx.append(t_nx)
        theirs_pf.append(t_pf)
    return MapTiming(
        scen=scen,
        shape=(int(grid.shape[0]), int(grid.shape[1])),
        rows=len(rows),
        ours=ours,
        networkx=theirs_nx,
        pathfinding=theirs_pf,
    )


def machine() -> dict[str, Any]:
    """What ran the benchmark."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "logical_cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": version("numba"),
        "networkx": nx.__version__,
        "pathfinding": version("pathfinding"),
    }


def markdown(summaries: list[dict[str, Any]]) -> str:
    """The results as a Markdown table (times in milliseconds per query)."""
    lines = [
        "| map | size | rows | A*_Global (ms) | networkx (ms) | pathfinding (ms) "
        "| x vs networkx | x vs pathfinding |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for s in summaries:
        med = s["median_s"]
        lines.append(
            f"| {s['scen'].split('-random')[0]} | {s['shape'][0]}x{s['shape'][1]} | {s['rows']} "
            f"| {med['ours'] * 1e3:.3f} | {med['networkx'] * 1e3:.2f} "
            f"| {med['pathfinding'] * 1e3:.2f} | {s['speedup_vs_networkx']:.0f} "
            f"| {s['speedup_vs_pathfinding']:.0f} |"
        )
    return "\n".join(lines)


def _write_atomic(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile("w", dir=path.parent, delete=False, suffix=".tmp") as fh:
        fh.write(text)
        tmp = fh.name
    os.replace(tmp, path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rows", type=int, default=50, help="scenario rows per map (default 50)")
    parser.add_argument(
        "--repeats", type=int, default=3, help="timed runs of each query (median kept)"
    )
    parser.add_argument("--data", type=Path, default=DEFAULT_DATA, help="the movingai folder")
    parser.add_argument(
        "--out",
        type=Path,
        action="append",
        default=[],
        help="write the results here: .json (raw times + summary) or .md (table); repeatable",
    )
    parser.add_argument(
        "--clock", choices=sorted(CLOCKS), default="wall", help="what to time (default wall)"
    )
    args = parser.parse_args(argv)
    global _clock
    _clock = CLOCKS[args.clock]
    if args.rows < 1 or args.repeats < 1:
        parser.error("--rows and --repeats must be >= 1")
    if not args.data.is_dir():
        parser.error(f"data folder not found: {args.data} (pass --data)")
    timings = [run_map(args.data, scen, args.rows, args.repeats) for scen in SCENARIOS]
    summaries = [t.summary() for t in timings]
    table = markdown(summaries)
    print(table)
    payload = {
        "machine": machine(),
        "rows_per_map": args.rows,
        "repeats": args.repeats,
        "clock": args.clock,
        "maps": [
            {**s, "times_s": {"ours": t.ours, "networkx": t.networkx, "pathfinding": t.pathfinding}}
            for s, t in zip(summaries, timings, strict=True)
        ],
    }
    for out in args.out:
        if out.suffix == ".json":
            _write_atomic(out, json.dumps(payload, indent=2) + "\n")
        else:
            _write_atomic(out, table + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
