"""4-connected worlds (``connectivity=4``, POGEMA's moves) against a breadth-first oracle.

The oracle is a plain BFS over the four straight moves written out here, not imipath's move set:
every search at ``connectivity=4`` must find paths of exactly the BFS length, made of straight
moves only, on random maps and on the real MovingAI maps (their scenario pairs, whose stored
optimal lengths are 8-connected and therefore not used).
"""

from __future__ import annotations

import json
from collections import deque
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from oracle import queries, solvable_instance
from test_hardening import run_cli

from imipath.errors import ConfigError, PathError
from imipath.grid.core import diagonal_need, legal_moves, move_allowed
from imipath.grid.formats import load_map
from imipath.grid.paths import check_path
from imipath.grid.scenarios import read_scen, resolve_scen_map
from imipath.planners import Status, make_planner
from imipath.search.astar import astar
from imipath.search.dstar_lite import DStarLiteSearch

Cell = tuple[int, int]

EXAMPLE_MAP = Path(__file__).resolve().parents[1] / "examples" / "maps" / "bugtrap_forest_32.txt"

STRAIGHT: list[Cell] = [(-1, 0), (0, 1), (1, 0), (0, -1)]
"""The four moves of the oracle, written out here."""

FOUR_CONNECTED = (
    "astar_local",
    "astar_replan",
    "dstar_lite",
    "imipath_astar_local_plus@prior=occupancy",
    "imipath_astar_local_plus@prior=occupancy@model=uniform",
    "pfaco_light",
    "mmas_light",
)
"""The planners under the view that run at connectivity=4 (besides A*_Global)."""


def bfs_distances(grid: np.ndarray, source: Cell) -> np.ndarray:
    """Steps from ``source`` to every cell over the four straight moves, ``(H, W)``, inf where
    unreachable."""
    h, w = grid.shape
    dist = np.full((h, w), np.inf)
    dist[source] = 0
    todo = deque([source])
    while todo:
        r, c = todo.popleft()
        for dr, dc in STRAIGHT:
            nr, nc = r + dr, c + dc
            if 0 <= nr < h and 0 <= nc < w and not grid[nr, nc] and dist[nr, nc] == np.inf:
                dist[nr, nc] = dist[r, c] + 1
                todo.append((nr, nc))
    return dist


def test_diagonals_are_never_legal_at_4() -> None:
    empty = np.zeros((3, 3), dtype=bool)
    mask = legal_moves(empty, (1, 1), connectivity=4)
    assert mask.tolist() == [True, False] * 4  # N, E, S, W kept; their indices unchanged
    assert not move_allowed(empty, (1, 1), 1, corner_cutting=True, connectivity=4)
    assert [diagonal_need(False, 4), diagonal_need(False), diagonal_need(True)] == [0, 1, 2]


def test_bad_connectivity_is_one_clear_error() -> None:
    empty = np.zeros((3, 3), dtype=bool)
    with pytest.raises(ConfigError, match="connectivity must be 4 or 8, got 6"):
        astar(empty, (0, 0), (2, 2), connectivity=6)
    with pytest.raises(ConfigError, match="connectivity"):
        make_planner("astar_local@connectivity=6")


@settings(max_examples=150, deadline=None)
@given(queries())
def test_astar_at_4_matches_bfs(query: tuple[np.ndarray, Cell, Cell]) -> None:
    grid, start, goal = query
    want = bfs_distances(grid, start)[goal]
    for heuristic in ("manhattan", "octile", "zero"):
        found = astar(grid, start, goal, heuristic=heuristic, connectivity=4)
        assert found.found == np.isfinite(want)
        if found.found:
            assert found.length == want
            check_path(grid, found.path, start, goal, connectivity=4)


@settings(max_examples=60, deadline=None)
@given(queries())
def test_dstar_lite_at_4_matches_bfs(query: tuple[np.ndarray, Cell, Cell]) -> None:
    grid, start, goal = query
    search = DStarLiteSearch(grid, start, goal, connectivity=4)
    search.compute_shortest_path()
    want = bfs_distances(grid, goal)[start]
    got = search.g[(start[0] + 1) * (grid.shape[1] + 2) + start[1] + 1]
    assert got == want


