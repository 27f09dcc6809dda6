"""Navigation at MovingAI scale: long queries, per-move latency, peak memory, cost by map side.

Run from the repository root (maps are read from ``../shared/data``)::

    python benchmarks/long_queries.py suite --rows 5 --out bench-out/long_suite.md
    python benchmarks/long_queries.py sides --plot docs/images/cost_by_side.png \
        --out bench-out/cost_by_side.md

``suite`` runs every planner of ``--planners`` on the first ``--rows`` rows per map of the
``movingai_long`` suite (the 20 longest scenario rows of every MovingAI map of side >= 256;
``--maps`` keeps some of its maps) and
reports, against each row's optimum: success rate, path length over the optimum (mean over
rows), steps, explored nodes, ms per executed move (the mean over rows of each episode's mean,
the median of their p50 and the largest p99 of the planner's decisions) and the peak resident
memory of the process that ran the episode (each planner first plans two small maps in it,
untimed, so that no move pays for loading its model or compiled code). ``--episodes FILE``
keeps every episode in a CSV, one line each as it ends, and runs only those it lacks (a
stopped run resumes; two runs may share the file); ``--pairs BASELINE:OTHER,...`` adds, per
map, the paired table of ``plus_pairs.py`` over the rows both solve (ratio of APLs, Wilcoxon p,
shorter / longer).

``sides`` runs one long query per map side (32 to 1024, one ``random_obstacles`` map each, from
near one corner to near the other) and reports ms per executed move for our planners
(``--planners``) over the whole episode (or its first ``--max-moves``) and, side by side on the
first ``--anchor-moves`` moves of the same episodes (0: none), for
two anchors that replan from scratch every move on the same seen map: ``pyastar2d`` (C++ A* on
a weight grid; its diagonal moves squeeze between blocked cells, so it runs 4-connected, with
half the neighbours per node: a cheaper search than ours) and ``pathfinding`` (pure Python A*,
8-connected without corner cutting as ours; sides up to ``--pathfinding-max-side`` only). Every
episode runs in a fresh process (one at a time, one thread) so its peak memory is its own.
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import csv  # noqa: E402
import dataclasses  # noqa: E402
import importlib.util  # noqa: E402
import math  # noqa: E402
import resource  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402
from concurrent.futures import ProcessPoolExecutor  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from plus_pairs import PAIR_HEADER, pair_row  # noqa: E402
from requires import require  # noqa: E402

from imipath.evaluation.metrics import InstanceRecord  # noqa: E402
from imipath.files import atomic_write  # noqa: E402
from imipath.grid.core import Cell  # noqa: E402
from imipath.grid.generators import generate_map  # noqa: E402
from imipath.grid.moves import move_index  # noqa: E402
from imipath.planners import make_planner  # noqa: E402
from imipath.planners.astar import AStarGlobal  # noqa: E402
from imipath.planners.engine.online import LocalContext, LocalDecision, LocalPlanner  # noqa: E402
from imipath.planners.engine.online.planner import OnlinePlanner  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data"
SIDES = (32, 64, 128, 256, 512, 1024)
OURS = ("astar_local", "dstar_lite", "astar_replan")


@dataclass
class Episode:
    """What one episode measured."""

    planner: str
    label: str
    solved: bool
    length: float
    optimum: float
    steps: int
    explored: int
    ms_p50: float
    ms_p99: float
    ms_mean: float
    peak_mb: float
    wall_s: float
    row: int = 0
    """The row's index among its map's rows of the suite (0 for the ``sides`` queries)."""

    def record(self) -> InstanceRecord:
        """The episode as a bench row (instance = its row), for the paired statistics."""
        return InstanceRecord(
            suite="movingai_long", instance=self.row, planner=self.planner,
            status="solved" if self.solved else "max_steps", length=self.length,
            time_s=self.wall_s, explored=self.explored, steps=self.steps, turns=0, replans=0,
        )  # fmt: skip


FIELDS = [f.name for f in dataclasses.fields(Episode)]
"""The columns of an episodes file, in order."""

PARSE: dict[str, Callable[[str], object]] = {
    "bool": lambda v: v == "True", "str": str, "int": int, "float": float,
}  # fmt: skip
"""A column's text back to its field's type (by the field's annotation)."""


def read_episodes(path: Path) -> dict[tuple[str, str, int], Episode]:
    """The episodes of a ``--episodes`` file by (planner, map, row); a torn last line (a run
    stopped while writing it) is left out, so that episode runs again."""
    if not path.exists():
        return {}
    kinds = {f.name: f.type for f in dataclasses.fields(Episode)}  # annotations, as text
    out = {}
    with path.open(newline="") as f:
        for cells in csv.DictReader(f):
            if None in cells.values() or None in cells:
                continue
            ep = Episode(**{k: PARSE[str(kinds[k])](v) for k, v in cells.items()})
            out[(ep.planner, ep.label, ep.row)] = ep
    return out


def append_episode(path: Path, ep: Episode) -> None:
    """Add one line to a ``--episodes`` file (the header first when it is new), synced."""
    new = not path.exists() or path.stat().st_size == 0
    line = ",".join(FIELDS) + "\n" if new else ""
    line += ",".join(str(getattr(ep, name)) for name in FIELDS) + "\n"
    path.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, line.encode())  # one write of one line: whole under O_APPEND
        os.fsync(fd)
    finally:
        os.close(fd)


