"""The paper's tables as experiments, and the reproduction pipeline end to end (tiny)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from imipath.evaluation.experiments import (
    BENCHMARKS,
    BEYOND_PAPER,
    DETERMINISTIC_MODEL,
    DYNAMIC_TABLE,
    GENERATED_TABLES,
    PAPER_TABLES,
    SCALES,
    STOCHASTIC_MODEL,
    Block,
    TableSpec,
    paper_method,
    paper_results,
    suite_planners,
)
from imipath.evaluation.fair import FAIR_COLUMNS, fair_row
from imipath.evaluation.reproduce import UNSEEN_CAPTION, reproduce
from imipath.evaluation.tables import table_latex, table_markdown


def test_paper_results_hold_every_published_row() -> None:
    rows = paper_results()
    assert len(rows) == 74
    pf = rows[("tab:aco_large", "Large", "ImiPath_PFACO")]
    assert (pf.apl_mean, pf.apl_sd, pf.sr_pct) == (19.097, 10.330, 100.0)
    a = rows[("tab:astar", "Large", "A*_Local")]
    assert a.explored_mean == pytest.approx(242.61)


@pytest.mark.parametrize("tables", [PAPER_TABLES, GENERATED_TABLES])
def test_every_paper_row_has_a_counterpart_or_a_reason(tables: tuple[TableSpec, ...]) -> None:
    published = paper_results()
    ours = {
        (t.key, SCALES[b.suite], paper_method(t.key, p))
        for t in (*tables, DYNAMIC_TABLE)
        for b in t.blocks
        for p in b.planners
    }
    for table, scale, method in published:
        assert (table, scale, method) in ours, (table, scale, method)


def test_every_counterpart_names_a_published_row_at_paper_scales() -> None:
    published = paper_results()
    for t in PAPER_TABLES:
        for b in t.blocks:
            if SCALES[b.suite] == "64x64":
                continue
            for p in b.planners:
                if p in BEYOND_PAPER:
                    continue
                key = (t.key, SCALES[b.suite], paper_method(t.key, p))
                assert key in published, key


def test_paper_protocol_runs_on_the_paper_suites_with_the_paper_models() -> None:
    assert BENCHMARKS["paper"] == {
        "fov": "paper_fov", "small": "paper_small", "medium": "paper_medium",
        "medium_large": "paper_medium_large", "large": "paper_large",
    }  # fmt: skip
    for t in PAPER_TABLES:
        assert {b.suite for b in t.blocks} <= set(BENCHMARKS["paper"].values())
        deterministic = t.key in ("tab:astar", "tab:hybrid_type2")
        for b in t.blocks:
            for spec in b.planners + tuple(p for pair in b.fair for p in pair):
                if "imipath" in spec or "stapnet" in spec:  # every learned row names its model
                    model = DETERMINISTIC_MODEL if deterministic else STOCHASTIC_MODEL
                    assert spec.endswith(f"@model={model}"), spec
    slugs = [t.slug for t in (*PAPER_TABLES, *GENERATED_TABLES)]
    assert len(set(slugs)) == len(slugs) and "tab_astar__generated" in slugs


def test_suite_planners_is_the_union_in_order() -> None:
    t = TableSpec(
        key="t",
        caption="t",
        blocks=(
            Block(suite="fov", planners=("a", "b"), reference=None),
            Block(suite="fov", planners=("b", "c"), reference=None),
            Block(suite="small", planners=("a",), reference=None, fair=(("d", "a"),)),
        ),
    )
    assert suite_planners((t,)) == {"fov": ("a", "b", "c"), "small": ("a", "d")}


UNIFORM_RHO1 = "imipath_astar_local@escape=unvisited@model=uniform@rho=1"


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
                fair=(("astar_local@escape=unvisited", UNIFORM_RHO1),),
            ),
        ),
        ratios=(("astar_global", "astar_local"),),
    )
    rep, page = reproduce(tmp_path, quick=True, workers=1, tables=(table,), command="test")
    assert any("not_a_planner" in s for s in rep.skipped)
    (summary,) = rep.tables["tab_astar"]
    assert [r.planner for r in summary.rows] == ["astar_local", "astar_global"]
    assert summary.row("astar_global").sr_pct == 100.0
    assert summary.row("astar_global").n == 10
    text = page.read_text()
    assert "Command: `test`" in text and "| astar_local |" in text
    verdict = text.split("### Verdict\n\n", 1)[1].splitlines()
    assert verdict[0].startswith("- reproduced: ") and verdict[1].startswith("- not reproduced: ")
    assert " 0 instances" not in text  # no empty table
    for ext in ("csv", "md", "tex"):
        assert (tmp_path / "tables" / f"tab_astar.{ext}").is_file()
    tex = (tmp_path / "tables" / "tab_astar.tex").read_text()
    assert r"\begin{tabular}" in tex and r"\bottomrule" in tex
    side = (tmp_path / "side_by_side.md").read_text()
    # A*_Local at Small has a published row: its paper APL must appear next to ours.
    assert "9.318 ± 4.178" in side
    assert "astar_global / astar_local" in side
    # A uniform prior with rho = 1 is A*_Local itself: every ratio is 1, the mark `≈`.
    with open(tmp_path / "fair.csv") as fh:
        (fair,) = list(csv.DictReader(fh))
    assert tuple(fair) == FAIR_COLUMNS
    assert fair["imipath"] == UNIFORM_RHO1
    assert (fair["apl_ratio"], fair["explored_ratio"]) == ("1.0000", "1.0000")
    assert fair["sr_baseline"] == fair["sr_imipath"]
    assert fair["mark"] == ("≈" if int(fair["sr_baseline"]) > 95 else "×")
    assert fair["recovery"] == "unvisited"
    assert "Like for like" in text
    assert sorted(p.name for p in (tmp_path / "plots").iterdir()) == [
        "apl_ratio.png",
        "explored_ratio.png",
        "time_ratio.png",
    ]
    # A rerun resumes: nothing is recomputed, so the rows stay identical.
    before = (tmp_path / "runs" / "small" / "astar_local" / "instances.csv").read_text()
    again, page = reproduce(tmp_path, quick=True, workers=1, tables=(table,), command="test")
    assert (tmp_path / "runs" / "small" / "astar_local" / "instances.csv").read_text() == before
    # the wall time of a resumed folder is the sum over its calls, this call's share named
    walls = json.loads((tmp_path / "wall.json").read_text())["walls_s"]
    assert len(walls) == 2 and walls[-1] == round(again.wall_s, 1)
    assert f"over 2 calls into this folder (this one: {walls[-1] / 60:.1f} min)" in page.read_text()
    assert "astar_local" in table_markdown(table, rep.tables["tab_astar"])
    assert table_latex(table, rep.tables["tab_astar"]).count(r"\\") >= 3


def test_reproduce_quick_cli_smoke(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`imipath reproduce --quick` over the paper's tables: every table and output is written,
    and the command ends with its verdict: what reproduced, what did not, where to read."""
    from imipath.cli.main import main

    out = tmp_path / "rq"
    code = main(["reproduce", "--out", str(out), "--quick", "--workers", "1", "--no-progress"])
    assert code == 0
    last = capsys.readouterr().out.splitlines()[-3:]
    assert last[0].startswith("reproduced: ") and last[1].startswith("not reproduced: ")
    assert last[2].startswith(f"read: {out / 'results.md'}")
    with open(out / "fair.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert rows and tuple(rows[0]) == FAIR_COLUMNS
    assert {r["suite"] for r in rows} == set(BENCHMARKS["paper"].values())
    for key in ("tab_aco_small_medium", "tab_aco_large", "tab_astar", "tab_hybrid_type2",
                "tab_hybrid_type1"):  # fmt: skip
        assert (out / "tables" / f"{key}.md").is_file(), key
    page = (out / "results.md").read_text()
    assert "Instances per suite: 10" in page
    assert "ImiPath / its baseline" in page
    # paper_fov and paper_small keep grids that are windows of training maps: their tables are
    # given again over the other instances
    assert page.count(UNSEEN_CAPTION) >= 1 and "unseen grids" in page


def test_publish_inserts_the_reading_from_its_own_file(tmp_path: Path) -> None:
    from imipath.cli.reproduce import publish

    page = tmp_path / "out" / "results.md"
    (tmp_path / "out" / "plots").mkdir(parents=True)
    (tmp_path / "out" / "plots" / "apl_per_scale.png").write_bytes(b"png")
    page.write_text("# R\n\n- Command: `x`\n\n### Table 3\n\n![a](plots/apl_per_scale.png)\n")
    dest = tmp_path / "docs" / "results.md"
    dest.parent.mkdir()
    publish(page, dest)
    assert "Reading" not in dest.read_text()
    (tmp_path / "docs" / "results_reading.md").write_text("## Reading\n\nOurs.\n")
    publish(page, dest)
    text = dest.read_text()
    assert text.index("## Reading") < text.index("### Table 3")
    assert "](results_plots/apl_per_scale.png)" in text
    assert (tmp_path / "docs" / "results_plots" / "apl_per_scale.png").read_bytes() == b"png"


def test_paired_apl_ratio_uses_only_instances_both_solved() -> None:
    from imipath.evaluation.metrics import InstanceRecord
    from imipath.evaluation.tables import paired_apl_ratio

    def rec(planner: str, i: int, status: str, length: float) -> InstanceRecord:
        return InstanceRecord(suite="s", instance=i, planner=planner, status=status,
                              length=length, time_s=0.0, explored=0, steps=0, turns=0,
                              replans=0)  # fmt: skip

    records = [
        rec("imi", 0, "solved", 10.0), rec("base", 0, "solved", 20.0),
        rec("imi", 1, "solved", 30.0), rec("base", 1, "no_path", 0.0),
        rec("imi", 2, "solved", 5.0), rec("base", 2, "solved", 5.0),
    ]  # fmt: skip
    assert paired_apl_ratio(records, "imi", "base") == (15.0 / 25.0, 2)
    assert paired_apl_ratio(records[:1], "imi", "base")[1] == 0


def _rec(planner: str, i: int, status: str, length: float, explored: int = 10, time_s: float = 1.0):
    from imipath.evaluation.metrics import InstanceRecord

    return InstanceRecord(suite="s", instance=i, planner=planner, status=status, length=length,
                          time_s=time_s, explored=explored, steps=0, turns=0,
                          replans=1)  # fmt: skip


def test_fair_row_pairs_ratios_and_marks() -> None:
    base, imi = "astar_local@escape=unvisited", "imipath_astar_local@escape=unvisited@model=uniform"
    records = [_rec(base, i, "solved", 10.0 + i, 20, 1.0) for i in range(20)]
    records += [_rec(imi, i, "solved", 9.0 + i, 5, 3.0) for i in range(19)]
    records.append(_rec(imi, 19, "max_steps", 50.0, 500, 9.0))  # not paired
    row = fair_row("s", base, imi, records)
    assert row is not None
    assert row.n_paired == 19 and (row.sr_baseline, row.sr_imipath) == (100.0, 95.0)
    lb = [10.0 + i for i in range(19)]
    assert row.apl_ratio == pytest.approx(sum(x - 1 for x in lb) / sum(lb))
    assert row.apl_median_ratio == pytest.approx(sorted((x - 1) / x for x in lb)[9])
    assert (row.explored_ratio, row.time_ratio) == (0.25, 3.0)
    assert row.wilcoxon_p < 0.05
    assert row.mark == "×"  # 95% is not enough: the paper's rule
    records[-1] = _rec(imi, 19, "solved", 28.0, 5, 3.0)
    row = fair_row("s", base, imi, records)
    assert row is not None and row.mark == "▲" and row.n_paired == 20  # the baseline longer
    assert fair_row("s", base, "stapnet", records) is None  # did not run


def test_fair_row_refuses_pairs_with_different_recoveries() -> None:
    from imipath.errors import ConfigError

    base, imi = "astar_local@escape=none", "astar_local@escape=unvisited"
    records = [_rec(base, 0, "solved", 5.0), _rec(imi, 0, "solved", 5.0)]
    with pytest.raises(ConfigError, match="recovery rule"):
        fair_row("s", base, imi, records)


def test_only_suites_keeps_the_blocks_of_those_suites() -> None:
    from imipath.cli.reproduce import only_suites, select_tables
    from imipath.errors import ConfigError

    tables = only_suites(select_tables("tab_astar,tab_aco_large"), ["paper_large", "paper_fov"])
    assert [(t.slug, [b.suite for b in t.blocks]) for t in tables] == [
        ("tab_astar", ["paper_fov", "paper_large"]),
        ("tab_aco_large", ["paper_large"]),
    ]
    with pytest.raises(ConfigError, match="not a suite of the chosen tables"):
        only_suites(select_tables("tab_astar"), ["x64"])
