"""What a new user meets first: the skip policy of CI, the light install, the Gymnasium env."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
pytest_plugins = ["pytester"]


# --- CI fails when a shipped feature's test skips -------------------------------------------


SKIPPING_TESTS = """
import pytest

def test_missing_dependency():
    pytest.importorskip("no_such_package_anywhere")

def test_runs():
    assert True
"""


@pytest.mark.parametrize(("ci", "failed", "skipped"), [("true", 1, 0), ("", 0, 1)])
def test_ci_fails_on_a_skip_outside_the_allowed_list(
    pytester: pytest.Pytester, monkeypatch: pytest.MonkeyPatch, ci: str, failed: int, skipped: int
) -> None:
    monkeypatch.setenv("CI", ci)
    pytester.makeconftest((ROOT / "tests" / "conftest.py").read_text())
    pytester.makepyfile(test_skips=SKIPPING_TESTS)
    result = pytester.runpytest("-p", "no:cacheprovider")
    result.assert_outcomes(passed=1, failed=failed, skipped=skipped)
    if failed:
        result.stdout.fnmatch_lines(["*skipped in CI*no_such_package_anywhere*ALLOWED_SKIPS*"])


@pytest.mark.parametrize(("required", "outcome"), [("", {"skipped": 1}), ("1", {"errors": 1})])
def test_pogema_tests_skip_only_outside_their_environment(
    pytester: pytest.Pytester, monkeypatch: pytest.MonkeyPatch, required: str, outcome: dict
) -> None:
    """tests/test_pogema.py without POGEMA: under CI=true it skips with the allowed reason, and
    with IMIPATH_REQUIRE_POGEMA=1 (what .ci/run sets in POGEMA's environment) it cannot skip."""
    monkeypatch.setenv("CI", "true")
    monkeypatch.setenv("IMIPATH_REQUIRE_POGEMA", required)
    conftest = (ROOT / "tests" / "conftest.py").read_text()
    pytester.makeconftest(conftest + '\nimport sys\nsys.modules["pogema"] = None\n')
    pytester.makepyfile(test_pogema=(ROOT / "tests" / "test_pogema.py").read_text())
    result = pytester.runpytest("-p", "no:cacheprovider")
    result.assert_outcomes(**outcome)


# --- Gymnasium: the light install and sb3-contrib --------------------------------------------


def test_envs_without_gymnasium_names_the_extra() -> None:
    code = """
import sys
sys.modules["gymnasium"] = None
from imipath.errors import MissingExtraError
for module in ("imipath.envs", "imipath.envs.grid_nav"):
    try:
        __import__(module)
    except MissingExtraError as exc:
        assert 'pip install "imipath[gym]"' in str(exc), exc
    else:
        raise SystemExit(f"{module} imported without gymnasium")
"""
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=False
    )
    assert run.returncode == 0, run.stderr


def test_action_masks_match_the_legal_moves() -> None:
    pytest.importorskip("gymnasium")
    from imipath.envs.grid_nav import GridNavEnv

    grid = np.zeros((12, 12), dtype=bool)
    grid[4, 5] = grid[5, 6] = True
    env = GridNavEnv(allow_stop=True)
    _, info = env.reset(options={"grid": grid, "start": (5, 5), "goal": (9, 9)})
    masks = env.action_masks()
    assert masks.dtype == bool and masks.shape == (9,)
    np.testing.assert_array_equal(masks, info["action_mask"].astype(bool))
    assert not masks[0] and not masks[2] and masks[8]  # N and E blocked; STOP always legal
    for action in np.flatnonzero(~masks):
        env.reset(options={"grid": grid, "start": (5, 5), "goal": (9, 9)})
        assert env.step(int(action))[4]["collision"]


