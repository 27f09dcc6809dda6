"""Fuzz every registered planner: a legal path or an explicit failure status, never an exception.

Map ``i`` of a run comes from ``SeedSequence(seed).spawn``, so it is the same whatever ``--count``:
a map of a random family (every family of :data:`~imipath.grid.generators.FAMILIES`), cropped to
random sides in ``--sizes`` (families draw maps of side >= 11; smaller sides are crops), sometimes
with random cells flipped. It is planned by one planner, taken in turn from
:func:`~imipath.planners.available_planners` (the learned ones with the shipped model), with random
options it accepts (corner rule, step budget, memory, and the view width of planners without a
network), on three queries:

- ``random``: two random free cells (possibly in different components);
- an adversarial one: ``same`` (start = goal), ``adjacent`` (a diagonal neighbour, often past a
  corner), ``unreachable`` (another component), ``corners`` (the free cells nearest two opposite
  corners) or ``far`` (the farthest free cell from a random one);
- an invalid one: ``blocked`` (start or goal on an obstacle) or ``outside`` (off the map), which
  must be refused with an :class:`~imipath.errors.ImipathError`.

Each result of a valid query is checked: a :class:`~imipath.planners.PlanResult` whose path is a
legal walk from the start (:func:`~imipath.grid.paths.check_path`: each move legal, no corner
cutting unless enabled) ending at the goal when solved, with ``length``/``steps`` that match the
path; a complete planner (``astar_global``) must solve every reachable query. Anything else, and
any exception, is a failure, listed with what reproduces it.

    python benchmarks/fuzz.py --seed 0 --count 200                      # a few minutes
    nice -n 15 python benchmarks/fuzz.py --seed 1 --count 10000 --out fuzz.json   # the long run

The report (``--out``, rewritten every ``--flush`` maps and at the end, also on Ctrl-C or SIGTERM)
holds the counts so far; the exit code is 0 when there was no failure, 1 otherwise.

``--target specs|scenes|bench`` fuzzes hostile inputs instead (planner specs, scene files, bench
folders to resume; docs/robustness.md): each must be refused with an ImipathError or work.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import json
import math
import signal
import sys
import time
from collections import Counter
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from imipath.errors import ImipathError, PathError
from imipath.files import atomic_write
from imipath.grid.generators import FAMILIES, generate_map
from imipath.grid.moves import MOVES
from imipath.grid.paths import check_path, path_length
from imipath.grid.sampling import connected_components
from imipath.planners import PlanResult, Status, available_planners, make_planner

FAMILY_MIN_SIDE = 11
"""Smallest side the map families draw; smaller maps are crops of an 11-side map."""

COMPLETE_PLANNERS = frozenset({"astar_global"})
"""Planners that must solve every query whose goal is reachable."""

ADVERSARIAL = ("same", "adjacent", "unreachable", "corners", "far")
INVALID = ("blocked", "outside")


@dataclasses.dataclass(frozen=True)
class Query:
    """One start/goal pair; ``valid`` is False for queries that must be refused."""

    kind: str
    start: tuple[int, int]
    goal: tuple[int, int]
    valid: bool


@dataclasses.dataclass
class Report:
    """Counts of one fuzz run, and every failure with what reproduces it."""

    seed: int
    sizes: tuple[int, int]
    maps: int = 0
    queries: int = 0
    statuses: Counter[str] = dataclasses.field(default_factory=Counter)
    per_planner: Counter[str] = dataclasses.field(default_factory=Counter)
    refused: int = 0
    invalid: int = 0
    exceptions: int = 0
    failures: list[dict[str, Any]] = dataclasses.field(default_factory=list)
    seconds: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready counts (failures listed, at most 200)."""
        out = dataclasses.asdict(self)
        out["statuses"] = dict(sorted(self.statuses.items()))
        out["per_planner"] = dict(sorted(self.per_planner.items()))
        out["failures"] = self.failures[:200]
        return out

    def line(self) -> str:
        """One line of counts."""
        return (
            f"{self.maps} maps, {self.queries} queries ({len(self.per_planner)} planners): "
            f"{self.invalid} invalid results, {self.exceptions} exceptions, "
            f"{self.refused} invalid queries refused; "
            f"statuses {dict(sorted(self.statuses.items()))}; {self.seconds:.0f} s"
        )


