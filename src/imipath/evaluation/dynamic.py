"""Benchmarks of dynamic scenes: the ``dynamic`` suite, the paper's three scenarios, Table 4.

- **The suite** ``dynamic`` (version :data:`DYNAMIC_SUITE_VERSION`): 100 scenes on 30x30 maps
  (random obstacles, forest), 2 to 10 moving obstacles each (straight patrols, rectangular
  patrol loops and seeded random walks, drawn evenly), start and goal at octile distance >= 15.
  Scene ``i`` draws from child ``i`` of ``SeedSequence([EVAL_SEED_TAG, 40])`` (the held-out seed
  rule of :mod:`imipath.evaluation.suites`) until the oracle solves it, so every scene is
  solvable with full knowledge. Stored as ``suite_data/dynamic.json`` (the scenes in the scene
  format, random walks by seed, with the manifest and a sha256 of the scenes);
  ``scripts/build_dynamic_suite.py`` rebuilds it and a test checks it equals a fresh build.
- **The scenarios** (``suite_data/scenes/``, the same files as ``examples/scenes/``):
  ``congestion_low`` and ``congestion_high`` (one task on an 11x11 map, one and four moving
  obstacles: the paper's Fig. 6(a), (b)) and ``crossing`` (a patrol crosses the agent's one-cell
  corridor as it arrives: the plan of a static assumption meets the obstacle, waiting is
  needed; Fig. 6(c), (d)).

Per planner and scene a row holds the status, collisions (0 or 1: a collision ends the episode),
APL (geometric length, waits add 0), time steps, waits, explored nodes (expansions), the
planning time of the episode and per executed step. :func:`summarize_dynamic` gives SR, the
collision count, APL mean and SD over solved scenes, APL paired with the oracle on the scenes
both solve (ratio of the means), time per step, time per scene and explored nodes.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import time
from collections.abc import Callable, Sequence
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from imipath.data.dynamic import SceneConfig, solvable_scenes
from imipath.errors import ConfigError, MapFormatError
from imipath.evaluation.experiments import paper_results
from imipath.evaluation.suites import EVAL_SEED_TAG, SUITE_SIZE
from imipath.files import atomic_write, folder_lock
from imipath.grid.scene import Scene, scene_from_dict, scene_to_dict
from imipath.options import short_repr
from imipath.planners import make_planner
from imipath.planners.base import warm_up
from imipath.planners.dynamic.episode import SpaceTimeOracle
from imipath.planners.dynamic.planners import DynamicOnlinePlanner, scene_planner_spec

DYNAMIC_SUITE = "dynamic"
DYNAMIC_SUITE_VERSION = 1
DYNAMIC_SUITE_INDEX = 40
"""Name, version and evaluation seed index of the dynamic suite."""

SUITE_CONFIG = SceneConfig(size=30, families=("random_obstacles", "forest"))
"""How the suite's scenes are drawn (2 to 10 obstacles, start-goal >= 15 cells apart)."""

SUITE_DESCRIPTION = (
    f"{SUITE_SIZE} scenes, {SUITE_CONFIG.size}x{SUITE_CONFIG.size}, "
    f"{SUITE_CONFIG.obstacles[0]}-{SUITE_CONFIG.obstacles[1]} moving obstacles (docs/dynamic.md)"
)
"""One line for ``imipath bench --list``."""

SCENARIOS: tuple[tuple[str, str], ...] = (
    ("Scenario1", "congestion_low"),
    ("Scenario2", "congestion_high"),
    ("Scenario3", "crossing"),
)
"""Table 4's rows: the paper's label and the shipped scene file's stem."""

ORACLE = "dynamic_oracle"
TABLE4_PLANNERS: tuple[str, ...] = (
    "dynamic_imipath_astar_local",
    "dynamic_imipath_astar_local@model=uniform",
    "dynamic_astar_local",
    "dynamic_dstar_lite",
    "dynamic_stapnet",
    ORACLE,
)
"""The planners of Table 4, ImiPath first, the oracle (full knowledge) last. The second row is
ImiPath's search, escape rule and prediction with a uniform prior (the prior term is then 0):
the like-for-like baseline of the prior, beyond the paper."""

