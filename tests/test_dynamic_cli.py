"""Dynamic scenes on the command line and the stored suite: JSON, exit codes 0/2/3, resumes."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from imipath.cli.main import main
from imipath.evaluation.dynamic import (
    SCENARIOS,
    build_dynamic_suite,
    load_dynamic_suite,
    scenes_checksum,
)
from imipath.grid.scene import read_scene, scene_to_dict

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "examples" / "scenes"
DATA = ROOT / "src" / "imipath" / "evaluation" / "suite_data"
UNIFORM = "imipath_astar_local@model=uniform"


def run_cli(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_plan_scene_json_reports_status_waits_and_collisions(
    capsys: pytest.CaptureFixture[str],
) -> None:
    code, out, _ = run_cli(
        capsys, "plan", "--scene", str(SCENES / "crossing.json"), "--planner", UNIFORM, "--json"
    )
    res = json.loads(out)
    assert code == 0 and res["status"] == "solved" and res["info"]["collisions"] == 0
    path = [tuple(c) for c in res["path"]]
    assert res["info"]["waits"] == sum(a == b for a, b in zip(path, path[1:], strict=False)) >= 1
    code, out, _ = run_cli(capsys, "plan", "--scene", str(SCENES / "crossing.json"), "--json",
                           "--planner", "astar_local")  # fmt: skip
    res = json.loads(out)
    assert code == 3 and res["status"] == "collision" and res["info"]["collisions"] == 1


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"obstacles": [{"mode": "once", "cells": [[0, 5], [0, 11]]}]}, "outside"),
        ({"obstacles": [{"mode": "once", "cells": [[5, 5], [5, 7]]}]}, "step 0"),
        ({"obstacles": [{"mode": "once", "cells": [[0, 0]]}]}, "blocked"),
        ({"version": 2}, "version"),
    ],
)
def test_bad_scene_files_exit_2_with_one_line(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, change: dict[str, object], match: str
) -> None:
    data = json.loads((SCENES / "crossing.json").read_text())
    data.update(change)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    code, out, err = run_cli(capsys, "plan", "--scene", str(bad), "--planner", "astar_local")
    assert code == 2 and out == "" and match in err and len(err.strip().splitlines()) == 1


def test_missing_scene_and_unknown_planner_exit_2(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code, _, err = run_cli(capsys, "plan", "--scene", str(tmp_path / "no.json"))
    assert code == 2 and "cannot read scene file" in err
    code, _, err = run_cli(
        capsys, "plan", "--scene", str(SCENES / "crossing.json"), "--planner", "pfaco"
    )
    assert code == 2 and "dynamic_pfaco" in err


def test_bench_dynamic_writes_the_table_and_resumes(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    argv = ["bench", "--suite", "dynamic", "--planners", f"{UNIFORM},dynamic_oracle",
            "--out", str(tmp_path), "--limit", "3"]  # fmt: skip
    code, out, _ = run_cli(capsys, *argv, "--reference", "dynamic_oracle")
    assert code == 0 and "dynamic_oracle" in out and "SR(%)" in out and "Collisions" in out
    rows = (tmp_path / "instances.csv").read_text().splitlines()
    assert len(rows) == 7 and rows[0].endswith(",waits")
    summary = (tmp_path / "summary.csv").read_text().splitlines()
    assert len(summary) == 3 and summary[0].endswith(",collisions,waits_mean")
    code, out2, _ = run_cli(capsys, *argv, "--reference", "dynamic_oracle")  # resumes
    assert code == 0 and (tmp_path / "instances.csv").read_text().splitlines() == rows
    code, out, _ = run_cli(capsys, "bench", "--list")
    assert code == 0 and "dynamic" in out and "crossing" in out


def test_shipped_scenarios_are_the_examples() -> None:
    for _, stem in SCENARIOS:
        assert (DATA / "scenes" / f"{stem}.json").read_text() == (
            SCENES / f"{stem}.json"
        ).read_text()


def test_stored_suite_is_a_fresh_build() -> None:
    stored = load_dynamic_suite()
    assert len(stored) == 100
    assert all(2 <= len(s.obstacles) <= 10 and s.shape == (30, 30) for s in stored)
    head = build_dynamic_suite(4)  # scene i is the same whatever the suite's size
    assert [scene_to_dict(s) for s in head] == [scene_to_dict(s) for s in stored[:4]]
    assert (
        scenes_checksum(stored)
        == json.loads((DATA / "dynamic.json").read_text())["manifest"]["checksum"]
    )


def test_a_modified_suite_is_refused(tmp_path: Path) -> None:
    from imipath.errors import MapFormatError

    data = json.loads((DATA / "dynamic.json").read_text())
    data["scenes"][0]["goal"] = data["scenes"][0]["start"]
    bad = tmp_path / "dynamic.json"
    bad.write_text(json.dumps(data))
    with pytest.raises(MapFormatError, match="checksum"):
        load_dynamic_suite(bad)


def test_reproduce_writes_table4_next_to_the_paper(tmp_path: Path) -> None:
    import dataclasses

    pytest.importorskip("matplotlib")
    from imipath.evaluation.experiments import DYNAMIC_TABLE
    from imipath.evaluation.reproduce import reproduce

    planners = ("dynamic_imipath_astar_local", "dynamic_oracle")
    blocks = tuple(dataclasses.replace(b, planners=planners) for b in DYNAMIC_TABLE.blocks[:3])
    table = dataclasses.replace(DYNAMIC_TABLE, blocks=blocks)
    _, page = reproduce(tmp_path, quick=True, workers=1, tables=(table,))
    text = page.read_text()
    assert "Scenario3" in text and "14.828" in text and "13.071" in text
    assert "| Collisions | Waits |" in (tmp_path / "tables" / "tab_dynamic.md").read_text()
    assert read_scene(SCENES / "crossing.json").name == "crossing"
    shutil.rmtree(tmp_path / "runs")