# --- maps and queries --------------------------------------------------------------------------


def draw_map(rng: np.random.Generator, sizes: tuple[int, int]) -> tuple[str, np.ndarray]:
    """``(family, grid (H, W) bool)`` with sides in ``sizes`` and at least two free cells."""
    family = str(rng.choice(list(FAMILIES)))
    h, w = (int(rng.integers(sizes[0], sizes[1] + 1)) for _ in range(2))
    full = generate_map(family, (max(h, FAMILY_MIN_SIDE), max(w, FAMILY_MIN_SIDE)), rng=rng)
    r0 = int(rng.integers(0, full.shape[0] - h + 1))
    c0 = int(rng.integers(0, full.shape[1] - w + 1))
    grid = full[r0 : r0 + h, c0 : c0 + w].copy()
    if rng.random() < 0.25:
        grid ^= rng.random(grid.shape) < rng.uniform(0.0, 0.2)
    free = np.flatnonzero(~grid)
    if free.size < 2:
        grid.flat[rng.choice(grid.size, size=2, replace=False)] = False
    return family, np.ascontiguousarray(grid)


def _cell(flat: int | np.integer, shape: tuple[int, ...]) -> tuple[int, int]:
    r, c = np.unravel_index(int(flat), shape)
    return int(r), int(c)


def draw_queries(grid: np.ndarray, labels: np.ndarray, rng: np.random.Generator) -> list[Query]:
    """A random query, an adversarial one and an invalid one (see the module docstring)."""
    free = np.flatnonzero(~grid)
    pick = lambda: _cell(rng.choice(free), grid.shape)  # noqa: E731
    a, b = pick(), pick()
    queries = [Query("random", a, b, True)]
    kind = str(rng.choice(ADVERSARIAL))
    queries.append(_adversarial(kind, grid, labels, free, pick(), rng))
    queries.append(_invalid(str(rng.choice(INVALID)), grid, pick(), rng))
    return queries


def _adversarial(
    kind: str,
    grid: np.ndarray,
    labels: np.ndarray,
    free: np.ndarray,
    a: tuple[int, int],
    rng: np.random.Generator,
) -> Query:
    h, w = grid.shape
    rows, cols = np.unravel_index(free, grid.shape)
    if kind == "adjacent":
        diagonal = [(a[0] + dr, a[1] + dc) for dr, dc in MOVES if dr and dc]
        near = [c for c in diagonal if 0 <= c[0] < h and 0 <= c[1] < w and not grid[c]]
        if near:
            return Query(kind, a, near[int(rng.integers(len(near)))], True)
        kind = "same"
    if kind == "unreachable":
        other = free[labels.flat[free] != labels[a]]
        if other.size:
            return Query(kind, a, _cell(rng.choice(other), grid.shape), True)
        kind = "far"
    if kind == "corners":
        flip = bool(rng.integers(2))
        d0 = rows + (cols if not flip else (w - 1 - cols))
        d1 = (h - 1 - rows) + ((w - 1 - cols) if not flip else cols)
        return Query(
            kind,
            _cell(free[np.argmin(d0)], grid.shape),
            _cell(free[np.argmin(d1)], grid.shape),
            True,
        )
    if kind == "far":
        dist = np.maximum(np.abs(rows - a[0]), np.abs(cols - a[1]))
        return Query(kind, a, _cell(free[np.argmax(dist)], grid.shape), True)
    return Query("same", a, a, True)


