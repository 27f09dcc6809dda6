"""A*_Global against the optimal lengths of the MovingAI scenario files (``../shared/data``).

Every row of every ``.scen`` file is checked: the length matches within
``max(1e-4, 1e-5 * optimal)``, the path passes the shared checker, and rows marking unreachable
pairs (length 0, start != goal) give ``no_path``.

By default every row runs, CI included. Two 512x512 files dominate the time (A* expands most of
the map on their long rows: maze512-32-9 alone is about 1.1e9 explored, a few minutes of CPU);
for a quick local run set ``IMIPATH_QUICK_ORACLE=1`` to check only every ``stride``-th row of
those two (401 of 8010 rows of maze512-32-9; 545 of 2180 of AR0011SR).
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from imipath.grid.formats import load_map
from imipath.grid.paths import check_path
from imipath.grid.scenarios import read_scen, resolve_scen_map
from imipath.planners import Status
from imipath.planners.astar import AStarGlobal

SCEN_DIR = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "movingai"
SCEN_FILES = sorted(p.name for p in SCEN_DIR.glob("*.scen")) if SCEN_DIR.is_dir() else []

HEAVY_STRIDE = {"maze512-32-9.map.scen": 20, "AR0011SR.map.scen": 4}
"""Row stride of the two heavy files under ``IMIPATH_QUICK_ORACLE=1`` (see the module docstring)."""

FULL = os.environ.get("IMIPATH_QUICK_ORACLE", "") in ("", "0")


def test_scenario_files_are_present(shared_data: Path) -> None:
    assert (shared_data / "movingai").is_dir()
    assert len(SCEN_FILES) >= 20


@pytest.mark.parametrize("scen_name", SCEN_FILES)
def test_astar_global_matches_scenario_optimum(shared_data: Path, scen_name: str) -> None:
    scen_path = shared_data / "movingai" / scen_name
    rows = read_scen(scen_path)
    assert rows, f"{scen_name} has no rows"
    stride = 1 if FULL else HEAVY_STRIDE.get(scen_name, 1)
    planner = AStarGlobal()
    grids = {}
    checked = unreachable = 0
    for row in rows[::stride]:
        map_path = resolve_scen_map(scen_path, row)
        if map_path not in grids:
            grids[map_path] = load_map(map_path)
        grid = grids[map_path]
        result = planner.plan(grid, row.start, row.goal)
        where = f"{scen_name} row {row.index} {row.start}->{row.goal}"
        if row.optimal == 0.0 and row.start != row.goal:
            assert result.status is Status.NO_PATH, f"{where}: expected no path, got {result}"
            unreachable += 1
            continue
        assert result.status is Status.SOLVED, f"{where}: no path found"
        tol = max(1e-4, 1e-5 * row.optimal)
        assert abs(result.length - row.optimal) <= tol, (
            f"{where}: length {result.length!r}, optimal {row.optimal!r}"
        )
        check_path(grid, result.path, row.start, row.goal)
        checked += 1
    assert checked + unreachable == len(rows[::stride])
