"""The CLI contract: JSON output, exit codes 0/2/3, one clear line on bad input."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

from imipath.cli.main import main
from imipath.grid.formats import parse_ascii, write_ascii

OPEN_MAP = """
.......
.#####.
.......
"""
WALLED_MAP = """
..#..
..#..
..#..
"""


@pytest.fixture()
def open_map(tmp_path: Path) -> Path:
    return write_ascii(tmp_path / "open.txt", parse_ascii(OPEN_MAP))


@pytest.fixture()
def walled_map(tmp_path: Path) -> Path:
    return write_ascii(tmp_path / "walled.txt", parse_ascii(WALLED_MAP))


def run_cli(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_plan_json_solved(capsys: pytest.CaptureFixture[str], open_map: Path) -> None:
    code, out, _ = run_cli(
        capsys, "plan", "--map", str(open_map), "--start", "0,0", "--goal", "2,6", "--json"
    )
    assert code == 0
    res = json.loads(out)
    assert res["status"] == "solved"
    assert res["planner"] == "astar_global"
    assert res["path"][0] == [0, 0] and res["path"][-1] == [2, 6]
    assert res["length"] == pytest.approx(8.0)  # no corner cutting round the wall
    for key in ("expansions", "steps", "time_s"):
        assert key in res


def test_plan_unreachable_exits_3(capsys: pytest.CaptureFixture[str], walled_map: Path) -> None:
    code, out, _ = run_cli(
        capsys, "plan", "--map", str(walled_map), "--start", "0,0", "--goal", "2,4", "--json"
    )
    assert code == 3
    assert json.loads(out)["status"] == "no_path"


@pytest.mark.parametrize(
    ("start", "goal", "message"),
    [
        ("0,0", "9,9", "outside"),
        ("-1,0", "2,6", "outside"),
        ("1,1", "2,6", "blocked"),
        ("0,0", "1,3", "blocked"),
    ],
)
def test_plan_bad_query_exits_2(
    capsys: pytest.CaptureFixture[str], open_map: Path, start: str, goal: str, message: str
) -> None:
    code, out, err = run_cli(
        capsys, "plan", "--map", str(open_map), f"--start={start}", f"--goal={goal}"
    )
    assert code == 2
    assert out == ""
    assert message in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(
    ("name", "content", "message"),
    [
        ("map.xyz", "...\n", "format"),
        ("bad.map", "type octile\nheight x\nwidth 3\nmap\n...\n", "height"),
        ("ragged.txt", "...\n..\n...\n", "ragged.txt:2:"),
    ],
)
def test_plan_bad_map_exits_2(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, name: str, content: str, message: str
) -> None:
    path = tmp_path / name
    path.write_text(content)
    code, _, err = run_cli(capsys, "plan", "--map", str(path), "--start", "0,0", "--goal", "0,1")
    assert code == 2
    assert message in err and "Traceback" not in err


def test_plan_missing_file_exits_2(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    missing = tmp_path / "nope.map"
    code, _, err = run_cli(capsys, "plan", "--map", str(missing), "--start", "0,0", "--goal", "0,1")
    assert code == 2
    assert "nope.map" in err


def test_plan_unknown_planner_exits_2(capsys: pytest.CaptureFixture[str], open_map: Path) -> None:
    code, _, err = run_cli(
        capsys, "plan", "--map", str(open_map), "--start", "0,0", "--goal", "0,1", "--planner", "x"
    )
    assert code == 2
    assert "astar_global" in err


def test_plan_malformed_cell_exits_2(open_map: Path) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["plan", "--map", str(open_map), "--start", "0;0", "--goal", "0,1"])
    assert exc.value.code == 2


def test_plan_plot_writes_png(
    capsys: pytest.CaptureFixture[str], open_map: Path, tmp_path: Path
) -> None:
    out = tmp_path / "p.png"
    code, _, _ = run_cli(
        capsys,
        "plan",
        "--map",
        str(open_map),
        "--start",
        "0,0",
        "--goal",
        "2,6",
        "--plot",
        str(out),
    )
    assert code == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_scen_on_movingai(
    capsys: pytest.CaptureFixture[str], shared_data: Path, tmp_path: Path
) -> None:
    scen = shared_data / "movingai" / "maze-32-32-2-random-1.scen"
    out = tmp_path / "rows.csv"
    code, stdout, _ = run_cli(capsys, "scen", str(scen), "--limit", "20", "--out", str(out))
    assert code == 0
    assert stdout.strip().splitlines()[-1] == "matched 20/20"
    with out.open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 20
    assert set(rows[0]) == {
        "index", "start_row", "start_col", "goal_row", "goal_col",
        "optimal", "length", "status", "expansions", "time_s",
    }  # fmt: skip


def test_entry_point_has_no_traceback(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "imipath", "plan", "--map", str(tmp_path / "x.map"),
         "--start", "0,0", "--goal", "1,1"],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stderr.startswith("imipath: error:")


def test_demo_prints_both_planners_and_writes_png(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "demo.png"
    code, stdout, _ = run_cli(capsys, "demo", "--out", str(out), "--size", "20")
    assert code == 0
    assert "imipath_astar_local" in stdout and "astar_local" in stdout
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (("bench", "--suite", "small"), "bench needs --planners, --out (or --list to see"),
        (("generate", "--samples", "5"), "generate needs --out"),
        (("train",), "train needs --data, --out"),
    ],
)
def test_missing_required_options_exit_2(
    capsys: pytest.CaptureFixture[str], argv: tuple[str, ...], message: str
) -> None:
    code, out, err = run_cli(capsys, *argv)
    assert code == 2 and out == ""
    assert message in err and "Traceback" not in err