PAPER_NAMES = {"dynamic_imipath_astar_local": "ImiPath"}
"""Our planner -> the paper's method name in Table 4 (only ImiPath has published numbers)."""


def _data() -> Path:
    return Path(str(resources.files("imipath.evaluation").joinpath("suite_data")))


def scenes_checksum(scenes: Sequence[Scene]) -> str:
    """sha256 of the scenes' canonical JSON (sorted keys, no spaces)."""
    text = json.dumps([scene_to_dict(s) for s in scenes], sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def build_dynamic_suite(n: int = SUITE_SIZE) -> list[Scene]:
    """The first ``n`` scenes of the suite, freshly drawn (scene ``i`` whatever ``n``)."""
    pairs = solvable_scenes(SUITE_CONFIG, [EVAL_SEED_TAG, DYNAMIC_SUITE_INDEX], n)
    return [scene for scene, _ in pairs]


def write_dynamic_suite(folder: str | os.PathLike[str], scenes: Sequence[Scene]) -> Path:
    """Write ``dynamic.json`` (manifest + scenes) into ``folder``, atomically."""
    manifest = {
        "name": DYNAMIC_SUITE,
        "version": DYNAMIC_SUITE_VERSION,
        "n": len(scenes),
        "seed": [EVAL_SEED_TAG, DYNAMIC_SUITE_INDEX],
        "config": {
            "size": SUITE_CONFIG.size,
            "families": list(SUITE_CONFIG.families),
            "obstacles": list(SUITE_CONFIG.obstacles),
            "min_distance": SUITE_CONFIG.min_distance,
        },
        "checksum": scenes_checksum(scenes),
    }
    path = Path(folder) / f"{DYNAMIC_SUITE}.json"
    body = ",\n".join(json.dumps(scene_to_dict(s), separators=(",", ":")) for s in scenes)
    with atomic_write(path, "w") as fh:
        fh.write(f'{{"manifest": {json.dumps(manifest, indent=1)},\n"scenes": [\n{body}\n]}}\n')
    return path


def load_dynamic_suite(path: str | os.PathLike[str] | None = None) -> list[Scene]:
    """The stored suite's scenes, checked against its manifest.

    Raises:
        MapFormatError: a missing, corrupt or modified suite file.
    """
    p = Path(path) if path is not None else _data() / f"{DYNAMIC_SUITE}.json"
    try:
        data = json.loads(p.read_text())
        manifest = data["manifest"]
        scenes = [scene_from_dict(s, source=f"{p} scene {i}") for i, s in enumerate(data["scenes"])]
    except (OSError, ValueError, KeyError, TypeError, RecursionError) as exc:
        raise MapFormatError(f"{p}: not a dynamic suite file ({exc})") from None
    if manifest.get("version") != DYNAMIC_SUITE_VERSION:
        raise MapFormatError(f"{p}: suite version {manifest.get('version')!r}, expected 1")
    if scenes_checksum(scenes) != manifest.get("checksum"):
        raise MapFormatError(f"{p}: the scenes do not match the manifest's checksum")
    return scenes


def scenario_scenes() -> list[tuple[str, Scene]]:
    """Table 4's scenarios, ``(paper label, scene)``, from the package data."""
    from imipath.grid.scene import read_scene

    folder = _data() / "scenes"
    return [(label, read_scene(folder / f"{stem}.json")) for label, stem in SCENARIOS]


def _row(scene: Scene, index: int, planner: Any, rng_seed: int) -> dict[str, Any]:
    res = planner.plan_scene(scene, rng=rng_seed)
    steps = max(res.steps, 1)
    plan_time = float(res.info.get("plan_time_s", res.time_s))
    return {
        "scene": scene.name,
        "index": index,
        "planner": res.planner,
        "status": res.status.value,
        "solved": res.solved,
        "collisions": int(res.info.get("collisions", 0)),
        "kind": res.info.get("kind", ""),
        "apl": res.length,
        "steps": res.steps,
        "waits": int(res.info.get("waits", 0)),
        "explored": res.expansions,
        "time_s": plan_time,
        "time_per_step_s": plan_time / steps,
    }


def run_dynamic(
    scenes: Sequence[Scene],
    planners: Sequence[str],
    out: str | os.PathLike[str] | None = None,
    *,
    restart: bool = False,
    on_row: Callable[[dict[str, Any]], None] | None = None,
) -> list[dict[str, Any]]:
    """Run every planner on every scene; rows in planner-then-scene order.

    With ``out``, rows are appended to ``out/instances.jsonl`` as they finish and a rerun keeps
    the rows already there (``restart`` discards them).

    Raises:
        ConfigError: an unknown planner, or one that is not a dynamic planner.
    """
    specs = [scene_planner_spec(p) for p in planners]
    made = {s: make_planner(s) for s in specs}
    for spec, planner in made.items():
        if not isinstance(planner, DynamicOnlinePlanner | SpaceTimeOracle):
            raise ConfigError(f"{spec} is not a planner of dynamic scenes")
    if out is None:
        return _run_rows(scenes, made, None, {}, on_row)
    log = Path(out) / "instances.jsonl"
    with folder_lock(out):
        if restart:
            log.unlink(missing_ok=True)
        done = read_rows(log, scenes, specs)
        _drop_torn_line(log)
        return _run_rows(scenes, made, log, done, on_row)


def _drop_torn_line(log: Path) -> None:
    """Cut a last line that lacks its newline (a run interrupted mid-write) off the log."""
    data = log.read_bytes() if log.is_file() else b""
    if data and not data.endswith(b"\n"):
        with atomic_write(log, "wb") as fh:
            fh.write(data[: data.rfind(b"\n") + 1])


ROW_TYPES: dict[str, type | tuple[type, ...]] = {
    "scene": str,
    "index": int,
    "planner": str,
    "status": str,
    "solved": bool,
    "collisions": int,
    "kind": str,
    "apl": (int, float),
    "steps": int,
    "waits": int,
    "explored": int,
    "time_s": (int, float),
    "time_per_step_s": (int, float),
}
"""The fields of an ``instances.jsonl`` row and their JSON types."""


def read_rows(
    log: Path, scenes: Sequence[Scene], planners: Sequence[str]
) -> dict[tuple[str, int], dict[str, Any]]:
    """The rows of ``instances.jsonl`` a resume can trust, by (planner, scene index).

    A last line without its newline (a run interrupted mid-write) is dropped.

    Raises:
        ConfigError: a line that is not UTF-8 or not a JSON object, a field missing or of the
            wrong type, a negative count or time, a scene or planner this run does not have, or
            a row written twice; the message ends with the fix.
    """
    if not log.is_file():
        return {}
    fix = f"delete {log.parent} or pass a new --out (or --restart to discard its rows)"
    try:
        lines = log.read_bytes().decode("utf-8").split("\n")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{log}: byte {exc.start} is not UTF-8 text; {fix}") from None
    done: dict[tuple[str, int], dict[str, Any]] = {}
    for number, line in enumerate(lines[:-1], start=1):  # lines[-1]: "" or a torn last line
        where = f"{log} line {number}"
        problem = _row_problem(line, scenes, planners)
        if problem:
            raise ConfigError(f"{where}: {problem}; {fix}")
        row = json.loads(line)
        key = (row["planner"], row["index"])
        if key in done:
            raise ConfigError(f"{where} repeats an earlier row; {fix}")
        done[key] = row
    return done


def _row_problem(line: str, scenes: Sequence[Scene], planners: Sequence[str]) -> str:
    """What makes one line of ``instances.jsonl`` untrustworthy (``""``: nothing)."""
    try:
        row = json.loads(line)
    except (ValueError, RecursionError):
        return "not JSON"
    if not isinstance(row, dict) or set(row) != set(ROW_TYPES):
        return f"not a row: the fields must be {', '.join(ROW_TYPES)}"
    for key, kind in ROW_TYPES.items():
        value = row[key]
        if isinstance(value, bool) is not (kind is bool) or not isinstance(value, kind):
            return f"{key} {short_repr(value)} is of the wrong type"
        if isinstance(value, int | float) and not 0 <= value < math.inf:
            return f"{key} {short_repr(value)} is not a finite number >= 0"
    if row["planner"] not in planners:
        return f"planner {short_repr(row['planner'])} is not run here"
    if row["index"] >= len(scenes) or scenes[row["index"]].name != row["scene"]:
        return f"scene {short_repr(row['scene'])} #{row['index']} is not in this suite"
    return ""


def _run_rows(
    scenes: Sequence[Scene],
    made: dict[str, Any],
    log: Path | None,
    done: dict[tuple[str, int], dict[str, Any]],
    on_row: Callable[[dict[str, Any]], None] | None,
) -> list[dict[str, Any]]:
    rows = []
    for spec, planner in made.items():
        warm_up(planner)
        for i, scene in enumerate(scenes):
            row = done.get((spec, i))
            if row is None:
                row = _row(scene, i, planner, i)
                if log is not None:
                    with open(log, "a") as fh:
                        fh.write(json.dumps(row) + "\n")
            if on_row is not None:
                on_row(row)
            rows.append(row)
    return rows


def _mean(values: Sequence[float]) -> float:
    return float(np.mean(values)) if len(values) else math.nan


def summarize_dynamic(
    rows: Sequence[dict[str, Any]], reference: str = ORACLE
) -> list[dict[str, Any]]:
    """One summary per planner (first-seen order); APL paired with ``reference`` when present."""
    by: dict[str, list[dict[str, Any]]] = {}
    for r in rows:
        by.setdefault(r["planner"], []).append(r)
    ref = {r["index"]: r for r in by.get(reference, []) if r["solved"]}
    out = []
    for name, rs in by.items():
        solved = [r for r in rs if r["solved"]]
        both = [r for r in solved if r["index"] in ref]
        apl = [r["apl"] for r in solved]
        steps = sum(max(r["steps"], 1) for r in rs)
        out.append(
            {
                "planner": name,
                "n": len(rs),
                "sr_pct": 100.0 * len(solved) / len(rs),
                "collisions": sum(r["collisions"] for r in rs),
                "apl_mean": _mean(apl),
                "apl_sd": float(np.std(apl, ddof=1)) if len(apl) > 1 else math.nan,
                "paired": len(both),
                "apl_ratio": _mean([r["apl"] for r in both])
                / _mean([ref[r["index"]]["apl"] for r in both])
                if both
                else math.nan,
                "waits_mean": _mean([r["waits"] for r in rs]),
                "time_per_step_ms": 1e3 * sum(r["time_s"] for r in rs) / steps,
                "time_s": _mean([r["time_s"] for r in rs]),
                "explored_mean": _mean([r["explored"] for r in rs]),
            }
        )
    return out


def _is_nan(value: object) -> bool:
    return isinstance(value, float) and math.isnan(value)


def _fmt(value: float, digits: int = 3) -> str:
    return "-" if _is_nan(value) else f"{value:.{digits}f}"


def summary_markdown(summary: Sequence[dict[str, Any]], title: str = "") -> str:
    """A markdown table of :func:`summarize_dynamic` rows."""
    head = (
        "| Planner | n | SR(%) | Collisions | APL ± SD | APL / oracle (paired n) | Waits | "
        "Time/step (ms) | Time(s) | Explored |\n|---|---|---|---|---|---|---|---|---|---|\n"
    )
    lines = [
        f"| {s['planner']} | {s['n']} | {s['sr_pct']:.0f} | {s['collisions']} | "
        f"{_fmt(s['apl_mean'])} ± {_fmt(s['apl_sd'])} | {_fmt(s['apl_ratio'])} ({s['paired']}) | "
        f"{_fmt(s['waits_mean'], 1)} | {_fmt(s['time_per_step_ms'], 3)} | {s['time_s']:.2e} | "
        f"{_fmt(s['explored_mean'], 1)} |"
        for s in summary
    ]
    return (f"{title}\n\n" if title else "") + head + "\n".join(lines) + "\n"


def write_rows(out: str | os.PathLike[str], name: str, summary: Sequence[dict[str, Any]]) -> None:
    """``out/NAME.json`` (a value that is not a number, NaN, as ``null``) and ``out/NAME.md`` of
    a summary, atomically."""
    rows = [{k: None if _is_nan(v) else v for k, v in row.items()} for row in summary]
    with atomic_write(Path(out) / f"{name}.json", "w") as fh:
        json.dump(rows, fh, indent=1, allow_nan=False)
    with atomic_write(Path(out) / f"{name}.md", "w") as fh:
        fh.write(summary_markdown(summary))


def table4_markdown(per_scenario: dict[str, list[dict[str, Any]]]) -> str:
    """Table 4: per scenario and planner our APL, time, SR, explored nodes, collisions, with the
    paper's numbers beside ImiPath's."""
    paper = paper_results()
    lines = [
        "| Scenario | Planner | APL | Time(s) | SR(%) | Explored | Collisions | Waits | "
        "paper APL | paper Time(s) | paper SR(%) | paper Explored |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label, summary in per_scenario.items():
        for s in summary:
            # the paper's numbers stand beside its own rule only, not beside a variant of it
            p = paper.get(("tab:dynamic", label, PAPER_NAMES.get(s["planner"], "")))
            theirs = (
                f"{p.apl_mean:.3f} | {p.time_s:.3e} | {p.sr_pct:.0f} | {p.explored_mean:.0f}"
                if p
                else "- | - | - | -"
            )
            lines.append(
                f"| {label} | {s['planner']} | {_fmt(s['apl_mean'])} | {s['time_s']:.3e} | "
                f"{s['sr_pct']:.0f} | {_fmt(s['explored_mean'], 0)} | {s['collisions']} | "
                f"{_fmt(s['waits_mean'], 0)} | {theirs} |"
            )
    return "\n".join(lines) + "\n"


def reproduce_dynamic(
    out: str | os.PathLike[str],
    *,
    planners: Sequence[str] = TABLE4_PLANNERS,
    limit: int | None = None,
    on_row: Callable[[dict[str, Any]], None] | None = None,
) -> Path:
    """Table 4 on the three scenarios and the same planners on the ``dynamic`` suite.

    Writes ``out/table4.md`` (scenarios, next to the paper's numbers, then the suite) and the
    per-scene rows under ``out/scenarios/`` and ``out/suite/`` (resumable).
    """
    t0 = time.perf_counter()
    dest = Path(out)
    per: dict[str, list[dict[str, Any]]] = {}
    for label, scene in scenario_scenes():
        rows = run_dynamic([scene], planners, dest / "scenarios" / label, on_row=on_row)
        per[label] = summarize_dynamic(rows)
    suite = load_dynamic_suite()[:limit]
    summary = summarize_dynamic(run_dynamic(suite, planners, dest / "suite", on_row=on_row))
    write_rows(dest / "suite", "summary", summary)
    text = (
        "# Table 4: dynamic scenes\n\n"
        "The paper's three scenarios (one episode each; the paper's numbers are ImiPath's).\n\n"
        + table4_markdown(per)
        + f"\nThe `dynamic` suite (v{DYNAMIC_SUITE_VERSION}, {len(suite)} scenes, 30x30, "
        "2-10 moving obstacles):\n\n"
        + summary_markdown(summary)
        + f"\nWall time {time.perf_counter() - t0:.0f} s.\n"
    )
    page = dest / "table4.md"
    with atomic_write(page, "w") as fh:
        fh.write(text)
    return page