def _invalid(kind: str, grid: np.ndarray, a: tuple[int, int], rng: np.random.Generator) -> Query:
    blocked = np.flatnonzero(grid)
    if kind == "blocked" and blocked.size:
        cell = _cell(rng.choice(blocked), grid.shape)
        return Query(kind, cell, a, False) if rng.integers(2) else Query(kind, a, cell, False)
    h, w = grid.shape
    outside = [(-1, int(rng.integers(w))), (h, 0), (0, w), (int(rng.integers(h)), -1), (h + 5, w)]
    cell = outside[int(rng.integers(len(outside)))]
    return Query("outside", a, cell, False) if rng.integers(2) else Query("outside", cell, a, False)


# --- planners ----------------------------------------------------------------------------------


def draw_options(name: str, shape: tuple[int, int], rng: np.random.Generator) -> dict[str, Any]:
    """Random options that planner ``name`` accepts (its dataclass fields; ``fov`` only when the
    planner takes any view width)."""
    default = make_planner(name)
    fields = (
        {f.name for f in dataclasses.fields(default)}
        if dataclasses.is_dataclass(default)
        else set()
    )
    drawn = {
        "memory": str(rng.choice(["none", "seen"])),
        "fov": int(rng.choice([3, 5, 7, 11, 15])),
        "max_steps": int(rng.integers(1, 3 * (shape[0] + shape[1]) + 1)),
        "corner_cutting": bool(rng.random() < 0.3),
    }
    if rng.random() < 0.3:
        del drawn["max_steps"]  # the planner's own budget (H * W)
    if not _any_fov(name):
        del drawn["fov"]
    return {k: v for k, v in drawn.items() if k in fields}  # in the order build_planner drops


def build_planner(name: str, options: dict[str, Any]) -> tuple[Any, dict[str, Any]]:
    """The planner with ``options``, less those it refuses (a ConfigError drops one at a time)."""
    options = dict(options)
    while True:
        try:
            return make_planner(name, **options), options
        except ImipathError:
            if not options:
                raise
            options.pop(next(iter(options)))


@functools.cache
def _any_fov(name: str) -> bool:
    """True when ``name`` plans with a 5-wide view (planners with a network need their fov)."""
    try:
        make_planner(name, fov=5).plan(np.zeros((5, 5), dtype=bool), (0, 0), (4, 4))
    except ImipathError:
        return False
    return True


# --- checking ----------------------------------------------------------------------------------


def check_result(
    grid: np.ndarray,
    query: Query,
    result: object,
    *,
    corner_cutting: bool,
    reachable: bool,
    complete: bool,
) -> str | None:
    """Why ``result`` is not an acceptable answer to ``query``, or None when it is."""
    if not isinstance(result, PlanResult) or not isinstance(result.status, Status):
        return f"not a PlanResult with a Status: {result!r}"[:300]
    try:
        check_path(
            grid,
            result.path,
            query.start,
            query.goal if result.solved else None,
            corner_cutting=corner_cutting,
        )
    except PathError as exc:
        return f"{result.status.value} path: {exc}"
    if result.steps != len(result.path) - 1:
        return f"steps {result.steps} but the path has {len(result.path)} cells"
    expected = path_length(result.path)
    if not math.isclose(result.length, expected, rel_tol=1e-9, abs_tol=1e-9):
        return f"length {result.length} but the path measures {expected}"
    if result.explored < 0 or not (math.isfinite(result.time_s) and result.time_s >= 0):
        return f"explored {result.explored}, time_s {result.time_s}"
    if complete and reachable and not result.solved:
        return f"a complete planner answered {result.status.value} on a reachable goal"
    if result.status is Status.NO_PATH and reachable:
        return "no_path on a reachable goal (a planner that gives up there has stalled)"
    if result.status is Status.STALLED and not reachable:
        return "stalled on an unreachable goal (that is no_path)"
    return None


# --- the run -----------------------------------------------------------------------------------


