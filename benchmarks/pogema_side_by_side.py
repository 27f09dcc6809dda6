"""POGEMA's ``AStarAgent`` against imipath's planners at ``connectivity=4``, on the same episodes,
played by POGEMA's engine (docs/pogema.md).

Every policy plays every episode (paired): POGEMA's random grids (density 0.3, its own start and
target) and mazes of our ``mazes`` family handed to POGEMA as ``map=`` (corridors about 3 cells
wide: ``side // 4`` maze cells per axis), single agent at sides 16, 32 and 64; and POGEMA's random
32x32 grids with 8, 16, 32 and 64 agents. The view is POGEMA's ``obs_radius=5`` (11x11); agents
stay on their targets (``on_target="nothing"``, so POGEMA reports SoC and makespan); the step
budget is 8 steps per cell of the side on random grids, 16 in mazes, 256 with many agents. The
baseline is ``pogema.BatchAStarAgent`` (one untouched ``AStarAgent`` per agent). Time is the
seconds spent in ``act`` per agent-step, after one warm-up episode per policy and process.

Run it in POGEMA's own environment (docs/pogema.md), one thread per process::

    OMP_NUM_THREADS=1 python benchmarks/pogema_side_by_side.py --out bench-out/pogema \\
        --workers 2 --svg docs/images/pogema_episode.svg

It writes ``rows.csv`` (one row per episode and policy) and ``summary.md`` (the tables of
docs/pogema.md) into ``--out`` and prints the summary.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
from collections import defaultdict
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from requires import require

require("pogema")

from pogema import (  # noqa: E402
    AnimationConfig,
    AnimationMonitor,
    BatchAStarAgent,
    GridConfig,
    pogema_v0,
)
from scipy.stats import wilcoxon  # noqa: E402

from imipath.integrations.pogema import (  # noqa: E402
    ImipathPolicy,
    episode_options,
    map_config,
    maze_query,
    play,
)

BASELINE = "AStarAgent"
PLANNERS = (
    "astar_local",
    "astar_replan",
    "dstar_lite",
    "imipath_astar_local_plus",
)
"""imipath planners compared (each at connectivity=4, the view of POGEMA)."""
MANY = ("astar_local", "astar_replan", "dstar_lite")
"""Planners of the many-agent episodes (the occupancy planner's forward pass per agent and
refresh is too slow for 64 agents here)."""
SIDES = (16, 32, 64)
AGENTS = (8, 16, 32, 64)
MANY_SIDE = 32
FIELDS = ("kind", "size", "agents", "seed", "policy", "ISR", "CSR", "SoC", "makespan", "steps")
FIELDS_T = (*FIELDS, "act_s")


def episode_config(kind: str, size: int, agents: int, seed: int) -> GridConfig:
    """The episode ``(kind, size, agents, seed)``: a :func:`maze_query` map from
    ``default_rng(seed)`` (budget 16 steps per cell of the side), or POGEMA's random grid with
    that seed (budget 8 per cell single agent, 256 with many)."""
    if kind == "maze":
        grid, start, goal = maze_query(size, np.random.default_rng(seed))
        return map_config(grid, [start], [goal], 16 * size)
    steps = 8 * size if agents == 1 else 256
    return GridConfig(
        size=size, density=0.3, num_agents=agents, seed=seed, **episode_options(steps)
    )


def policy(name: str, cfg: GridConfig) -> Any:
    """POGEMA's baseline or an imipath planner as a policy."""
    return BatchAStarAgent() if name == BASELINE else ImipathPolicy(cfg, name)


_WARM: set[str] = set()


def run_one(task: tuple[str, int, int, int, str]) -> dict[str, Any]:
    """Play one episode with one policy (after a warm-up episode of that policy in this
    process)."""
    kind, size, agents, seed, name = task
    if name not in _WARM:
        warm = episode_config("random", 16, 1, 10_000)
        play(pogema_v0(warm), policy(name, warm))
        _WARM.add(name)
    cfg = episode_config(kind, size, agents, seed)
    metrics = play(pogema_v0(cfg), policy(name, cfg))
    row: dict[str, Any] = {"kind": kind, "size": size, "agents": agents, "seed": seed}
    row["policy"] = name
    row.update({k: metrics[k] for k in FIELDS_T[5:]})
    return row


def tasks(
    episodes: int,
    many_episodes: int,
    *,
    kinds: tuple[str, ...] = ("random", "maze"),
    sides: tuple[int, ...] = SIDES,
    agents: tuple[int, ...] = AGENTS,
    planners: tuple[str, ...] = PLANNERS,
    many: tuple[str, ...] = MANY,
) -> list[tuple[str, int, int, int, str]]:
    """Every (episode, policy) pair, the baseline included."""
    out = []
    for kind in kinds:
        for size in sides:
            for seed in range(episodes):
                out += [(kind, size, 1, seed, p) for p in (BASELINE, *planners)]
    for n in agents:
        for seed in range(many_episodes):
            out += [("random", MANY_SIDE, n, seed, p) for p in (BASELINE, *many)]
    return out


