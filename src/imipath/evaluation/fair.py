"""Like-for-like comparisons: each ImiPath variant against its own baseline, paired per instance.

A pair shares the view, the memory, the replan cadence and the recovery rule (the ``recovery``
column names it); only the prior differs. Every ratio is over the instances both solved:

- ``apl_ratio``: summed path lengths of the ImiPath variant over the baseline's;
- ``apl_median_ratio``: the median of the per-instance length ratios;
- ``explored_ratio``, ``time_ratio``: summed node expansions (ant steps for colonies) and summed
  times, in the same ratio;
- ``wilcoxon_p``: the two-sided Wilcoxon signed-rank p-value on the paired lengths (1 when every
  pair ties), and ``mark`` the table mark of the baseline against the variant
  (:func:`~imipath.evaluation.stats.significance_mark`: ``▼`` the baseline significantly shorter,
  ``▲`` longer, ``≈`` neither, ``×`` when either SR is at most 95%).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

from imipath.errors import ConfigError, ImipathError
from imipath.evaluation.metrics import InstanceRecord
from imipath.evaluation.stats import mark_legend, paired_differences, significance_mark

FAIR_COLUMNS: tuple[str, ...] = (
    "suite",
    "baseline",
    "imipath",
    "recovery",
    "n_paired",
    "sr_baseline",
    "sr_imipath",
    "apl_ratio",
    "apl_median_ratio",
    "explored_ratio",
    "time_ratio",
    "wilcoxon_p",
    "mark",
)
"""Columns of ``fair.csv``, in order."""


@dataclass(frozen=True, kw_only=True)
class FairRow:
    """One pair on one suite (the fields are :data:`FAIR_COLUMNS`; SRs in %)."""

    suite: str
    baseline: str
    imipath: str
    recovery: str
    n_paired: int
    sr_baseline: float
    sr_imipath: float
    apl_ratio: float
    apl_median_ratio: float
    explored_ratio: float
    time_ratio: float
    wilcoxon_p: float
    mark: str

    def to_row(self) -> dict[str, str]:
        """CSV cells: ratios to 4 decimals, p to 3 significant digits, SR as a whole percent."""
        out: dict[str, str] = {}
        for col in FAIR_COLUMNS:
            v = getattr(self, col)
            if col.startswith("sr_"):
                out[col] = f"{v:.0f}"
            elif col == "wilcoxon_p":
                out[col] = "n/a" if math.isnan(v) else f"{v:.3g}"
            elif isinstance(v, float):
                out[col] = "n/a" if math.isnan(v) else f"{v:.4f}"
            else:
                out[col] = str(v)
        return out


def recovery_rule(spec: str) -> str:
    """The recovery rule of the planner a spec builds (its ``recovery``, else its ``escape``
    option), or ``"n/a"``.

    Both planners of a pair must share it; :func:`fair_row` checks that they do.
    """
    from imipath.planners import make_planner

    try:
        planner = make_planner(spec)
    except ImipathError:
        return "n/a"
    return str(getattr(planner, "recovery", getattr(planner, "escape", "n/a")))


def _sr(records: Sequence[InstanceRecord]) -> float:
    return 100.0 * sum(r.solved for r in records) / len(records) if records else math.nan


def _ratio(num: float, den: float) -> float:
    return num / den if den else math.nan


def fair_row(
    suite: str, baseline: str, imipath: str, records: Sequence[InstanceRecord]
) -> FairRow | None:
    """The like-for-like row of a pair from a suite's records; None when either did not run.

    Raises:
        ConfigError: the two planners do not share their recovery rule.
    """
    base = {r.instance: r for r in records if r.planner == baseline}
    imi = {r.instance: r for r in records if r.planner == imipath}
    if not base or not imi:
        return None
    recovery, imipath_recovery = recovery_rule(baseline), recovery_rule(imipath)
    if recovery != imipath_recovery:
        raise ConfigError(
            f"{imipath} and {baseline} do not share the recovery rule "
            f"({imipath_recovery} vs {recovery}): not a like-for-like pair"
        )
    common = sorted(i for i in base.keys() & imi.keys() if base[i].solved and imi[i].solved)
    sr_b, sr_i = _sr(list(base.values())), _sr(list(imi.values()))
    lb = {i: base[i].length for i in common}
    li = {i: imi[i].length for i in common}
    d = paired_differences(lb, li)
    p_value = float(stats.wilcoxon(d, zero_method="wilcox").pvalue) if np.any(d != 0.0) else 1.0
    per = [li[i] / lb[i] for i in common if lb[i] > 0]
    return FairRow(
        suite=suite,
        baseline=baseline,
        imipath=imipath,
        recovery=recovery,
        n_paired=len(common),
        sr_baseline=sr_b,
        sr_imipath=sr_i,
        apl_ratio=_ratio(sum(li.values()), sum(lb.values())),
        apl_median_ratio=float(np.median(per)) if per else math.nan,
        explored_ratio=_ratio(
            sum(imi[i].explored for i in common), sum(base[i].explored for i in common)
        ),
        time_ratio=_ratio(sum(imi[i].time_s for i in common), sum(base[i].time_s for i in common)),
        wilcoxon_p=p_value if common else math.nan,
        mark=significance_mark(lb, li, baseline_sr_pct=sr_b, reference_sr_pct=sr_i).value,
    )


def fair_rows(
    blocks: Sequence[tuple[str, tuple[tuple[str, str], ...]]],
    records: dict[str, list[InstanceRecord]],
) -> list[FairRow]:
    """Every pair of every ``(suite, pairs)`` block that ran, each (suite, pair) once."""
    seen: set[tuple[str, str, str]] = set()
    out = []
    for suite, pairs in blocks:
        for baseline, imipath in pairs:
            if (suite, baseline, imipath) in seen:
                continue
            seen.add((suite, baseline, imipath))
            row = fair_row(suite, baseline, imipath, records.get(suite, []))
            if row is not None:
                out.append(row)
    return out


def fair_markdown(rows: Sequence[FairRow]) -> str:
    """The rows as a Markdown table, with a line on how to read it."""
    lines = [
        "### Like for like: each ImiPath variant against its own baseline",
        "",
        "Same view, memory, replan cadence and recovery rule; ratios = ImiPath / baseline over "
        "the instances both solved (APL: summed lengths; median: of per-instance ratios).",
        "",
        "| " + " | ".join(FAIR_COLUMNS) + " |",
        "|---" * len(FAIR_COLUMNS) + "|",
    ]
    for row in rows:
        cells = row.to_row()
        lines.append("| " + " | ".join(cells[c] for c in FAIR_COLUMNS) + " |")
    lines += ["", mark_legend("the ImiPath variant", column="mark", row="baseline")]
    return "\n".join(lines) + "\n"
