"""The POGEMA adapter (:mod:`imipath.integrations.pogema`), played by POGEMA's own engine.

POGEMA pins gymnasium 0.28.1, so these tests run in its own virtual environment (``.ci/run``
builds it and sets ``IMIPATH_REQUIRE_POGEMA=1``, under which a missing POGEMA fails instead of
skipping). Elsewhere the module skips with a reason naming POGEMA (tests/conftest.py allows it).
"""

from __future__ import annotations

import csv
import os
import re
from pathlib import Path

import numpy as np
import pytest

if os.environ.get("IMIPATH_REQUIRE_POGEMA") != "1":
    pytest.importorskip(
        "pogema", reason="pogema is not installed here: it runs in its own virtual environment"
    )

from pogema import AStarAgent, BatchAStarAgent, GridConfig, pogema_v0  # noqa: E402

from imipath.cli.main import main  # noqa: E402
from imipath.errors import ConfigError  # noqa: E402
from imipath.evaluation.builders import load_suite  # noqa: E402
from imipath.evaluation.runner import read_instances, run_bench  # noqa: E402
from imipath.grid.moves import MOVES  # noqa: E402
from imipath.grid.paths import check_path  # noqa: E402
from imipath.integrations.pogema import (  # noqa: E402
    POGEMA_ACTIONS,
    STAY,
    ImipathPolicy,
    map_config,
    play,
    pogema_action,
    pogema_grid,
)
from imipath.planners import make_planner  # noqa: E402

DOC = Path(__file__).resolve().parents[1] / "docs" / "pogema.md"


def config(**kwargs: object) -> GridConfig:
    """A POMAPF episode with the view of the paper (11x11), agents staying on their targets."""
    base: dict[str, object] = {
        "size": 16,
        "density": 0.3,
        "num_agents": 1,
        "seed": 0,
        "obs_radius": 5,
        "observation_type": "POMAPF",
        "on_target": "nothing",
        "max_episode_steps": 256,
    }
    return GridConfig(**{**base, **kwargs})


def trajectory(cfg: GridConfig, policy: object) -> list[tuple[int, int]]:
    """The map cells agent 0 stands on, step by step (read from the engine, for the test only)."""
    env = pogema_v0(cfg)
    cells: list[tuple[int, int]] = []
    play(env, policy, on_step=lambda: cells.append(tuple(env.unwrapped.grid.positions_xy[0])))
    return cells


def test_action_order_and_coordinates_follow_pogema() -> None:
    moves = GridConfig().MOVES  # POGEMA's (dx, dy), x the row: the imipath (drow, dcol) order
    assert tuple(moves[STAY]) == (0, 0) and pogema_action(None) == STAY
    for k, action in POGEMA_ACTIONS.items():
        assert tuple(moves[action]) == tuple(MOVES[k])
    with pytest.raises(ConfigError, match="diagonal"):
        pogema_action(1)


def test_the_agent_walks_a_corridor_the_right_way() -> None:
    """Start at the left end of a corridor, target at the right end: the first move is POGEMA's
    action 4 (right), then the agent reaches the target in the corridor's length."""
    grid = "#######\n#a...A#\n#######"
    cfg = GridConfig(map=grid, obs_radius=5, observation_type="POMAPF", on_target="nothing")
    env = pogema_v0(cfg)
    observations, _ = env.reset()
    policy = ImipathPolicy(cfg, "astar_local")
    assert policy.act(observations) == [4]
    assert play(pogema_v0(cfg), policy)["SoC"] == 4


@pytest.mark.parametrize("planner", ["astar_local", "astar_replan", "dstar_lite"])
def test_single_agent_solves_what_astar_agent_solves(planner: str) -> None:
    for seed in range(6):
        cfg = config(seed=seed)
        theirs = play(pogema_v0(cfg), BatchAStarAgent())
        ours = play(pogema_v0(cfg), ImipathPolicy(cfg, planner))
        assert ours["ISR"] >= theirs["ISR"]


def test_astar_agent_is_pogemas_own() -> None:
    """The baseline is imported from POGEMA, not copied: its module lives in the package."""
    assert AStarAgent.__module__ == "pogema.a_star_policy"


def test_no_peeking_through_pogema() -> None:
    """Flip every cell no window along the episode covered: the agent walks the same cells."""
    cfg = config(size=32, seed=3)
    first = trajectory(cfg, ImipathPolicy(cfg, "astar_local"))
    env = pogema_v0(cfg)
    env.reset()
    grid = env.unwrapped.grid
    r = cfg.obs_radius
    obstacles = np.array(grid.obstacles, dtype=bool)  # padded by r on each side
    seen = np.zeros_like(obstacles)
    for x, y in [tuple(grid.positions_xy[0]), *first]:
        seen[x - r : x + r + 1, y - r : y + r + 1] = True
    start, target = tuple(grid.positions_xy[0]), tuple(grid.finishes_xy[0])
    flip = ~seen & (np.random.default_rng(0).random(obstacles.shape) < 0.5)
    other = (obstacles ^ flip)[r:-r, r:-r]
    assert flip[r:-r, r:-r].any()
    inner = [[int(v) for v in row] for row in other]
    same = GridConfig(
        map=inner,
        agents_xy=[[start[0] - r, start[1] - r]],
        targets_xy=[[target[0] - r, target[1] - r]],
        obs_radius=r,
        observation_type="POMAPF",
        on_target="nothing",
        max_episode_steps=cfg.max_episode_steps,
    )
    assert trajectory(same, ImipathPolicy(same, "astar_local")) == first


