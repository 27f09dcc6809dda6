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
from imipath.files import atomic_write
from imipath.grid.scene import Scene, scene_from_dict, scene_to_dict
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
    log = Path(out) / "instances.jsonl" if out is not None else None
    done: dict[tuple[str, int], dict[str, Any]] = {}
    if log is not None:
        log.parent.mkdir(parents=True, exist_ok=True)
        if restart:
            log.unlink(missing_ok=True)
        elif log.is_file():
            for line in log.read_text().splitlines():
                try:
                    row = json.loads(line)
                except ValueError:
                    continue  # a line cut short by an interruption
                done[(row["planner"], row["index"])] = row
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


def _fmt(value: float, digits: int = 3) -> str:
    return "-" if isinstance(value, float) and math.isnan(value) else f"{value:.{digits}f}"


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
    """``out/NAME.json`` and ``out/NAME.md`` of a summary, atomically."""
    with atomic_write(Path(out) / f"{name}.json", "w") as fh:
        json.dump(list(summary), fh, indent=1, allow_nan=True)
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