def test_maskable_ppo_learns_and_respects_the_masks() -> None:
    gymnasium = pytest.importorskip("gymnasium")
    sb3_contrib = pytest.importorskip("sb3_contrib")
    from imipath.envs.grid_nav import GridNavEnv

    class CountCollisions(gymnasium.Wrapper):  # type: ignore[misc]
        collisions = 0

        def step(self, action):  # type: ignore[no-untyped-def]
            out = super().step(action)
            CountCollisions.collisions += int(out[4]["collision"])
            return out

        def action_masks(self) -> np.ndarray:
            return self.env.unwrapped.action_masks()

    env = CountCollisions(GridNavEnv(size=12, family="forest", max_steps=40))
    model = sb3_contrib.MaskablePPO(
        "MlpPolicy", env, n_steps=64, batch_size=32, n_epochs=1, seed=0, device="cpu"
    )
    model.learn(total_timesteps=256)
    assert model.num_timesteps >= 256
    obs, _ = env.reset(seed=1)
    for _ in range(40):
        action, _ = model.predict(obs, action_masks=env.action_masks())
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break
    assert CountCollisions.collisions == 0


# --- Project hygiene --------------------------------------------------------------------------


def test_a_mistyped_planner_lists_the_close_matches_only() -> None:
    from imipath.errors import ConfigError
    from imipath.planners import make_planner
    from imipath.planners.engine.registry import PLANNERS

    with pytest.raises(ConfigError) as close:
        make_planner("dstar_lit")
    message = str(close.value)
    assert "did you mean dstar_lite" in message
    assert "pfaco_light" not in message  # not every name
    assert message.endswith(f"imipath plan --list-planners lists all {len(PLANNERS.names())}")
    with pytest.raises(ConfigError) as far:
        make_planner("zzzz")
    assert str(far.value) == (
        f"unknown planner 'zzzz'; imipath plan --list-planners lists all {len(PLANNERS.names())}"
    )


def test_a_short_registry_still_lists_its_names() -> None:
    from imipath.errors import ConfigError
    from imipath.registry import Registry

    small: Registry[object] = Registry("colour")
    for name in ("red", "green"):
        small.register(name, object)
    with pytest.raises(ConfigError, match=r"^unknown colour 'blue'; choose one of: green, red$"):
        small.entry("blue")