def fuzz(
    seed: int,
    count: int,
    *,
    sizes: tuple[int, int] = (5, 64),
    planners: Sequence[str] | None = None,
    start: int = 0,
    on_map: Callable[[Report], None] | None = None,
    report: Report | None = None,
) -> Report:
    """Run maps ``start .. start+count-1`` of ``seed``; map ``i`` goes to planner ``i % len``.

    Args:
        seed: the run's seed.
        count: maps to run.
        sizes: smallest and largest map side, inclusive.
        planners: registry names (default: every registered planner).
        start: index of the first map (to continue a run).
        on_map: called with the report after each map.
        report: the report to fill (a new one when None); it holds the counts so far when the
            run is interrupted.
    """
    names = list(planners) if planners is not None else available_planners()
    report = report if report is not None else Report(seed=seed, sizes=sizes)
    t0 = time.perf_counter()
    children = np.random.SeedSequence(seed).spawn(start + count)[start:]
    for i, child in enumerate(children, start=start):
        rng = np.random.default_rng(child)
        name = names[i % len(names)]
        family, grid = draw_map(rng, sizes)
        labels = connected_components(grid)
        planner, options = build_planner(name, draw_options(name, grid.shape, rng))
        cc = bool(getattr(planner, "corner_cutting", False))
        for query in draw_queries(grid, labels, rng):
            where = {
                "map": i,
                "family": family,
                "shape": list(grid.shape),
                "planner": name,
                "options": options,
                "query": dataclasses.asdict(query),
            }
            report.queries += 1
            report.per_planner[name] += 1
            _run_query(report, planner, grid, labels, query, cc, name, where, rng)
        report.maps += 1
        report.seconds = time.perf_counter() - t0
        if on_map is not None:
            on_map(report)
    return report


def _run_query(
    report: Report,
    planner: Any,
    grid: np.ndarray,
    labels: np.ndarray,
    query: Query,
    corner_cutting: bool,
    name: str,
    where: dict[str, Any],
    rng: np.random.Generator,
) -> None:
    try:
        result = planner.plan(grid, query.start, query.goal, rng=rng)
    except ImipathError as exc:
        if query.valid:
            report.exceptions += 1
            report.failures.append({**where, "error": f"{type(exc).__name__}: {exc}"})
        else:
            report.refused += 1
        return
    except Exception as exc:  # noqa: BLE001 - any other exception is what we hunt for
        if isinstance(exc.__cause__ or exc.__context__, KeyboardInterrupt):
            raise KeyboardInterrupt from exc  # Ctrl-C or SIGTERM inside compiled code
        report.exceptions += 1
        report.failures.append({**where, "error": f"{type(exc).__name__}: {exc}"})
        return
    if not query.valid:
        report.invalid += 1
        report.failures.append({**where, "error": "an invalid query was answered"})
        return
    reachable = bool(labels[query.start] == labels[query.goal])
    why = check_result(
        grid,
        query,
        result,
        corner_cutting=corner_cutting,
        reachable=reachable,
        complete=name in COMPLETE_PLANNERS,
    )
    report.statuses[result.status.value] += 1
    if why is not None:
        report.invalid += 1
        report.failures.append({**where, "error": why})


# --- inputs: planner specs, scene files, bench folders ------------------------------------------

HOSTILE_NUMBERS = ("9" * 400, "-" + "9" * 400, "1e308", "-1e308", "nan", "inf", "-1", "0",
                   "2047", "99999", "1e-320", "0x10", "1_000")  # fmt: skip
HOSTILE_TEXT = ("", "true", "none", "x" * 5000, "\u00e9\u4e2d", "@", "=", "a=b", " 1", "\x00")
HOSTILE_JSON: tuple[Any, ...] = (None, True, False, -1, 0, 10**400, 1e308, -1e308, "", "x" * 10**4,
                                 [], {}, [True, 5], [5, 1.5], [[5, 1]], [1e400, 0], [-1, -1],
                                 [10**6, 0], list(range(5)))  # fmt: skip