def test_astar_global_at_4_on_movingai_maps(shared_data: Path) -> None:
    """Every 10th scenario pair of the small and medium MovingAI maps: A*_Global at 4 gives the
    BFS length and a straight-move path."""
    planner = make_planner("astar_global@connectivity=4")
    checked = 0
    for name in ("empty-32-32", "maze-32-32-2", "maze-32-32-4", "random-32-32-20", "den312d"):
        scen = next(iter(sorted((shared_data / "movingai").glob(f"{name}*.scen"))), None)
        if scen is None:
            continue
        rows = read_scen(scen)[::10]
        grid = load_map(resolve_scen_map(scen, rows[0]))
        for row in rows:
            start, goal = tuple(row.start), tuple(row.goal)
            want = bfs_distances(grid, start)[goal]
            result = planner.plan(grid, start, goal)
            if not np.isfinite(want):
                assert result.status == Status.NO_PATH
                continue
            assert result.status == Status.SOLVED and result.length == want
            check_path(grid, result.path, start, goal, connectivity=4)
            checked += 1
    assert checked >= 100


def test_path_checker_refuses_a_diagonal_at_4() -> None:
    empty = np.zeros((2, 2), dtype=bool)
    check_path(empty, [(0, 0), (1, 1)])
    with pytest.raises(PathError, match="is diagonal at connectivity=4"):
        check_path(empty, [(0, 0), (1, 1)], connectivity=4)


@pytest.mark.parametrize("name", FOUR_CONNECTED)
@pytest.mark.parametrize("seed", range(4))
def test_online_planners_at_4_move_straight_and_solve(name: str, seed: int) -> None:
    grid, start, goal = solvable_instance(np.random.default_rng(seed), (24, 24), 0.3, 30)
    memory = "seen" if name in ("astar_replan", "dstar_lite") else "none"
    result = make_planner(f"{name}@connectivity=4", memory=memory).plan(grid, start, goal)
    assert result.status == Status.SOLVED
    check_path(grid, result.path, start, goal, connectivity=4)
    assert result.length >= bfs_distances(grid, start)[goal]
    assert result.info["options"]["connectivity"] == 4


def test_seen_map_planners_at_4_are_optimal_on_a_known_map() -> None:
    """With a view covering the whole map the belief is the map: A* replanning and D* Lite
    walk a BFS-shortest path."""
    grid, start, goal = solvable_instance(np.random.default_rng(7), (9, 9), 0.3, 30)
    want = bfs_distances(grid, start)[goal]
    for name in ("astar_replan", "dstar_lite"):
        result = make_planner(f"{name}@connectivity=4@fov=19").plan(grid, start, goal)
        assert result.status == Status.SOLVED and result.length == want


@pytest.mark.parametrize(
    "name",
    [
        "imipath_pfaco",
        "imipath_pfaco_plus",
        "pfaco@escape=prior",
        "imipath_astar_local",
        "stapnet",
        "imipath_astar_local_plus@prior=moves",
    ],
)
def test_move_prior_planners_refuse_4(name: str) -> None:
    with pytest.raises(ConfigError, match=r"runs at connectivity=8 only .* use one of: astar_"):
        make_planner(f"{name}@connectivity=4")


PLAN = ["plan", "--map", str(EXAMPLE_MAP), "--start", "6,23", "--goal", "28,5", "--json"]


def test_cli_plan_at_4(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run_cli(capsys, *PLAN, "--planner", "astar_local", "--connectivity", "4")
    assert code == 0
    path = [tuple(c) for c in json.loads(out)["path"]]
    check_path(load_map(EXAMPLE_MAP), path, connectivity=4)


@pytest.mark.parametrize(
    "argv",
    [
        [*PLAN, "--planner", "imipath_pfaco", "--connectivity", "4"],
        [
            "bench",
            "--suite",
            "small",
            "--planners",
            "astar_local,imipath_pfaco",
            "--connectivity",
            "4",
        ],
    ],
)
def test_cli_refusals_at_4_are_one_line(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, argv: list[str]
) -> None:
    out_dir = ["--out", str(tmp_path / "b")] if argv[0] == "bench" else []
    code, _, err = run_cli(capsys, *argv, *out_dir)
    assert code == 2
    assert err.count("\n") == 1 and "imipath_pfaco runs at connectivity=8 only" in err


def test_bench_resume_cannot_mix_connectivities(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    bench = ["bench", "--suite", "small", "--planners", "astar_local", "--limit", "1"]
    bench += ["--no-progress", "--out", str(tmp_path)]
    assert run_cli(capsys, *bench, "--connectivity", "4")[0] == 0
    code, _, err = run_cli(capsys, *bench)
    assert code == 2 and "different run" in err