def test_bench_list_explains_its_columns(capsys: pytest.CaptureFixture[str]) -> None:
    from imipath.cli.main import main

    assert main(["bench", "--list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["suite", "ver", "instances", "description"]
    assert lines[1].split()[:3] == ["fov", "v2", "stored"]
    legend = next(line for line in lines if line.startswith("(ver:"))
    assert "'stored'" in legend and "'data found'" in legend
    column = lines[0].index("instances")
    assert lines[1][column:].startswith("stored")  # the header sits over its column


def test_demo_figure_goes_where_asked_and_is_ignored_by_git() -> None:
    import argparse

    from imipath.cli.demo import add_arguments

    parser = argparse.ArgumentParser()
    add_arguments(parser)
    assert parser.parse_args([]).out == "imipath_demo.png"
    assert parser.parse_args(["--out", "x/y.png"]).out == "x/y.png"
    assert "current folder" in parser.format_help()
    assert "/imipath_demo.png" in (ROOT / ".gitignore").read_text().splitlines()


def test_changelog_and_citation() -> None:
    import tomllib

    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    changelog = (ROOT / "CHANGELOG.md").read_text()
    assert "## Unreleased" in changelog and f"## {version}" in changelog
    assert changelog.index("## Unreleased") < changelog.index(f"## {version}")
    citation = (ROOT / "CITATION.cff").read_text()
    assert "doi:" not in citation  # the paper's text gives none: not invented
    assert citation.count("affiliation:") == 10


# --- Which models fit which planner -----------------------------------------------------------


@pytest.mark.parametrize(
    ("planner", "model", "fits", "owner"),
    [
        ("stapnet", "plus", "default, paper_astar, paper_pfaco, uniform", "field prior of imip"),
        ("imipath_astar_local_plus", "paper_astar", "take occupancy, uniform", "move prior of "),
        ("imipath_astar_local_plus@prior=moves", "occupancy", "take plus, uniform", "occupancy"),
        ("dynamic_stapnet", "transpath_cf", "take dynamic, uniform", "TransPath model of wastar"),
        ("fs_ppm", "default", "take transpath_ppm, oracle", "move prior of"),
        ("imipath_pfaco_light", "no_such_model", "take default, paper_astar", None),
    ],
)  # fmt: skip
def test_a_model_of_another_kind_says_which_models_fit(
    planner: str, model: str, fits: str, owner: str | None
) -> None:
    from imipath.errors import CheckpointError
    from imipath.grid.formats import parse_ascii
    from imipath.planners import make_planner

    grid = parse_ascii("....\n....\n....")
    with pytest.raises(CheckpointError) as error:
        make_planner(planner, model=model).plan(grid, (0, 0), (2, 3))
    message = str(error.value)
    assert planner.removesuffix("_light").split("_")[0] in message  # the planners it is about
    assert fits in message
    assert (owner in message) if owner else "is the" not in message


def test_model_help_lists_every_shipped_model_per_planner_kind() -> None:
    from imipath.cli.options import model_help
    from imipath.model.registry import pretrained_folder, shipped_models
    from imipath.prior.registry import KINDS as MODEL_KINDS

    text = model_help()
    shipped = {p.stem for p in pretrained_folder().rglob("*.onnx")}
    assert shipped == {name for kind in MODEL_KINDS for name in shipped_models(kind)}
    assert {"plus", "dynamic", "default", "paper_astar"} <= shipped
    for kind in MODEL_KINDS.values():
        assert kind.planners in text
    assert "stapnet: default, paper_astar, paper_pfaco, uniform (default: default)" in text
    assert "imipath_pfaco_plus: plus, uniform (default: plus)" in text
    assert "prior=occupancy): occupancy, uniform (default: occupancy)" in text


# --- One name for the explored nodes ----------------------------------------------------------


def test_explored_is_the_one_name_of_the_explored_nodes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import csv
    import json

    from imipath.cli.main import main
    from imipath.planners import make_planner

    result = make_planner("astar_local").plan(np.zeros((6, 6), dtype=bool), (0, 0), (5, 5))
    assert result.explored > 0 and result.to_dict()["explored"] == result.explored
    out = tmp_path / "run"
    argv = ["bench", "--suite", "fov", "--planners", "astar_local", "--limit", "2"]
    assert main([*argv, "--no-progress", "--out", str(out)]) == 0
    with (out / "instances.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert "explored" in rows[0] and "expansions" not in rows[0]
    assert all(int(r["explored"]) > 0 for r in rows)
    mapfile = tmp_path / "open.map"
    mapfile.write_text("type octile\nheight 2\nwidth 3\nmap\n...\n...\n")
    capsys.readouterr()
    assert main(["plan", "--map", str(mapfile), "--start", "0,0", "--goal", "1,2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["explored"] > 0


def test_the_old_name_expansions_still_works_and_warns(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from imipath.cli.main import main
    from imipath.planners.engine.result import PlanResult, Status

    with pytest.warns(DeprecationWarning, match="now called `explored`"):
        old = PlanResult(
            status=Status.SOLVED,
            path=((0, 0),),
            length=0.0,
            expansions=4,
            steps=0,
            time_s=0.0,
            planner="mine",
        )
    assert old.explored == 4
    with pytest.warns(DeprecationWarning, match="now called `explored`"):
        assert old.expansions == 4
    with pytest.raises(TypeError, match="needs explored="):
        PlanResult(status=Status.SOLVED, path=(), length=0.0, steps=0, time_s=0.0, planner="x")
    argv = ["bench", "--suite", "fov", "--planners", "astar_global", "--no-progress"]
    out = tmp_path / "old"
    assert main([*argv, "--limit", "1", "--out", str(out)]) == 0
    csv_path = out / "instances.csv"
    header, row = csv_path.read_text().strip().splitlines()
    csv_path.write_text(f"{header.replace('explored', 'expansions')}\n{row}\n")
    capsys.readouterr()
    assert main([*argv, "--limit", "2", "--out", str(out)]) == 0  # a file of the old name
    assert f"{out}: kept 1 rows, running 1" in capsys.readouterr().err
    header, kept, _ = csv_path.read_text().strip().splitlines()
    assert "explored" in header.split(",") and kept == row


# --- Progress and resume ----------------------------------------------------------------------


def test_bench_says_what_a_resume_keeps(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from imipath.cli.main import main

    argv = ["bench", "--suite", "fov", "--planners", "astar_global", "--out", str(tmp_path)]
    assert main([*argv, "--limit", "2"]) == 0
    first = capsys.readouterr().err
    assert "kept" not in first and "%|" in first  # a fresh run; the bar, though no terminal
    assert main([*argv, "--limit", "3", "--no-progress"]) == 0
    resumed = capsys.readouterr().err
    assert f"{tmp_path}: kept 2 rows, running 1" in resumed and "%|" not in resumed
    assert main([*argv, "--limit", "3"]) == 0
    assert f"{tmp_path}: kept 3 rows, running 0" in capsys.readouterr().err


def test_a_long_episode_draws_its_moves(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from imipath.cli.main import main

    mapfile = tmp_path / "open.map"
    for side, drawn in ((128, True), (60, False)):
        rows = "\n".join("." * side for _ in range(side))
        mapfile.write_text(f"type octile\nheight {side}\nwidth {side}\nmap\n{rows}\n")
        argv = ["plan", "--map", str(mapfile), "--start", "0,0", "--goal", f"{side - 1},{side - 2}"]
        assert main([*argv, "--planner", "astar_local"]) == 0
        err = capsys.readouterr().err
        assert (
            "episode: " in err and f"{side - 1} moves" in err and "0 to the goal" in err
        ) is drawn
        assert main([*argv, "--planner", "astar_local", "--no-progress"]) == 0
        assert "episode" not in capsys.readouterr().err


def test_one_progress_rule(monkeypatch: pytest.MonkeyPatch) -> None:
    import argparse
    import io

    from imipath.cli.main import build_parser
    from imipath.cli.options import frame_progress, show_progress

    on, off = argparse.Namespace(no_progress=False), argparse.Namespace(no_progress=True)
    monkeypatch.setattr(sys, "stderr", io.StringIO())  # not a terminal: the bar all the same
    assert show_progress(on) and frame_progress(on) is not None
    assert not show_progress(off) and frame_progress(off) is None
    parser = build_parser()
    for command in ("bench", "reproduce", "scen", "generate", "train", "ablate", "plan"):
        sub = parser._subparsers._group_actions[0].choices[command]  # type: ignore[union-attr]
        assert "terminal or not" in " ".join(sub.format_help().split()), command


# --- Significance marks: one set of glyphs, a legend under every table -------------------------


GLYPHS = {"▼", "▲", "≈", "×", ""}


def _records() -> list:  # type: ignore[type-arg]
    from imipath.evaluation.metrics import InstanceRecord

    def rec(planner: str, i: int, length: float) -> InstanceRecord:
        return InstanceRecord(
            suite="s", instance=i, planner=planner, status="solved", length=length,
            explored=10, time_s=0.01, steps=5, replans=0, turns=0,
        )  # fmt: skip

    rows = [rec("ref", i, 10.0 + i) for i in range(20)]
    rows += [rec("longer", i, 12.0 + i) for i in range(20)]
    rows += [rec("shorter", i, 9.0 + i) for i in range(20)]
    return rows


def test_marks_read_naturally_and_come_with_their_legend() -> None:
    from imipath.evaluation.report import summarize_records

    summary = summarize_records(
        _records(), ["ref", "longer", "shorter"], suite="s", version=1, checksum="c",
        reference="ref",
    )  # fmt: skip
    assert [r.apl_p for r in summary.rows] == ["", "▲", "▼"]
    text = summary.to_markdown()
    legend = text.strip().splitlines()[-1]
    assert legend.startswith("APL_p: the row's paths against those of `ref`, paired Wilcoxon")
    assert "▼ significantly shorter" in legend and "▲ significantly longer" in legend
    assert "≈ no significant difference" in legend and "× not tested" in legend
    unmarked = summarize_records(_records(), ["ref", "longer"], suite="s", version=1, checksum="c")
    assert "APL_p:" not in unmarked.to_markdown()  # no marks, no legend


def test_the_papers_marks_are_read_into_the_same_glyphs() -> None:
    from imipath.errors import ConfigError
    from imipath.evaluation.experiments import paper_results
    from imipath.evaluation.stats import paper_mark

    rows = paper_results()
    assert {r.apl_p for r in rows.values()} <= GLYPHS
    assert rows[("tab:astar", "Large", "A*_Local")].apl_p == "▲"  # the paper's "-": ImiPath better
    assert paper_mark("+").value == "▼" and paper_mark("approx").value == "≈"
    with pytest.raises(ConfigError, match="unknown paper mark"):
        paper_mark("?")


def test_every_table_with_marks_has_the_legend() -> None:
    from imipath.evaluation.experiments import PAPER_TABLES
    from imipath.evaluation.fair import fair_markdown, fair_row
    from imipath.evaluation.report import summarize_records
    from imipath.evaluation.tables import Reproduction, side_by_side_markdown, table_markdown

    table = PAPER_TABLES[0]
    summary = summarize_records(
        _records(), ["ref", "longer"], suite="s", version=1, checksum="c", reference="ref"
    )
    assert "APL_p: the row's paths against those of `ref`" in table_markdown(table, [summary])
    rep = Reproduction(tables={table.slug: [summary]})
    assert "APL_p paper: the paper's marks" in side_by_side_markdown(rep, [table])
    names = {"ref": "imipath_astar_local", "longer": "astar_local"}
    records = [replace(r, planner=names[r.planner]) for r in _records() if r.planner in names]
    row = fair_row("s", "astar_local", "imipath_astar_local", records)
    assert row is not None and row.mark == "▲"
    assert "mark: the baseline's paths against those of the ImiPath variant" in fair_markdown([row])


# --- reproduce ends with a verdict ------------------------------------------------------------


def _astar_large(longer: float, imipath_nodes: int) -> tuple:  # type: ignore[type-arg]
    """The paper's Table 3 cut to its Large block, and a reproduction of it in which A*_Local's
    paths are ``longer`` than ImiPath's and ImiPath explores ``imipath_nodes`` (A*_Local 100)."""
    import dataclasses

    from imipath.evaluation.experiments import PAPER_TABLES
    from imipath.evaluation.metrics import InstanceRecord
    from imipath.evaluation.report import summarize_records
    from imipath.evaluation.tables import Reproduction

    (table,) = [t for t in PAPER_TABLES if t.key == "tab:astar"]
    (block,) = [b for b in table.blocks if b.suite == "paper_large"]
    imi, base = block.reference, "astar_local"
    table = dataclasses.replace(table, blocks=(block,), ratios=((imi, base),))
    records = [
        InstanceRecord(
            suite="paper_large", instance=i, planner=p, status="solved", length=length + i,
            time_s=0.01, explored=nodes, steps=5, replans=1, turns=0,
        )
        for i in range(20)
        for p, length, nodes in ((imi, 10.0, imipath_nodes), (base, 10.0 + longer, 100))
    ]  # fmt: skip
    summary = summarize_records(
        records, [base, imi], suite="paper_large", version=1, checksum="c", reference=imi
    )
    rep = Reproduction(tables={table.slug: [summary]}, records={"paper_large": records})
    return rep, table


def test_the_verdict_counts_the_papers_findings_that_hold() -> None:
    from imipath.evaluation.tables import verdict

    rep, table = _astar_large(longer=1.0, imipath_nodes=40)  # what the paper found
    assert verdict(rep, [table]) == (
        "reproduced: 2 of the paper's 2 findings here (1 of 1 APL_p marks, 1 of 1 explored-node "
        "ratios on the paper's side of 1)",
        "not reproduced: 0",
    )
    rep, table = _astar_large(longer=0.0, imipath_nodes=150)  # what this reproduction finds
    first, second = verdict(rep, [table])
    assert first.startswith("reproduced: 0 of the paper's 2 findings here")
    assert second == (
        "not reproduced: 2, e.g. tab_astar Large imipath_astar_local@model=paper_astar / "
        "astar_local: explored 1.500x (paper 0.371x)"
        "; and 1 more"
    )


# --- The Python API: getting started, __all__, the API reference ------------------------------

GETTING_STARTED = ROOT / "docs" / "getting_started.md"


def test_getting_started_runs_as_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import re

    blocks = re.findall(r"```python\n(.*?)```", GETTING_STARTED.read_text(), flags=re.S)
    assert len(blocks) >= 5
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, object] = {}
    for block in blocks:
        exec(compile(block, str(GETTING_STARTED), "exec"), namespace)
    out = capsys.readouterr().out
    assert "refused: a numeric map must hold only 0 (free) and 1 (blocked)" in out
    assert "0 (0, 0) (2, 0) 23.41421356 23.41421356" in out  # the scenario's optimum, found


PUBLIC_MODULES = (
    "imipath.grid.formats",
    "imipath.grid.scenarios",
    "imipath.grid.core",
    "imipath.grid.moves",
    "imipath.planners",
    "imipath.planners.engine.result",
    "imipath.prior",
    "imipath.envs",
    "imipath.evaluation",
    "imipath.errors",
)


@pytest.mark.parametrize("name", PUBLIC_MODULES)
def test_public_modules_declare_all(name: str) -> None:
    import ast
    import importlib
    import inspect

    module = importlib.import_module(name)
    exported = set(module.__all__)
    assert all(hasattr(module, n) for n in exported), name
    defined = {
        node.name
        for node in ast.parse(inspect.getsource(module)).body
        if isinstance(node, ast.FunctionDef | ast.ClassDef) and not node.name.startswith("_")
    }
    assert defined <= exported, defined - exported


@pytest.mark.parametrize(
    "grid",
    [
        [[0, 0, 0], [1, 1, 0], [0, 0, 0]],
        np.array([[0, 0, 0], [1, 1, 0], [0, 0, 0]], dtype=np.int64),
        np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 0.0]]),
    ],
)
def test_plan_converts_lists_and_0_1_numbers_as_documented(grid: object) -> None:
    from imipath.planners import make_planner

    as_bool = np.array([[0, 0, 0], [1, 1, 0], [0, 0, 0]], dtype=bool)
    for name in ("astar_global", "astar_local", "dstar_lite"):
        planner = make_planner(name)
        assert planner.plan(grid, (0, 0), (2, 0)).path == planner.plan(as_bool, (0, 0), (2, 0)).path


@pytest.mark.parametrize(
    ("grid", "message"),
    [
        (np.array([[0, 2], [0, 0]]), "only 0 (free) and 1 (blocked)"),
        (np.array([[0.0, 0.5], [0.0, 0.0]]), "only 0 (free) and 1 (blocked)"),
        ([["."]], "booleans or 0/1 numbers"),
        (np.zeros(4, dtype=bool), "2-D array"),
    ],
)
def test_plan_refuses_other_grids_with_a_clear_error(grid: object, message: str) -> None:
    from imipath.errors import MapError
    from imipath.planners import make_planner

    with pytest.raises(MapError, match=re.escape(message)):
        make_planner("astar_global").plan(grid, (0, 0), (1, 1))


@pytest.mark.slow
def test_the_api_reference_builds_with_the_key_names(tmp_path: Path) -> None:
    pytest.importorskip("pdoc")
    text = GETTING_STARTED.read_text()
    command = text.split("<!-- api-command -->\n```bash\n", 1)[1].split("\n", 1)[0]
    args = command.split()
    assert args[0] == "pdoc" and args[-2:] == ["-o", "docs/api"]
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    run = subprocess.run(
        [sys.executable, "-m", "pdoc", *args[1:-2], "-o", str(tmp_path)],
        capture_output=True, text=True, env=env, check=False,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr[-2000:]
    pages = {
        "grid/scenarios.html": ("read_scen", "resolve_scen_map", "Scenario"),
        "grid/formats.html": ("load_map", "parse_ascii", "read_movingai_map"),
        "grid/core.html": ("validate_grid", "True = blocked"),
        "planners.html": ("make_planner", "PlanResult"),
        "envs.html": ("ENV_ID", "register_envs"),
    }
    for page, names in pages.items():
        html = (tmp_path / "imipath" / page).read_text()
        for name in names:
            assert name in html, (page, name)


# --- Plots: the ratio per scale, ours beside the paper's, with bands ---------------------------


def test_ratio_band_brackets_the_ratio_and_narrows_with_more_instances() -> None:
    from imipath.evaluation.stats import ratio_band

    rng = np.random.default_rng(3)
    den = rng.uniform(10, 30, size=400)
    num = den * rng.normal(0.9, 0.05, size=400)
    low, high = ratio_band(num, den, np.random.default_rng(0))
    assert low < num.sum() / den.sum() < high and high - low < 0.02
    few_low, few_high = ratio_band(num[:20], den[:20], np.random.default_rng(0))
    assert few_high - few_low > high - low
    assert all(np.isnan(ratio_band(num[:0], den[:0], np.random.default_rng(0))))


def test_ratio_points_pair_ours_with_the_paper(tmp_path: Path) -> None:
    from imipath.evaluation.plots import plot_ratios, ratio_points

    rep, table = _astar_large(longer=1.0, imipath_nodes=40)
    points = {p.measure: p for p in ratio_points(rep, [table])}
    assert set(points) == {"apl", "explored", "time"}
    apl = points["apl"]
    assert apl.pair == "imipath_astar_local / astar_local" and apl.scale == "Large"
    assert apl.ours == pytest.approx(
        sum(10.0 + i for i in range(20)) / sum(11.0 + i for i in range(20))
    )
    assert apl.low <= apl.ours <= apl.high
    assert apl.paper == pytest.approx(0.844, abs=1e-3)  # the paper's Table 3, Large
    assert points["explored"].ours == pytest.approx(0.4) and points["explored"].paper < 1
    paths = plot_ratios(list(points.values()), tmp_path)
    assert sorted(p.name for p in paths) == [
        "apl_ratio.png",
        "explored_ratio.png",
        "time_ratio.png",
    ]
    assert all(p.read_bytes()[:4] == b"\x89PNG" for p in paths)


def test_the_published_page_redraws_its_plots_from_its_table(tmp_path: Path) -> None:
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "plot_page", ROOT / "scripts" / "plot_results_page.py"
    )
    assert spec is not None and spec.loader is not None
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    points = script.read_points(ROOT / "docs" / "results.md")
    pairs = {p.pair for p in points}
    assert "imipath_astar_local / astar_local" in pairs
    assert not any(p.pair.split(" / ")[1].startswith("imipath_") for p in points)
    large = next(
        p
        for p in points
        if p.pair.startswith("imipath_astar_local") and p.scale == "Large" and p.measure == "apl"
    )
    assert large.paper == pytest.approx(0.844) and np.isnan(large.low)