def summarise(rows: list[dict[str, Any]]) -> str:
    """The markdown tables: per block and policy ISR, CSR, SoC, the paired SoC ratio to the
    baseline, solved-where-it-solved, time per agent-step and speed-up; then the paired tests."""
    blocks: dict[tuple[str, int, int], dict[str, dict[int, dict[str, Any]]]] = defaultdict(
        lambda: defaultdict(dict)
    )
    for r in rows:
        blocks[(r["kind"], int(r["size"]), int(r["agents"]))][r["policy"]][int(r["seed"])] = r
    lines = [
        "| episodes | policy | n | ISR | CSR | mean SoC | SoC / AStarAgent (both CSR=1) "
        "| solves all it solves | µs per agent-step | speed-up |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    tests = []
    for (kind, size, agents), by_policy in sorted(blocks.items()):
        base = by_policy[BASELINE]
        base_time = _per_step(base.values())
        label = f"{kind} {size}x{size}, {agents} agent{'s' if agents > 1 else ''}"
        for name in (BASELINE, *PLANNERS):
            mine = by_policy.get(name)
            if not mine:
                continue
            both = [s for s in mine if mine[s]["CSR"] == 1 and base[s]["CSR"] == 1]
            ratio = sum(mine[s]["SoC"] for s in both) / max(sum(base[s]["SoC"] for s in both), 1)
            covered = sum(1 for s in base if base[s]["CSR"] == 1 and mine[s]["CSR"] == 1)
            solved_base = sum(1 for s in base if base[s]["CSR"] == 1)
            t = _per_step(mine.values())
            lines.append(
                f"| {label} | {name} | {len(mine)} | {_mean(mine, 'ISR'):.3f} "
                f"| {_mean(mine, 'CSR'):.3f} | {_mean(mine, 'SoC'):.1f} | {ratio:.4f} "
                f"| {covered}/{solved_base} | {1e6 * t:.0f} | {base_time / t:.1f}x |"
            )
            if name != BASELINE and both:
                tests.append(_paired(label, name, [mine[s]["SoC"] for s in both],
                                     [base[s]["SoC"] for s in both]))  # fmt: skip
    lines += [
        "",
        "Paired SoC against AStarAgent on the episodes both complete (wins = shorter; "
        "two-sided Wilcoxon signed-rank, ties dropped):",
        "",
        "| episodes | policy | pairs | wins / ties / losses | mean SoC difference | p |",
        "|---|---|---|---|---|---|",
        *tests,
    ]
    return "\n".join(lines) + "\n"


def _mean(rows: dict[int, dict[str, Any]], key: str) -> float:
    return float(np.mean([r[key] for r in rows.values()]))


def _per_step(rows: Any) -> float:
    """Seconds in ``act`` per agent-step, over all the rows' episodes."""
    rows = list(rows)
    return sum(r["act_s"] for r in rows) / sum(r["steps"] * r["agents"] for r in rows)


def _paired(label: str, name: str, mine: list[float], base: list[float]) -> str:
    diff = np.asarray(mine) - np.asarray(base)
    wins, ties, losses = int((diff < 0).sum()), int((diff == 0).sum()), int((diff > 0).sum())
    p = wilcoxon(diff[diff != 0]).pvalue if wins + losses else math.nan
    return (
        f"| {label} | {name} | {len(diff)} | {wins} / {ties} / {losses} "
        f"| {diff.mean():+.2f} | {p:.3g} |"
    )


def write_svg(path: Path) -> None:
    """One episode of ``astar_local`` with 8 agents on a POGEMA random 32x32 grid, drawn by
    POGEMA's own ``AnimationMonitor``."""
    cfg = episode_config("random", 32, 8, 0)
    env = AnimationMonitor(pogema_v0(cfg), AnimationConfig(save_every_idx_episode=None))
    play(env, ImipathPolicy(cfg, "astar_local"))
    path.parent.mkdir(parents=True, exist_ok=True)
    env.save_animation(str(path))


def _names(text: str) -> tuple[str, ...]:
    return tuple(t for t in text.split(",") if t)


def main() -> None:
    """Parse the command line, run every pair, write the rows and the summary."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, required=True, help="output folder")
    p.add_argument("--episodes", type=int, default=30, help="single-agent episodes per block")
    p.add_argument("--many-episodes", type=int, default=5, help="episodes per agent count")
    p.add_argument("--workers", type=int, default=1, help="processes")
    p.add_argument("--svg", type=Path, default=None, help="also write one episode's SVG here")
    p.add_argument("--kinds", default="random,maze", help="single-agent map kinds")
    p.add_argument("--sides", default=",".join(map(str, SIDES)), help="single-agent sides")
    p.add_argument("--agents", default=",".join(map(str, AGENTS)), help="many-agent counts")
    p.add_argument("--planners", default=",".join(PLANNERS), help="single-agent planners")
    p.add_argument("--many-planners", default=",".join(MANY), help="many-agent planners")
    args = p.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    todo = tasks(
        args.episodes,
        args.many_episodes,
        kinds=_names(args.kinds),
        sides=tuple(map(int, _names(args.sides))),
        agents=tuple(map(int, _names(args.agents))),
        planners=_names(args.planners),
        many=_names(args.many_planners),
    )
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    if args.workers > 1:
        with ProcessPoolExecutor(args.workers) as pool:
            rows = list(pool.map(run_one, todo, chunksize=4))
    else:
        rows = [run_one(t) for t in todo]
    with open(args.out / "rows.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=FIELDS_T)
        writer.writeheader()
        writer.writerows(rows)
    summary = summarise(rows)
    (args.out / "summary.md").write_text(summary)
    print(summary, end="")
    if args.svg is not None:
        write_svg(args.svg)
        print(f"wrote {args.svg}")


if __name__ == "__main__":
    main()
