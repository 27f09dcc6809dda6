"""The paper's tables as experiments, and the reproduction pipeline end to end (tiny)."""

from __future__ import annotations

from pathlib import Path

import pytest

from imipath.evaluation.experiments import (
    BEYOND_PAPER,
    PAPER_TABLES,
    SCALES,
    Block,
    TableSpec,
    paper_method,
    paper_results,
    suite_planners,
)
from imipath.evaluation.reproduce import (
    reproduce,
    table_latex,
    table_markdown,
)


def test_paper_results_hold_every_published_row() -> None:
    rows = paper_results()
    assert len(rows) == 74
    pf = rows[("tab:aco_large", "Large", "ImiPath_PFACO")]
    assert (pf.apl_mean, pf.apl_sd, pf.sr_pct) == (19.097, 10.330, 100.0)
    a = rows[("tab:astar", "Large", "A*_Local")]
    assert a.explored_mean == pytest.approx(242.61)


def test_every_paper_row_has_a_counterpart_or_a_reason() -> None:
    published = paper_results()
    ours = {
        (t.key, SCALES[b.suite], paper_method(t.key, p))
        for t in PAPER_TABLES
        for b in t.blocks
        for p in b.planners
    }
    for table, scale, method in published:
        if table == "tab:dynamic":
            continue  # dynamic scenes come with the STOP action
        if method in ("WA*+CF", "FS+PPM"):
            continue  # listed in NOT_REPRODUCED
        assert (table, scale, method) in ours, (table, scale, method)


def test_every_counterpart_names_a_published_row_at_paper_scales() -> None:
    published = paper_results()
    for t in PAPER_TABLES:
        for b in t.blocks:
            if b.suite == "x64":
                continue
            for p in b.planners:
                if p in BEYOND_PAPER:
                    continue
                key = (t.key, SCALES[b.suite], paper_method(t.key, p))
                assert key in published, key


def test_suite_planners_is_the_union_in_order() -> None:
    t = TableSpec(
        key="t",
        caption="t",
        blocks=(
            Block(suite="fov", planners=("a", "b"), reference=None),
            Block(suite="fov", planners=("b", "c"), reference=None),
            Block(suite="small", planners=("a",), reference=None),
        ),
    )
    assert suite_planners((t,)) == {"fov": ("a", "b", "c"), "small": ("a",)}


def test_reproduce_end_to_end_quick(tmp_path: Path) -> None:
    table = TableSpec(
        key="tab:astar",
        caption="tiny",
        blocks=(
            Block(
                suite="small",
                planners=("astar_local", "astar_global", "not_a_planner"),
                reference="astar_global",
                explored=True,
            ),
        ),
        ratios=(("astar_global", "astar_local"),),
    )
    rep, page = reproduce(tmp_path, quick=True, workers=1, tables=(table,), command="test")
    assert any("not_a_planner" in s for s in rep.skipped)
    (summary,) = rep.tables["tab:astar"]
    assert [r.planner for r in summary.rows] == ["astar_local", "astar_global"]
    assert summary.row("astar_global").sr_pct == 100.0
    assert summary.row("astar_global").n == 10
    text = page.read_text()
    assert "Command: `test`" in text and "| astar_local |" in text
    for ext in ("csv", "md", "tex"):
        assert (tmp_path / "tables" / f"tab_astar.{ext}").is_file()
    tex = (tmp_path / "tables" / "tab_astar.tex").read_text()
    assert r"\begin{tabular}" in tex and r"\bottomrule" in tex
    side = (tmp_path / "side_by_side.md").read_text()
    # A*_Local at Small has a published row: its paper APL must appear next to ours.
    assert "9.318 ± 4.178" in side
    assert "astar_global / astar_local" in side
    assert sorted(p.name for p in (tmp_path / "plots").iterdir()) == [
        "apl_per_scale.png",
        "explored_per_scale.png",
        "sr_per_scale.png",
        "time_per_scale.png",
    ]
    # A rerun resumes: nothing is recomputed, so the rows stay identical.
    before = (tmp_path / "runs" / "small" / "astar_local" / "instances.csv").read_text()
    reproduce(tmp_path, quick=True, workers=1, tables=(table,), command="test")
    assert (tmp_path / "runs" / "small" / "astar_local" / "instances.csv").read_text() == before
    assert "astar_local" in table_markdown(table, rep.tables["tab:astar"])
    assert table_latex(table, rep.tables["tab:astar"]).count(r"\\") >= 3


def test_reproduce_quick_cli_smoke(tmp_path: Path) -> None:
    """`imipath reproduce --quick` over the paper's tables: every table and output is written."""
    from imipath.cli.main import main

    out = tmp_path / "rq"
    code = main(["reproduce", "--out", str(out), "--quick", "--workers", "1", "--no-progress"])
    assert code == 0
    for key in ("tab_aco_small_medium", "tab_aco_large", "tab_astar", "tab_hybrid_type2",
                "tab_hybrid_type1"):  # fmt: skip
        assert (out / "tables" / f"{key}.md").is_file(), key
    page = (out / "results.md").read_text()
    assert "Instances per suite: 10" in page
    assert "ImiPath / its baseline" in page


def test_paired_apl_ratio_uses_only_instances_both_solved() -> None:
    from imipath.evaluation.metrics import InstanceRecord
    from imipath.evaluation.reproduce import paired_apl_ratio

    def rec(planner: str, i: int, status: str, length: float) -> InstanceRecord:
        return InstanceRecord(suite="s", instance=i, planner=planner, status=status,
                              length=length, time_s=0.0, expansions=0, steps=0, turns=0,
                              replans=0)  # fmt: skip

    records = [
        rec("imi", 0, "solved", 10.0), rec("base", 0, "solved", 20.0),
        rec("imi", 1, "solved", 30.0), rec("base", 1, "no_path", 0.0),
        rec("imi", 2, "solved", 5.0), rec("base", 2, "solved", 5.0),
    ]  # fmt: skip
    assert paired_apl_ratio(records, "imi", "base") == (15.0 / 25.0, 2)
    assert paired_apl_ratio(records[:1], "imi", "base")[1] == 0