OBSTACLE_EDITS: tuple[dict[str, Any], ...] = (
    {"mode": "random_walk", "start": [5, 2], "steps": 10**9, "seed": 0},
    {"mode": "random_walk", "start": [5, 2], "steps": True, "seed": 0},
    {"mode": "random_walk", "start": [0, 0], "steps": 3, "seed": 0},
    {"mode": "loop", "cells": [[5, 1], [5, 3]]},
    {"mode": "bounce", "cells": [[5, 2]] * 100_001},
    {"mode": "teleport", "cells": [[5, 2]]},
    {"mode": "once", "cells": [[5, 2], [5, 3], [5, 4]]},
)
"""Hostile values the input fuzzers draw from (options, JSON fields, obstacles)."""


@dataclasses.dataclass
class InputReport:
    """Counts of one input fuzz run: inputs accepted, refused with an ImipathError, failures."""

    target: str
    cases: int = 0
    accepted: int = 0
    refused: int = 0
    failures: list[dict[str, Any]] = dataclasses.field(default_factory=list)

    def line(self) -> str:
        """One line of counts."""
        return (
            f"{self.target}: {self.cases} cases, {self.accepted} accepted, {self.refused} refused "
            f"with an ImipathError, {len(self.failures)} failures"
        )


def _judge(report: InputReport, case: dict[str, Any], run: Callable[[], str | None]) -> None:
    """Run one case: ``run`` returns why an accepted input gave a bad result (None: fine); an
    ImipathError is a refusal; any other exception, or a numpy warning, is a failure."""
    import warnings

    report.cases += 1
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            why = run()
    except ImipathError:
        report.refused += 1
        return
    except Exception as exc:  # noqa: BLE001 - any other exception is what we hunt for
        if isinstance(exc.__cause__ or exc.__context__, KeyboardInterrupt):
            raise KeyboardInterrupt from exc
        report.failures.append({**case, "error": f"{type(exc).__name__}: {str(exc)[:300]}"})
        return
    report.accepted += 1
    if why is not None:
        report.failures.append({**case, "error": why})


def draw_spec(rng: np.random.Generator) -> str:
    """A planner spec: a registered name (sometimes misspelt), then zero to two ``@key=value``
    with the planner's own keys (sometimes unknown ones) and hostile values."""
    from imipath.planners import planner_options

    name = str(rng.choice(available_planners()))
    keys = sorted(planner_options(name) or {}) or ["fov"]
    parts = [name if rng.random() > 0.05 else name[:-1] + "_"]
    for _ in range(int(rng.integers(0, 3))):
        key = str(rng.choice(keys)) if rng.random() > 0.1 else "no_such_option"
        pool = HOSTILE_NUMBERS if rng.random() < 0.7 else HOSTILE_TEXT
        parts.append(f"{key}={rng.choice(pool)}")
    return "@".join(parts)


def fuzz_specs(seed: int, count: int) -> InputReport:
    """``count`` drawn specs: each is refused with an ImipathError, or plans a 5x5 map to a
    legal result without a numpy warning."""
    report = InputReport("specs")
    grid = np.zeros((5, 5), dtype=bool)
    query = Query("corners", (0, 0), (4, 4), True)
    for child in np.random.SeedSequence(seed).spawn(count):
        rng = np.random.default_rng(child)
        spec = draw_spec(rng)

        def run(spec: str = spec, rng: np.random.Generator = rng) -> str | None:
            planner = make_planner(spec)
            if not hasattr(planner, "plan"):
                return None
            result = planner.plan(grid, query.start, query.goal, rng=rng)
            cc = bool(getattr(planner, "corner_cutting", False))
            return check_result(
                grid, query, result, corner_cutting=cc, reachable=True, complete=False
            )

        _judge(report, {"spec": spec[:300]}, run)
    return report


