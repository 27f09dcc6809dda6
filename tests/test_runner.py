"""The benchmark runner end to end: files, columns, resume, worker-count independence, CLI."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest

from imipath.cli.main import main
from imipath.errors import ConfigError
from imipath.evaluation.builders import load_suite
from imipath.evaluation.metrics import INSTANCE_COLUMNS, POGEMA_COLUMNS
from imipath.evaluation.report import SUMMARY_COLUMNS
from imipath.evaluation.runner import read_instances, run_bench, shared_options
from imipath.planners import PlanResult, make_planner
from imipath.planners.engine import registry as planner_registry
from imipath.registry import Entry


@dataclass(frozen=True, kw_only=True)
class CountingPlanner:
    """A*_Global that appends one line per call to ``log`` (visible across processes)."""

    log: str
    fail_at: int = -1

    @property
    def name(self) -> str:
        return "counting"

    def plan(
        self, grid: np.ndarray, start: tuple[int, int], goal: tuple[int, int], *, rng=None
    ) -> PlanResult:
        with open(self.log, "a") as fh:
            fh.write(f"{grid.shape[0]}x{grid.shape[1]} {start} {goal}\n")
        if start[0] == self.fail_at:
            raise RuntimeError("planner bug")
        return make_planner("astar_global").plan(grid, start, goal, rng=rng)


@pytest.fixture()
def counting(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(
        planner_registry.PLANNERS._entries, "counting", Entry("counting", CountingPlanner)
    )


def _calls(log: Path) -> list[str]:
    """Logged queries, without the warm-up call on the 5x5 map."""
    if not log.is_file():
        return []
    return [line for line in log.read_text().splitlines() if not line.startswith("5x5 ")]


def _no_time(rows: list) -> list:
    return [{**r.to_row(), "time_s": None} for r in rows]


SUITE = load_suite("small").head(5)


def test_end_to_end_resume_and_worker_independence(tmp_path: Path, counting: None) -> None:
    log = tmp_path / "calls.log"
    planners = ["astar_global", "counting"]
    opts = {"counting": {"log": str(log)}}
    out = tmp_path / "run"
    first = run_bench(
        SUITE, planners, out, workers=2, reference="astar_global", planner_options=opts
    )
    for name in ("instances.csv", "summary.csv", "summary.md", "config.json"):
        assert (out / name).is_file()
    with (out / "instances.csv").open() as fh:
        reader = csv.DictReader(fh)
        assert tuple(reader.fieldnames or ()) == INSTANCE_COLUMNS
        rows = list(reader)
    assert [(int(r["instance"]), r["planner"]) for r in rows] == [
        (i, p) for i in range(5) for p in planners
    ]
    with (out / "summary.csv").open(encoding="utf-8") as fh:
        summary_rows = list(csv.DictReader(fh))
    assert tuple(summary_rows[0]) == SUMMARY_COLUMNS
    assert [r["apl_p"] for r in summary_rows] == ["", "≈"]  # same paths as the reference
    config = json.loads((out / "config.json").read_text())
    suite = {"name": "small", "version": SUITE.version, "checksum": SUITE.checksum}
    assert config["suite"] == suite
    assert config["n"] == 5 and config["limit"] == 5
    assert len(_calls(log)) == 5

    # Drop the rows of instances 1 and 3, rerun: only those two are recomputed.
    before = read_instances(out / "instances.csv")
    kept = [r for r in before if r.instance not in (1, 3)]
    with (out / "instances.csv").open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=INSTANCE_COLUMNS)
        writer.writeheader()
        writer.writerows(r.to_row() for r in kept)
    log.unlink()
    second = run_bench(
        SUITE, planners, out, workers=2, reference="astar_global", planner_options=opts
    )
    starts = sorted(SUITE.instances[i].start for i in (1, 3))
    assert sorted(_calls(log)) == sorted(
        f"15x15 {SUITE.instances[i].start} {SUITE.instances[i].goal}" for i in (1, 3)
    ), starts
    after = {r.key: r for r in read_instances(out / "instances.csv")}
    assert all(after[r.key] == r for r in kept)  # kept rows untouched (time_s included)
    assert len(after) == 10

    # A fresh run in one process gives the same table (times aside) and the same rows.
    fresh = run_bench(
        SUITE,
        planners,
        tmp_path / "fresh",
        workers=1,
        reference="astar_global",
        planner_options=opts,
    )
    for a, b, c in zip(first.rows, second.rows, fresh.rows, strict=True):
        for field in ("apl_mean", "apl_sd", "sr_pct", "explored_mean", "explored_sd", "apl_p"):
            assert getattr(a, field) == getattr(b, field) == getattr(c, field)
    assert _no_time(read_instances(tmp_path / "fresh" / "instances.csv")) == _no_time(
        sorted(after.values(), key=lambda r: (r.instance, planners.index(r.planner)))
    )

    # Another configuration in the same folder is refused; --restart discards it.
    with pytest.raises(ConfigError, match="restart"):
        run_bench(SUITE, ["astar_global"], out, workers=1)
    third = run_bench(SUITE, ["astar_global"], out, workers=1, restart=True)
    assert len(read_instances(out / "instances.csv")) == 5
    assert third.rows[0].apl_mean == first.rows[0].apl_mean


def test_failure_keeps_finished_rows(tmp_path: Path, counting: None) -> None:
    log = tmp_path / "calls.log"
    fail_at = SUITE.instances[3].start[0]
    assert fail_at not in [SUITE.instances[i].start[0] for i in range(3)]
    opts = {"counting": {"log": str(log), "fail_at": fail_at}}
    with pytest.raises(RuntimeError, match="planner bug"):
        run_bench(SUITE, ["counting"], tmp_path / "run", planner_options=opts)
    done = read_instances(tmp_path / "run" / "instances.csv")
    assert [r.instance for r in done] == [0, 1, 2]


def test_bad_arguments(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="workers"):
        run_bench(SUITE, ["astar_global"], tmp_path, workers=0)
    with pytest.raises(ConfigError, match="twice"):
        run_bench(SUITE, ["astar_global", "astar_global"], tmp_path)
    with pytest.raises(ConfigError, match="reference"):
        run_bench(SUITE, ["astar_global"], tmp_path, reference="other")
    with pytest.raises(ConfigError, match="unknown planner"):
        run_bench(SUITE, ["no_such_planner"], tmp_path)
    assert shared_options(["astar_global"], fov=11, memory=None) == {"astar_global": {}}


def test_cli_bench(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "--list"]) == 0
    listing = capsys.readouterr().out
    assert "large" in listing and "movingai32" in listing
    out = tmp_path / "cli"
    code = main(
        [
            "bench",
            "--suite",
            "fov",
            "--planners",
            "astar_global",
            "--out",
            str(out),
            "--limit",
            "3",
            "--fov",
            "11",
        ]
    )
    assert code == 0
    table = capsys.readouterr().out
    assert "| Method | APL ± SD | Time(s) | SR(%) | Explored Nodes | APL_p |" in table
    assert "| astar_global | " in table
    assert len(read_instances(out / "instances.csv")) == 3
    assert main(["bench", "--suite", "nope", "--planners", "astar_global", "--out", "x"]) == 2
    assert "unknown suite" in capsys.readouterr().err
    assert main(["bench", "--suite", "fov"]) == 2


def test_a_small_run_stays_in_this_process(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from imipath.evaluation import runner

    def no_pool(*args: object, **kwargs: object) -> None:
        raise AssertionError("a run of at most IN_PROCESS_ROWS rows started worker processes")

    monkeypatch.setattr(runner, "run_unordered", no_pool)
    small, pair = load_suite("small"), ["astar_global", "astar_local"]
    run_bench(small.head(runner.IN_PROCESS_ROWS // 2), pair, tmp_path / "small", workers=2)
    assert len(read_instances(tmp_path / "small" / "instances.csv")) == runner.IN_PROCESS_ROWS
    with pytest.raises(AssertionError, match="worker processes"):
        run_bench(small.head(runner.IN_PROCESS_ROWS // 2 + 1), pair, tmp_path / "big", workers=2)


def test_a_pogema_suite_adds_pogemas_columns_from_the_records(tmp_path: Path) -> None:
    """A suite with ``metrics="pogema"`` (here ``small``'s maps, no POGEMA needed): summary.csv
    and summary.md carry ISR, CSR, SoC and makespan, SoC read from instances.csv (steps when
    solved, the planner's step budget when not: ``max_steps``, default H * W)."""
    suite = replace(SUITE, metrics="pogema")
    planners = ["astar_global", "astar_local@max_steps=6", "astar_local"]
    summary = run_bench(suite, planners, tmp_path)
    with (tmp_path / "summary.csv").open(encoding="utf-8") as fh:
        table = {r["planner"]: r for r in csv.DictReader(fh)}
    assert tuple(next(iter(table.values()))) == SUMMARY_COLUMNS + POGEMA_COLUMNS
    budgets = {"astar_global": "", "astar_local@max_steps=6": "6", "astar_local": str(15 * 15)}
    assert {p: r["step_budget"] for p, r in table.items()} == budgets
    rows = read_instances(tmp_path / "instances.csv")
    for planner in planners:
        mine = [r for r in rows if r.planner == planner]
        budget = int(budgets[planner] or 0)
        soc = [r.steps if r.solved else budget for r in mine]
        assert float(table[planner]["soc_mean"]) == pytest.approx(sum(soc) / len(soc))
        assert table[planner]["makespan_mean"] == table[planner]["soc_mean"]
        sr = sum(r.solved for r in mine) / len(mine)
        assert float(table[planner]["isr"]) == float(table[planner]["csr"]) == pytest.approx(sr)
    assert float(table["astar_local@max_steps=6"]["isr"]) < 1.0  # 6 steps cannot solve all
    md = (tmp_path / "summary.md").read_text(encoding="utf-8")
    assert md == summary.to_markdown()
    assert "| ISR | CSR | SoC | makespan | APL_p |" in md and "makespan = SoC" in md
    plain = run_bench(SUITE, planners, tmp_path / "plain")
    assert "ISR" not in plain.to_markdown()
    with (tmp_path / "plain" / "summary.csv").open(encoding="utf-8") as fh:
        assert tuple(next(csv.DictReader(fh))) == SUMMARY_COLUMNS
    with pytest.raises(ConfigError, match="unknown metric columns"):
        run_bench(replace(SUITE, metrics="mapf"), planners, tmp_path / "bad")
    assert not (tmp_path / "bad").exists()
