"""Metrics, significance marks and the summary table on hand-made rows."""

from __future__ import annotations

import math

import numpy as np
import pytest

from imipath.errors import ConfigError
from imipath.evaluation.metrics import (
    InstanceRecord,
    count_turns,
    pogema_metrics,
    pogema_soc,
    summarize,
)
from imipath.evaluation.report import summarize_records
from imipath.evaluation.stats import Mark, significance_mark


def rec(
    instance: int,
    length: float,
    *,
    planner: str = "p",
    solved: bool = True,
    explored: int = 10,
    time_s: float = 0.5,
    steps: int = 4,
    turns: int = 1,
    waits: int = 0,
) -> InstanceRecord:
    return InstanceRecord(
        suite="s",
        instance=instance,
        planner=planner,
        status="solved" if solved else "max_steps",
        length=length,
        time_s=time_s,
        explored=explored,
        steps=steps,
        turns=turns,
        replans=0,
        waits=waits,
    )


def test_count_turns() -> None:
    assert count_turns([(0, 0)]) == 0
    assert count_turns([(0, 0), (0, 1), (0, 2), (0, 3)]) == 0
    assert count_turns([(0, 0), (0, 1), (1, 1), (2, 1)]) == 1
    assert count_turns([(0, 0), (1, 1), (1, 2), (2, 3), (2, 4)]) == 3


def test_summarize_sd_ddof1_and_sr() -> None:
    rows = [
        rec(0, 1.0, explored=10, time_s=1.0, steps=1, turns=0),
        rec(1, 2.0, explored=20, time_s=2.0, steps=2, turns=2),
        rec(2, 3.0, explored=30, time_s=3.0, steps=3, turns=4),
        rec(3, 99.0, solved=False, explored=40, time_s=6.0, steps=50, turns=9),
    ]
    m = summarize(rows)
    assert (m.n, m.solved, m.sr_pct) == (4, 3, 75.0)
    assert m.apl_mean == pytest.approx(2.0)
    assert m.apl_sd == pytest.approx(1.0)  # ddof=1 over successes; ddof=0 would give 0.816
    assert m.time_s == pytest.approx(3.0)  # all instances
    assert m.explored_mean == pytest.approx(25.0)
    assert m.explored_sd == pytest.approx(np.std([10, 20, 30, 40], ddof=1))
    assert m.steps_mean == pytest.approx(2.0) and m.turns_mean == pytest.approx(2.0)


def test_summarize_edge_cases() -> None:
    one = summarize([rec(0, 5.0), rec(1, 1.0, solved=False)])
    assert one.apl_mean == 5.0 and math.isnan(one.apl_sd) and one.sr_pct == 50.0
    none = summarize([rec(0, 1.0, solved=False)])
    assert math.isnan(none.apl_mean) and none.sr_pct == 0.0
    with pytest.raises(ConfigError):
        summarize([])
    with pytest.raises(ConfigError, match="one planner"):
        summarize([rec(0, 1.0, planner="a"), rec(1, 1.0, planner="b")])


def test_record_round_trips_through_csv_row() -> None:
    r = rec(7, 10.242640687119286, time_s=2.066599995487195e-05, steps=9)
    assert InstanceRecord.from_row(r.to_row()) == r
    with pytest.raises(ConfigError):
        InstanceRecord.from_row({**r.to_row(), "status": "maybe"})
    for steps in (7, 11):  # 10.24 is at least 8 moves and at most 10
        with pytest.raises(ConfigError, match="cannot be walked"):
            InstanceRecord.from_row({**r.to_row(), "steps": str(steps)})


def _lengths(values: list[float]) -> dict[int, float]:
    return dict(enumerate(values))


REF = [10.0 + 0.5 * i for i in range(30)]


def test_mark_identical_is_approx() -> None:
    mark = significance_mark(
        _lengths(REF), _lengths(REF), baseline_sr_pct=100.0, reference_sr_pct=100.0
    )
    assert mark is Mark.NO_DIFFERENCE
    noisy = [x + 1e-13 for x in REF]  # float noise of summing sqrt(2) in another order
    assert (
        significance_mark(
            _lengths(noisy), _lengths(REF), baseline_sr_pct=100.0, reference_sr_pct=100.0
        )
        is Mark.NO_DIFFERENCE
    )


def test_mark_directions() -> None:
    longer = [x + 1.0 + 0.01 * i for i, x in enumerate(REF)]
    shorter = [x - 1.0 - 0.01 * i for i, x in enumerate(REF)]
    kw = {"baseline_sr_pct": 100.0, "reference_sr_pct": 100.0}
    assert significance_mark(_lengths(longer), _lengths(REF), **kw) is Mark.REFERENCE_SHORTER
    assert significance_mark(_lengths(shorter), _lengths(REF), **kw) is Mark.BASELINE_SHORTER
    mixed = [x + (0.3 if i % 2 else -0.3) for i, x in enumerate(REF)]
    assert significance_mark(_lengths(mixed), _lengths(REF), **kw) is Mark.NO_DIFFERENCE