def mutate_scene(data: dict[str, Any], rng: np.random.Generator) -> str:
    """The text of a scene file with one hostile change: a field replaced or removed, an
    obstacle swapped for a hostile one, deep nesting, or the text cut or spoilt."""
    data = json.loads(json.dumps(data))
    kind = int(rng.integers(6))
    if kind == 0:
        data[str(rng.choice(sorted(data)))] = HOSTILE_JSON[int(rng.integers(len(HOSTILE_JSON)))]
    elif kind == 1:
        del data[str(rng.choice(sorted(data)))]
    elif kind == 2:
        data["obstacles"] = [OBSTACLE_EDITS[int(rng.integers(len(OBSTACLE_EDITS)))]]
    elif kind == 3:
        depth = int(rng.choice([10, 1000, 100_000]))
        return json.dumps(data).replace('"map": [', '"map": ' + "[" * depth, 1)
    text = json.dumps(data)
    if kind == 4:
        return text[: int(rng.integers(len(text)))]
    if kind == 5:
        at = int(rng.integers(len(text)))
        return text[:at] + str(rng.choice(["\udcff", "\x00", "}", "NaN", "\ufeff"])) + text[at:]
    return text


def fuzz_scenes(seed: int, count: int, scene: Path) -> InputReport:
    """``count`` spoilt copies of ``scene``: each is refused with a SceneError (an
    ImipathError), or read to a scene that writes back and reads again to itself."""
    import tempfile

    from imipath.grid.scene import read_scene, scene_to_dict, write_scene

    report = InputReport("scenes")
    data = json.loads(scene.read_text())
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "scene.json"
        for child in np.random.SeedSequence(seed).spawn(count):
            text = mutate_scene(data, np.random.default_rng(child))
            path.write_bytes(text.encode("utf-8", "surrogateescape"))

            def run() -> str | None:
                read = scene_to_dict(read_scene(path))
                again = read_scene(write_scene(Path(folder) / "again.json", read_scene(path)))
                same = scene_to_dict(again) == read
                return None if same else "a scene written back reads differently"

            _judge(report, {"scene": text[:300]}, run)
    return report


def mutate_bench(folder: Path, rng: np.random.Generator) -> str:
    """Spoil one file of a finished bench folder; returns what was done."""
    name = str(rng.choice(["instances.csv", "instances.csv", "config.json"]))
    path = folder / name
    data = path.read_bytes()
    lines = data.split(b"\n")
    kind = int(rng.integers(6))
    if kind == 0:
        data = data[: int(rng.integers(len(data)))]
    elif kind == 1:
        at = int(rng.integers(len(data) + 1))
        noise = bytes(rng.integers(0, 256, int(rng.integers(1, 8)), dtype=np.uint8))
        data = data[:at] + noise + data[at:]
    elif kind == 2 and len(lines) > 2:
        data = b"\n".join([*lines[:2], lines[1], *lines[2:]])
    elif kind == 3 and len(lines) > 1:
        cells = lines[1].split(b",")
        value = rng.choice([*HOSTILE_NUMBERS[:8], "", "large", "solved", "x" * 300])
        cells[int(rng.integers(len(cells)))] = str(value).encode()
        data = b"\n".join([lines[0], b",".join(cells), *lines[2:]])
    elif kind == 4:
        data = b"\xef\xbb\xbf" + data
    else:
        data = b""
    path.write_bytes(data)
    return f"{name}: edit {kind}"


def fuzz_bench(seed: int, count: int, folder: Path) -> InputReport:
    """``count`` spoilt copies of a finished one-row bench folder, each resumed: refused with
    an ImipathError and every file left as it was, or resumed to a folder whose rows read
    back."""
    import shutil

    from imipath.evaluation.builders import load_suite
    from imipath.evaluation.runner import read_instances, run_bench

    report = InputReport("bench")
    suite = load_suite("small").head(1)
    pristine = folder / "pristine"
    run_bench(suite, ["astar_global"], pristine)
    for i, child in enumerate(np.random.SeedSequence(seed).spawn(count)):
        run_dir = folder / f"run{i}"
        shutil.copytree(pristine, run_dir)
        edit = mutate_bench(run_dir, np.random.default_rng(child))
        before = {p.name: p.read_bytes() for p in run_dir.iterdir()}

        def run(run_dir: Path = run_dir, before: dict[str, bytes] = before) -> str | None:
            try:
                run_bench(suite, ["astar_global"], run_dir)
            except ImipathError:
                if {p.name: p.read_bytes() for p in run_dir.iterdir()} != before:
                    return "a refused resume changed the folder"
                raise
            rows = read_instances(run_dir / "instances.csv", suite="small")
            return None if len(rows) == 1 else f"{len(rows)} rows after the resume"

        _judge(report, {"bench": edit}, run)
    return report