def test_many_agents_play_legal_moves() -> None:
    cfg = config(size=24, num_agents=8, seed=1)
    policy = ImipathPolicy(cfg, "astar_local")
    env = pogema_v0(cfg)
    observations, _ = env.reset()
    for _ in range(30):
        actions = policy.act(observations)
        assert all(a in (STAY, *POGEMA_ACTIONS.values()) for a in actions)
        observations, *_ = env.step(actions)
    result = play(pogema_v0(cfg), ImipathPolicy(cfg, "astar_local"))
    assert 0.0 <= result["ISR"] <= 1.0 and result["SoC"] > 0


@pytest.mark.parametrize(
    ("planner", "options", "match"),
    [
        ("imipath_astar_local", {}, "connectivity=8 only"),
        ("astar_local@fov=7", {}, "fov 7 differs from POGEMA's view 11"),
        ("astar_local", {"observation_type": "default"}, "POMAPF"),
        ("astar_local", {"on_target": "restart"}, "restart"),
    ],
)
def test_bad_setups_are_one_clear_error(
    planner: str, options: dict[str, object], match: str
) -> None:
    cfg = config(**options) if "on_target" not in options else None
    if cfg is None:
        cfg = GridConfig(
            size=8, observation_type="POMAPF", on_target="restart", targets_xy=None, seed=0
        )
    with pytest.raises(ConfigError, match=match):
        ImipathPolicy(cfg, planner)


def test_docs_example_runs(capsys: pytest.CaptureFixture[str]) -> None:
    """The example of docs/pogema.md runs as written and prints POGEMA's metrics."""
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)
    assert blocks
    for code in blocks:
        exec(compile(code, str(DOC), "exec"), {})
    out = capsys.readouterr().out
    assert "ISR" in out and "SoC" in out


def test_pogema_grid_is_the_episode_pogema_plays() -> None:
    """POGEMA's generated map and task, borderless, replayed through ``map_config``: the same
    SoC for the same policy."""
    cfg = config(size=24, seed=5)
    grid, starts, targets = pogema_grid(cfg)
    assert grid.shape == (24, 24) and not grid[starts[0]] and not grid[targets[0]]
    again = map_config(grid, starts, targets, cfg.max_episode_steps)
    first = play(pogema_v0(cfg), ImipathPolicy(cfg, "astar_local"))
    second = play(pogema_v0(again), ImipathPolicy(again, "astar_local"))
    assert first["SoC"] == second["SoC"]


@pytest.mark.parametrize("name", ["pogema-random16", "pogema-maze16"])
def test_pogema_suites_run_at_4(name: str, tmp_path: Path) -> None:
    suite = load_suite(name).head(5)
    planner = make_planner("astar_global@connectivity=4")
    for inst in suite.instances:
        result = planner.plan(inst.grid, inst.start, inst.goal)
        assert result.solved
        check_path(inst.grid, result.path, inst.start, inst.goal, connectivity=4)
    summary = run_bench(suite, ["astar_local@connectivity=4"], tmp_path)
    assert summary.rows[0].sr_pct == 100.0


@pytest.mark.parametrize("max_steps", [None, 10])
def test_bench_on_a_pogema_suite_reports_pogemas_soc(
    max_steps: int | None, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``imipath bench --suite pogema-random16`` prints and writes POGEMA's columns, and its SoC
    is the one POGEMA's engine reports for the same episodes (``map_config`` + ``play``, the
    same step budget: H x W, or 10 steps, which one of the three episodes overruns): per
    episode from instances.csv, and the table's mean."""
    out = tmp_path / "run"
    argv = ["bench", "--suite", "pogema-random16", "--limit", "3", "--connectivity", "4",
            "--planners", "astar_local", "--out", str(out)]  # fmt: skip
    argv += ["--max-steps", str(max_steps)] if max_steps is not None else []
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "| ISR | CSR | SoC | makespan | APL_p |" in printed and "makespan = SoC" in printed
    with (out / "summary.csv").open(encoding="utf-8") as fh:
        (row,) = csv.DictReader(fh)
    budget = 16 * 16 if max_steps is None else max_steps
    assert row["step_budget"] == str(budget)
    suite = load_suite("pogema-random16").head(3)
    records = sorted(read_instances(out / "instances.csv"), key=lambda r: r.instance)
    engine = []
    for inst, record in zip(suite.instances, records, strict=True):
        cfg = map_config(inst.grid, [inst.start], [inst.goal], budget)
        metrics = play(pogema_v0(cfg), ImipathPolicy(cfg, "astar_local"))
        ours = record.steps if record.solved else budget
        assert ours == metrics["SoC"] == metrics["makespan"], inst.index
        assert float(record.solved) == metrics["ISR"] == metrics["CSR"]
        engine.append(metrics["SoC"])
    assert float(row["soc_mean"]) == pytest.approx(sum(engine) / len(engine))
    assert float(row["makespan_mean"]) == float(row["soc_mean"])
    assert float(row["isr"]) == float(row["csr"]) == pytest.approx(float(row["sr_pct"]) / 100)
    assert (float(row["isr"]) < 1) == (max_steps is not None)