def test_mark_pairs_only_common_instances() -> None:
    # The baseline solved only the first 20 instances; on those it is longer by a constant.
    base = {i: REF[i] + 2.0 for i in range(20)}
    mark = significance_mark(base, _lengths(REF), baseline_sr_pct=96.0, reference_sr_pct=100.0)
    assert mark is Mark.REFERENCE_SHORTER


def test_mark_low_success_rate() -> None:
    shorter = [x - 1.0 for x in REF]
    for b, r in ((94.0, 100.0), (100.0, 94.9), (95.0, 100.0), (100.0, 95.0)):
        assert (
            significance_mark(
                _lengths(shorter), _lengths(REF), baseline_sr_pct=b, reference_sr_pct=r
            )
            is Mark.UNRELIABLE
        ), (b, r)  # the paper marks 95% itself `×`
    assert (
        significance_mark(
            _lengths(shorter), _lengths(REF), baseline_sr_pct=96.0, reference_sr_pct=96.0
        )
        is Mark.BASELINE_SHORTER
    )


def test_summary_table_layout_and_reference_mark() -> None:
    rows = [rec(i, REF[i], planner="ref") for i in range(30)]
    rows += [rec(i, REF[i] + 1.0 + 0.01 * i, planner="base") for i in range(30)]
    rows += [rec(i, REF[i], planner="weak", solved=i < 20) for i in range(30)]
    s = summarize_records(
        rows, ["base", "weak", "ref"], suite="s", version=1, checksum="ab" * 32, reference="ref"
    )
    assert [r.apl_p for r in s.rows] == ["▲", "×", ""]
    md = s.to_markdown().splitlines()
    assert md[2] == "| Method | APL ± SD | Time(s) | SR(%) | Explored Nodes | APL_p |"
    assert md[4].startswith("| base | ") and md[4].endswith(" | ▲ |")
    ref_row = s.row("ref")
    assert md[6] == (
        f"| ref | {ref_row.apl_mean:.3f} ± {ref_row.apl_sd:.3f} | 0.5 | 100.0 | 10.00 ± 0.00 |  |"
    )
    with pytest.raises(ConfigError, match="reference"):
        summarize_records(rows, ["base"], suite="s", version=1, checksum="", reference="ref")
    no_ref = summarize_records(rows, ["base", "ref"], suite="s", version=1, checksum="")
    assert [r.apl_p for r in no_ref.rows] == ["", ""]


def test_pogema_soc_counts_waits_and_the_budget_of_a_failure() -> None:
    """POGEMA's SoC of one agent: its actions (waits included) when it arrives, the whole step
    budget when it does not; ISR = CSR = the success rate; makespan = SoC."""
    assert pogema_soc(rec(0, 4.0, steps=6, waits=2), 50) == 6.0
    assert pogema_soc(rec(0, 3.0, solved=False, steps=3), 50) == 50.0
    assert math.isnan(pogema_soc(rec(0, 3.0, solved=False, steps=3), None))
    assert pogema_soc(rec(0, 4.0, steps=4), None) == 4.0
    rows = [rec(0, 4.0, steps=6, waits=2), rec(1, 5.0, steps=5), rec(2, 3.0, solved=False)]
    m = pogema_metrics(rows, 50)
    assert (m.isr, m.csr, m.n, m.step_budget) == (2 / 3, 2 / 3, 3, 50)
    assert m.soc_mean == m.makespan_mean == pytest.approx((6 + 5 + 50) / 3)
    assert math.isnan(pogema_metrics(rows, None).soc_mean)
    with pytest.raises(ConfigError, match="one planner"):
        pogema_metrics([rec(0, 4.0), rec(0, 4.0, planner="q")], 50)


def test_pogema_columns_only_where_the_suite_asks() -> None:
    rows = [rec(i, 4.0 + i, steps=4 + i) for i in range(3)]
    rows += [rec(i, 4.0, planner="q", steps=4, solved=i != 1) for i in range(3)]
    args = {"suite": "s", "version": 1, "checksum": "ab" * 32}
    plain = summarize_records(rows, ["p", "q"], **args)
    same = summarize_records(rows, ["p", "q"], **args, step_budgets={"p": 9, "q": 9})
    assert plain.to_markdown() == same.to_markdown() and not same.pogema
    assert "ISR" not in plain.to_markdown() and "SoC" not in plain.to_markdown()
    s = summarize_records(rows, ["p", "q"], **args, metrics="pogema", step_budgets={"q": 9})
    md = s.to_markdown().splitlines()
    assert md[2] == (
        "| Method | APL ± SD | Time(s) | SR(%) | Explored Nodes | ISR | CSR | SoC | makespan "
        "| APL_p |"
    )
    assert md[3] == "|---" * 10 + "|"
    assert md[4].endswith(" | 1.000 | 1.000 | 5.0 | 5.0 |  |")  # p: 4, 5, 6 steps
    assert md[5].endswith(" | 0.667 | 0.667 | 5.7 | 5.7 |  |")  # q: 4, budget 9, 4
    assert "ISR = CSR = SR / 100" in md[7] and "p none, q 9" in md[7]
    with pytest.raises(ConfigError, match="unknown metric columns"):
        summarize_records(rows, ["p"], **args, metrics="mapf")