INPUT_TARGETS = ("specs", "scenes", "bench")
"""What ``--target`` fuzzes besides maps."""

SCENE = Path(__file__).resolve().parents[1] / "examples" / "scenes" / "crossing.json"
"""The scene the scene fuzzer spoils."""


def fuzz_inputs(target: str, seed: int, count: int) -> InputReport:
    """``count`` hostile inputs of ``target`` (one of :data:`INPUT_TARGETS`)."""
    import tempfile

    if target == "specs":
        return fuzz_specs(seed, count)
    if target == "scenes":
        return fuzz_scenes(seed, count, SCENE)
    with tempfile.TemporaryDirectory() as folder:
        return fuzz_bench(seed, count, Path(folder))


def _plain(value: Any) -> Any:
    """numpy scalars as Python numbers (JSON), anything else as its repr."""
    return value.item() if isinstance(value, np.generic) else repr(value)


def _write(report: Report, out: Path | None) -> None:
    if out is not None:
        with atomic_write(out) as fh:
            json.dump(report.to_dict(), fh, indent=1, default=_plain)
            fh.write("\n")


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=0, help="seed of the run (default 0)")
    parser.add_argument("--count", type=int, default=100, help="maps to run (default 100)")
    parser.add_argument("--start", type=int, default=0, help="index of the first map (default 0)")
    parser.add_argument("--sizes", default="5:64", metavar="LOW:HIGH", help="map sides (5:64)")
    parser.add_argument("--planners", metavar="A,B,...", help="default: every registered one")
    parser.add_argument("--out", type=Path, help="write the JSON report here")
    parser.add_argument("--flush", type=int, default=25, help="rewrite --out every N maps (25)")
    parser.add_argument(
        "--target",
        choices=("maps", *INPUT_TARGETS),
        default="maps",
        help="maps (default: planners on random maps), or hostile inputs: planner specs, scene "
        "files, bench folders (--count cases)",
    )
    args = parser.parse_args(argv)
    if args.target != "maps":
        inputs = fuzz_inputs(args.target, args.seed, args.count)
        print(inputs.line())
        for failure in inputs.failures[:20]:
            print(json.dumps(failure, default=_plain))
        return 0 if not inputs.failures else 1
    low, high = (int(v) for v in args.sizes.split(":"))
    if not 5 <= low <= high or args.seed < 0 or args.count < 1:
        parser.error("need 5 <= LOW <= HIGH, --seed >= 0 and --count >= 1")
    planners = args.planners.split(",") if args.planners else None

    def on_map(report: Report) -> None:
        if report.maps % args.flush == 0:
            _write(report, args.out)
            print(report.line(), file=sys.stderr, flush=True)

    signal.signal(signal.SIGTERM, _interrupt)  # `kill PID` stops a background run cleanly
    report = Report(seed=args.seed, sizes=(low, high))
    try:
        fuzz(
            args.seed,
            args.count,
            sizes=(low, high),
            planners=planners,
            start=args.start,
            on_map=on_map,
            report=report,
        )
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
    _write(report, args.out)
    print(report.line())
    for failure in report.failures[:20]:
        print(json.dumps(failure, default=_plain))
    return 0 if not report.failures else 1


if __name__ == "__main__":
    sys.exit(main())
