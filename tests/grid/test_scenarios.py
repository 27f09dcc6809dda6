"""MovingAI scenario files: every real .scen file, and malformed input."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from imipath.errors import MapFormatError
from imipath.grid.formats import load_map
from imipath.grid.moves import octile
from imipath.grid.scenarios import Scenario, check_scenario, read_scen, resolve_scen_map

ROW = "3\tm.map\t4\t3\t{sx}\t{sy}\t{gx}\t{gy}\t{opt}"


def _scen(tmp_path: Path, *rows: str, header: str = "version 1", name: str = "t.scen") -> Path:
    path = tmp_path / name
    path.write_text("\n".join([header, *rows]) + "\n")
    return path


def _scen_files(shared: Path) -> list[Path]:
    files = sorted((shared / "movingai").glob("*.scen"))
    assert len(files) >= 20
    return files


def test_row_fields_and_x_is_column(tmp_path: Path) -> None:
    path = _scen(tmp_path, ROW.format(sx=1, sy=2, gx=3, gy=0, opt="3.41421356"))
    (sc,) = read_scen(path)
    assert sc == Scenario(
        index=0,
        bucket=3,
        map_name="m.map",
        width=4,
        height=3,
        start=(2, 1),
        goal=(0, 3),
        optimal=3.41421356,
    )
    assert not sc.is_unreachable
    with pytest.raises(dataclasses.FrozenInstanceError):
        sc.optimal = 1.0  # type: ignore[misc]


def test_version_1_0_crlf_and_blank_lines(tmp_path: Path) -> None:
    rows = [
        ROW.format(sx=0, sy=0, gx=1, gy=0, opt=1),
        "",
        ROW.format(sx=0, sy=0, gx=0, gy=1, opt=1),
    ]
    path = tmp_path / "t.scen"
    path.write_bytes(("version 1.0\r\n" + "\r\n".join(rows) + "\r\n").encode())
    scens = read_scen(path)
    assert [s.index for s in scens] == [0, 1]
    assert [s.goal for s in scens] == [(0, 1), (1, 0)]
    assert scens[0].map_name == "m.map"


def test_unreachable_rows(tmp_path: Path) -> None:
    path = _scen(
        tmp_path,
        ROW.format(sx=0, sy=0, gx=3, gy=2, opt=0),
        ROW.format(sx=1, sy=1, gx=1, gy=1, opt=0),
        ROW.format(sx=0, sy=0, gx=3, gy=2, opt=4.5),
    )
    assert [s.is_unreachable for s in read_scen(path)] == [True, False, False]


@pytest.mark.parametrize(
    ("header", "row", "message"),
    [
        ("version 2", None, r":1: scenario version '2' is not supported"),
        ("bucket map", None, r":1: expected the header 'version 1'"),
        ("version 1", "3\tm.map\t4\t3\t0\t0\t1", r":2: expected 9 tab-separated fields.*found 7"),
        ("version 1", ROW.format(sx="a", sy=0, gx=1, gy=0, opt=1), r":2: start_x 'a' is not"),
        ("version 1", ROW.format(sx=0, sy=0, gx=1, gy=0, opt="x"), r":2: optimal_length 'x'"),
        ("version 1", ROW.format(sx=0, sy=0, gx=1, gy=0, opt=-1), r"must be finite and >= 0"),
        ("version 1", ROW.format(sx=4, sy=0, gx=1, gy=0, opt=1), r":2: start \(x=4, y=0\) lies"),
        ("version 1", ROW.format(sx=0, sy=0, gx=1, gy=3, opt=1), r":2: goal \(x=1, y=3\) lies"),
        ("version 1", "3\tm.map\t0\t3\t0\t0\t1\t0\t1", r"width and height must be positive"),
    ],
)
def test_malformed_scen(tmp_path: Path, header: str, row: str | None, message: str) -> None:
    good = ROW.format(sx=0, sy=0, gx=1, gy=0, opt=1)
    path = _scen(tmp_path, good if row is None else row, header=header)
    with pytest.raises(MapFormatError, match=message):
        read_scen(path)


def test_error_line_number_counts_blank_lines(tmp_path: Path) -> None:
    good = ROW.format(sx=0, sy=0, gx=1, gy=0, opt=1)
    path = _scen(tmp_path, good, "", good, "bad row")
    with pytest.raises(MapFormatError, match=rf"{path}:5: expected 9"):
        read_scen(path)


def test_missing_empty_and_header_only(tmp_path: Path) -> None:
    with pytest.raises(MapFormatError, match="no such file"):
        read_scen(tmp_path / "nope.scen")
    (tmp_path / "empty.scen").write_text("\n")
    with pytest.raises(MapFormatError, match="empty file"):
        read_scen(tmp_path / "empty.scen")
    assert read_scen(_scen(tmp_path, header="version 1")) == []


def test_resolve_by_basename_then_relative_path(tmp_path: Path) -> None:
    (tmp_path / "arena.map").write_text("x")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "deep.map").write_text("x")
    scen = tmp_path / "a.scen"
    base = Scenario(
        index=0, bucket=0, map_name="maps/dao/arena.map", width=1, height=1,
        start=(0, 0), goal=(0, 0), optimal=0.0,
    )  # fmt: skip
    assert resolve_scen_map(scen, base) == tmp_path / "arena.map"
    deep = dataclasses.replace(base, map_name="sub/deep.map")
    assert resolve_scen_map(scen, deep) == tmp_path / "sub" / "deep.map"
    missing = dataclasses.replace(base, map_name="maps/none.map")
    with pytest.raises(MapFormatError, match=r"map 'maps/none.map' of .* not found \(tried"):
        resolve_scen_map(scen, missing)


def test_check_scenario_rejects_wrong_map(tmp_path: Path) -> None:
    sc = read_scen(_scen(tmp_path, ROW.format(sx=1, sy=2, gx=3, gy=0, opt=4)))[0]
    grid = np.zeros((3, 4), dtype=bool)
    check_scenario(grid, sc)
    with pytest.raises(MapFormatError, match="expects a 3x4 map .* got 4x3"):
        check_scenario(grid.T.copy(), sc)
    grid[2, 1] = True
    with pytest.raises(MapFormatError, match=r"start \(2, 1\) \(row, col\) is a blocked cell"):
        check_scenario(grid, sc)


# ---------------------------------------------------------------------------------------------
# Real files in ../shared/data/movingai
# ---------------------------------------------------------------------------------------------


def test_every_scen_parses_and_fits_its_map(shared_data: Path) -> None:
    total = 0
    for path in _scen_files(shared_data):
        n_rows = sum(1 for line in path.read_text().splitlines() if line.strip()) - 1
        scens = read_scen(path)
        assert len(scens) == n_rows > 0, path.name
        assert [s.index for s in scens] == list(range(n_rows))
        maps = {resolve_scen_map(path, s) for s in scens}
        assert len(maps) == 1, path.name
        grid = load_map(maps.pop())
        starts = np.array([s.start for s in scens])
        goals = np.array([s.goal for s in scens])
        for sc in scens[:: max(1, n_rows // 50)]:
            check_scenario(grid, sc)
        assert not grid[starts[:, 0], starts[:, 1]].any(), path.name
        assert not grid[goals[:, 0], goals[:, 1]].any(), path.name
        assert all((s.height, s.width) == grid.shape for s in scens), path.name
        # the optimal length can never beat the obstacle-free octile distance
        for sc in scens:
            if not sc.is_unreachable:
                bound = octile(sc.start, sc.goal)
                assert sc.optimal >= bound - max(1e-4, 1e-5 * bound), (path.name, sc.index)
        total += len(scens)
    assert total > 20_000


def test_known_scen_rows(shared_data: Path) -> None:
    folder = shared_data / "movingai"
    den = read_scen(folder / "den312d-random-1.scen")[0]
    # "16  den312d.map  65  81  61  40  8  14  66.69848480"
    assert (den.bucket, den.width, den.height) == (16, 65, 81)
    assert den.start == (40, 61) and den.goal == (14, 8)
    assert den.optimal == pytest.approx(66.6984848)
    arena = read_scen(folder / "arena.map.scen")[0]
    assert arena.map_name == "maps/dao/arena.map"
    assert resolve_scen_map(folder / "arena.map.scen", arena) == folder / "arena.map"
    unreachable = [s.index for s in read_scen(folder / "rmtst01.map.scen") if s.is_unreachable]
    assert len(unreachable) == 2
    boston = read_scen(folder / "Boston_2_256.map.scen")
    same = [s for s in boston if s.optimal == 0]
    assert same and all(s.start == s.goal and not s.is_unreachable for s in same)