class TimedLocal:
    """A local planner whose ``decide`` calls are timed (wall clock, ms)."""

    def __init__(self, inner: LocalPlanner) -> None:
        self.inner = inner
        self.ms: list[float] = []

    def reset(
        self, shape: tuple[int, int], start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> None:
        self.inner.reset(shape, start, goal, rng=rng)

    def decide(self, ctx: LocalContext) -> LocalDecision:
        t0 = time.perf_counter()
        out = self.inner.decide(ctx)
        self.ms.append(1e3 * (time.perf_counter() - t0))
        return out


class FromScratch:
    """An anchor: a shortest path on the seen map searched from scratch every move by
    ``search(belief, start, goal) -> cells or None``; its first move is taken."""

    def __init__(self, search: Callable[[np.ndarray, Cell, Cell], list[Cell] | None]) -> None:
        self.search = search

    def reset(
        self, shape: tuple[int, int], start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> None:
        del shape, start, goal, rng

    def decide(self, ctx: LocalContext) -> LocalDecision:
        path = self.search(np.array(ctx.knowledge.belief), ctx.position, ctx.goal)
        if not path or len(path) < 2:
            return LocalDecision(move=None)
        (r0, c0), (r1, c1) = path[0], path[1]
        return LocalDecision(move=move_index(r1 - r0, c1 - c0))


def _pyastar2d(belief: np.ndarray, start: Cell, goal: Cell) -> list[Cell] | None:
    import pyastar2d

    weights = np.where(belief, np.inf, 1.0).astype(np.float32)
    path = pyastar2d.astar_path(weights, start, goal, allow_diagonal=False)
    return None if path is None else [(int(r), int(c)) for r, c in path]


def _pathfinding(belief: np.ndarray, start: Cell, goal: Cell) -> list[Cell] | None:
    require("test")  # pathfinding
    from pathfinding.core.diagonal_movement import DiagonalMovement
    from pathfinding.core.grid import Grid
    from pathfinding.core.heuristic import octile
    from pathfinding.finder.a_star import AStarFinder

    grid = Grid(matrix=(~belief).astype(int).tolist())
    finder = AStarFinder(
        heuristic=octile,
        diagonal_movement=DiagonalMovement.only_when_no_obstacle,
        time_limit=math.inf,
        max_runs=math.inf,
    )
    path, _ = finder.find_path(grid.node(start[1], start[0]), grid.node(goal[1], goal[0]), grid)
    return [(node.y, node.x) for node in path] if path else None


ANCHORS = {"pyastar2d": _pyastar2d, "pathfinding": _pathfinding}


def run_episode(
    name: str, grid: np.ndarray, start: Cell, goal: Cell, optimum: float, label: str,
    max_steps: int | None, row: int = 0,
) -> Episode:  # fmt: skip
    """One episode of planner ``name`` (a spec, or an anchor name), in this process."""
    _warm_up()
    if name in ANCHORS:
        base = make_planner("astar_replan", max_steps=max_steps)
        local: LocalPlanner = FromScratch(ANCHORS[name])
    else:
        base = make_planner(name) if max_steps is None else make_planner(name, max_steps=max_steps)
        _warm_up(base)
        local = base.make_local()  # type: ignore[attr-defined]
    assert isinstance(base, OnlinePlanner)
    timed = TimedLocal(local)
    t0 = time.perf_counter()
    result = base.run_local(timed, grid, start, goal)
    wall = time.perf_counter() - t0
    ms = np.asarray(timed.ms) if timed.ms else np.zeros(1)
    return Episode(
        planner=name, label=label, solved=result.solved, length=result.length, optimum=optimum,
        steps=result.steps, explored=result.explored, ms_p50=float(np.median(ms)),
        ms_p99=float(np.percentile(ms, 99)), ms_mean=float(ms.mean()),
        peak_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, wall_s=wall, row=row,
    )  # fmt: skip


def _in_child(*args: object) -> Episode:
    """Run :func:`run_episode` in a fresh process (its own peak memory)."""
    with ProcessPoolExecutor(max_workers=1, max_tasks_per_child=1) as pool:
        return pool.submit(run_episode, *args).result()


def _baseline_mb() -> float:
    with ProcessPoolExecutor(max_workers=1, max_tasks_per_child=1) as pool:
        return pool.submit(_idle_peak).result()


def _warm_up(planner: object | None = None) -> None:
    """Load every compiled function the timed episodes call (a wall the view reveals late makes
    the incremental planners repair), so no timing includes numba's cache loading; with
    ``planner``, also its model and the paths it takes above 128 cells a side (a 12x140 map)."""
    grid = np.zeros((12, 24), dtype=bool)
    grid[2:10, 16] = True
    for name in OURS:
        make_planner(name).plan(grid, (6, 0), (6, 23))
    if planner is not None:
        wide = np.zeros((12, 140), dtype=bool)
        wide[2:10, 120] = True
        planner.plan(wide, (6, 0), (6, 139))  # type: ignore[attr-defined]


def _idle_peak() -> float:
    _warm_up()
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def suite(args: argparse.Namespace) -> list[str]:
    """The long-query table: planners x rows of ``movingai_long``."""
    from imipath.evaluation.builders import load_suite

    instances = load_suite("movingai_long", data_dir=DATA).instances
    rows: dict[str, list] = {}  # map -> its first --rows instances, in suite order
    maps = set(args.maps.split(",")) if args.maps else {i.family for i in instances}
    for inst in instances:
        if inst.family in maps and len(rows.setdefault(inst.family, [])) < args.rows:
            rows[inst.family].append(inst)
    done = read_episodes(args.episodes) if args.episodes else {}
    lines = [
        f"{sum(map(len, rows.values()))} rows of movingai_long ({args.rows} per map); idle "
        f"process {_baseline_mb():.0f} MB",
        "",
        "| planner | map | SR | x optimum | steps | explored | ms/move mean | p50 | p99 | peak MB "
        "| s/episode |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for name in args.planners.split(","):
        for family, insts in rows.items():
            eps = []
            for k, i in enumerate(insts):
                ep = done.get((name, family, k))
                if ep is None:
                    ep = _in_child(name, i.grid, i.start, i.goal, i.optimal, family, None, k)
                    if args.episodes:
                        append_episode(args.episodes, ep)
                eps.append(ep)
                done[(name, family, k)] = ep
            lines.append(_row(name, family, eps))
            print(lines[-1], file=sys.stderr, flush=True)
    for family in rows if args.pairs else ():
        records = [ep.record() for (_, label, _), ep in done.items() if label == family]
        keep = set(range(len(rows[family])))
        lines += ["", f"paired on {family} (rows both solve)", "", *PAIR_HEADER]
        for pair in args.pairs.split(","):
            baseline, other = pair.split(":", 1)
            lines.append(pair_row(records, baseline, other, keep))
    return lines


def _row(name: str, label: str, eps: list[Episode]) -> str:
    solved = [e for e in eps if e.solved]
    ratio = np.mean([e.length / e.optimum for e in solved]) if solved else math.nan
    return (
        f"| `{name}` | {label} | {len(solved)}/{len(eps)} | {ratio:.3f} "
        f"| {np.mean([e.steps for e in eps]):,.0f} | {np.mean([e.explored for e in eps]):,.0f} "
        f"| {np.mean([e.ms_mean for e in eps]):.3f} | {np.median([e.ms_p50 for e in eps]):.3f} "
        f"| {max(e.ms_p99 for e in eps):.2f} "
        f"| {max(e.peak_mb for e in eps):.0f} | {np.mean([e.wall_s for e in eps]):.2f} |"
    )


def side_query(side: int) -> tuple[np.ndarray, Cell, Cell]:
    """One ``random_obstacles`` map of ``side`` and a query from near one corner to near the
    other (the free cells of one component nearest to them)."""
    from scipy import ndimage

    grid = generate_map("random_obstacles", side, rng=np.random.default_rng(side))
    labels, _ = ndimage.label(~grid)
    biggest = np.argmax(np.bincount(labels.ravel())[1:]) + 1
    free = np.argwhere(labels == biggest)
    a, b = np.array([side // 16] * 2), np.array([side - 1 - side // 16] * 2)
    start = free[np.argmin(np.abs(free - a).sum(axis=1))]
    goal = free[np.argmin(np.abs(free - b).sum(axis=1))]
    return grid, (int(start[0]), int(start[1])), (int(goal[0]), int(goal[1]))


def sides(args: argparse.Namespace) -> list[str]:
    """ms per move against the map side, ours over whole episodes, anchors on the first moves."""
    lines = [
        "| side | planner | moves timed | x optimum | ms/move mean | p50 | p99 | peak MB |",
        "|---:|---|---:|---:|---:|---:|---:|---:|",
    ]
    points: dict[str, list[tuple[int, float]]] = {}
    for side in SIDES:
        grid, start, goal = side_query(side)
        optimum = AStarGlobal().plan(grid, start, goal).length
        planners = args.planners.split(",")
        if args.max_moves is None:
            runs: list[tuple[str, int | None]] = [(name, None) for name in planners]
        else:
            runs = [(f"{name}@first", args.max_moves) for name in planners]
        if args.anchor_moves:
            if args.max_moves is None:
                runs += [(f"{name}@first", args.anchor_moves) for name in planners]
            runs += [
                (name, args.anchor_moves)
                for name in ANCHORS
                if name != "pathfinding" or side <= args.pathfinding_max_side
            ]
        for label, cap in runs:
            name = label.removesuffix("@first")
            ep = _in_child(name, grid, start, goal, optimum, str(side), cap)
            ratio = f"{ep.length / optimum:.3f}" if cap is None and ep.solved else "-"
            lines.append(
                f"| {side} | `{label}` | {ep.steps:,} | {ratio} | {ep.ms_mean:.3f} "
                f"| {ep.ms_p50:.3f} | {ep.ms_p99:.2f} | {ep.peak_mb:.0f} |"
            )
            points.setdefault(label, []).append((side, ep.ms_mean))
            print(lines[-1], file=sys.stderr, flush=True)
    if args.plot:
        _plot(points, args.plot, args.max_moves or args.anchor_moves)
    return lines


def _plot(points: dict[str, list[tuple[int, float]]], out: Path, moves: int) -> None:
    require("viz")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    names = list(dict.fromkeys(label.removesuffix("@first") for label in points))
    colour = {name: f"C{i}" for i, name in enumerate(names)}  # one colour per planner
    for label, pts in points.items():
        first = label.endswith("@first") or label in ANCHORS
        xs, ys = zip(*pts, strict=True)
        name = label.removesuffix("@first")
        text = f"{name} (first {moves} moves)" if first else f"{name} (whole episode)"
        ax.plot(
            xs, ys, marker="o", color=colour[name], linestyle="--" if first else "-", label=text
        )
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("map side (cells)")
    ax.set_ylabel("ms per executed move (mean)")
    ax.set_title("Cost per move against map side, 11x11 view, one thread")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="what", required=True)
    p_suite = sub.add_parser("suite", help="the long-query table on movingai_long")
    p_suite.add_argument("--rows", type=int, default=20, help="rows per map (1-20)")
    p_suite.add_argument("--planners", default=",".join(OURS))
    p_suite.add_argument("--maps", help="comma-separated map names (default: every map)")
    p_suite.add_argument("--episodes", type=Path, help="CSV of every episode; resumes from it")
    p_suite.add_argument("--pairs", help="BASELINE:OTHER,... paired tables per map")
    p_sides = sub.add_parser("sides", help="ms per move against the map side")
    p_sides.add_argument("--planners", default=",".join(OURS))
    p_sides.add_argument(
        "--max-moves", type=int, help="time only the first N moves of our planners too"
    )
    p_sides.add_argument("--anchor-moves", type=int, default=30, help="0: no anchors")
    p_sides.add_argument("--pathfinding-max-side", type=int, default=256)
    p_sides.add_argument("--plot", type=Path)
    for p in (p_suite, p_sides):
        p.add_argument("--out", type=Path, help="write the markdown table here")
    args = parser.parse_args()
    anchors = args.what == "sides" and args.anchor_moves
    if anchors and importlib.util.find_spec("pyastar2d") is None:
        print("long_queries.py: the pyastar2d anchor is not installed: pip install pyastar2d",
              file=sys.stderr)  # fmt: skip
        return 2
    lines = suite(args) if args.what == "suite" else sides(args)
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if args.out:
        with atomic_write(args.out) as f:
            f.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
