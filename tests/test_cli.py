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
from imipath.planners.engine.result import PlanResult, Status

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
    for key in ("explored", "steps", "time_s"):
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
    assert "imipath plan --list-planners lists all" in err and "astar_global" not in err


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
        "optimal", "length", "status", "explored", "time_s",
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
    rows = {line.split()[0]: line.split() for line in stdout.splitlines()[2:5]}
    change = next(line for line in stdout.splitlines() if line.startswith("change of"))
    ours, base = rows["imipath_astar_local"], rows["astar_local"]
    assert f"explored nodes {ours[3]} vs {base[3]}" in change  # the table's own numbers
    assert f"path length {ours[2]} vs {base[2]}" in change
    assert sum(line.startswith("which planner to use") for line in stdout.splitlines()) == 1


def test_demo_times_exclude_compilation(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import imipath.cli.demo as demo

    warmed: list[str] = []
    monkeypatch.setattr(demo, "warm_up", lambda planner: warmed.append(planner.name))
    code, stdout, _ = run_cli(capsys, "demo", "--out", str(tmp_path / "d.png"), "--size", "20")
    assert code == 0 and warmed == list(demo.DEMO_PLANNERS)
    assert "times exclude the one-off compilation" in stdout


def _result(
    name: str, length: float, explored: int, status: Status, time_s: float = 0.0
) -> PlanResult:
    return PlanResult(
        status=status, path=((0, 0),), length=length, explored=explored, steps=0,
        time_s=time_s, planner=name,
    )  # fmt: skip


def test_demo_change_line_spells_out_the_direction() -> None:
    from imipath.cli.demo import change_line

    solved = Status.SOLVED
    worse = change_line(_result("a", 10.0, 300, solved, 0.3), _result("b", 10.0, 200, solved, 0.1))
    assert worse.startswith("change of a against b here:")
    assert "(+0.0%, the same)" in worse and "300 vs 200 (+50.0%, 50.0% more)" in worse
    assert "300.00 vs 100.00 ms (3.0x)" in worse
    better = change_line(_result("a", 9.0, 100, solved), _result("b", 10.0, 200, solved))
    assert "(-10.0%, 10.0% shorter)" in better and "(-50.0%, 50.0% fewer)" in better
    longer = change_line(_result("a", 10.21, 200, solved), _result("b", 10.0, 200, solved))
    assert "(+2.1%, 2.1% longer)" in longer and "gain of" not in longer
    stalled = change_line(_result("a", 3.0, 9, Status.STALLED), _result("b", 10.0, 200, solved))
    assert stalled == "change not measured here: a stalled, b solved"


def test_demo_advice_names_the_best_planner_per_measure() -> None:
    from imipath.cli.demo import advice_line

    solved = Status.SOLVED
    line = advice_line(
        [
            _result("slow", 10.0, 300, solved, 0.3),
            _result("fast", 10.0, 200, solved, 0.1),
            _result("short", 9.5, 250, solved, 0.2),
            _result("astar_global", 9.0, 50, solved, 0.01),  # sees the whole map: left out
            _result("lost", 1.0, 1, Status.STALLED),
        ]
    )
    assert line == (
        "which planner to use, as measured here: for the shortest path: short; "
        "for the fewest explored nodes: fast; for the least time: fast"
    )
    tie = advice_line([_result("a", 9.0, 5, solved), _result("b", 9.0, 6, solved)])
    assert "for the shortest path: a or b;" in tie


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


def test_list_planners_is_grouped_with_one_line_each(capsys: pytest.CaptureFixture[str]) -> None:
    from imipath.planners import available_planners

    code, out, _ = run_cli(capsys, "plan", "--list-planners")
    assert code == 0
    headings = [line for line in out.splitlines() if line.endswith(":")]
    assert headings[0].startswith("Global") and len(headings) >= 5
    rows = [line.split(maxsplit=1) for line in out.splitlines() if line.startswith("  ")]
    assert sorted(name for name, _ in rows) == available_planners()  # each once
    assert all(len(row) == 2 and row[1].strip() for row in rows)  # each with a description


def help_text(capsys: pytest.CaptureFixture[str], *argv: str) -> str:
    with pytest.raises(SystemExit):
        main([*argv, "--help"])
    return capsys.readouterr().out


def test_help_texts_speak_without_internal_names(capsys: pytest.CaptureFixture[str]) -> None:
    from imipath.planners import available_planners, options_help

    texts = [options_help(name) for name in available_planners()]
    texts += [help_text(capsys, command) for command in ("train", "plan")]
    for text in texts:
        for name in ("VARIANTS", "SHARED_ESCAPE", "ARCH_NAMES", "SOFT_EXPERTS", "ESCAPE_OPTIONS"):
            assert name not in text
        assert "module docstring" not in text


def test_train_help_gives_its_example_once(capsys: pytest.CaptureFixture[str]) -> None:
    out = help_text(capsys, "train")
    assert out.count('"dropout": 0.1') == 1


def test_model_help_names_the_shipped_models_and_onnx(capsys: pytest.CaptureFixture[str]) -> None:
    from imipath.model.registry import pretrained_names

    for command in ("plan", "bench", "demo"):
        out = " ".join(help_text(capsys, command).split())
        assert all(name in out for name in pretrained_names()) and ".onnx" in out, command


@pytest.mark.parametrize("planner", ["imipath_astar_local", "stapnet", "imipath_pfaco_light"])
def test_json_names_the_shipped_model(
    capsys: pytest.CaptureFixture[str], open_map: Path, planner: str
) -> None:
    argv = ["plan", "--map", str(open_map), "--start", "0,0", "--goal", "2,6", "--json"]
    code, out, _ = run_cli(capsys, *argv, "--planner", planner)
    assert code == 0
    assert json.loads(out)["info"]["options"]["model"] == "default"


def test_plan_line_says_explored(capsys: pytest.CaptureFixture[str], open_map: Path) -> None:
    code, out, _ = run_cli(
        capsys, "plan", "--map", str(open_map), "--start", "0,0", "--goal", "2,6"
    )
    assert code == 0 and " explored " in out and "expansions" not in out
