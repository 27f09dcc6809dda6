"""The benchmark summary and its files: ``summary.csv`` and ``summary.md`` (the paper's layout)."""

from __future__ import annotations

import csv
import math
from collections import defaultdict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from imipath.errors import ConfigError
from imipath.evaluation.metrics import (
    POGEMA_COLUMNS,
    POGEMA_METRICS,
    InstanceRecord,
    PlannerMetrics,
    PogemaMetrics,
    check_metric_set,
    pogema_metrics,
    summarize,
)
from imipath.evaluation.stats import Mark, mark_legend, significance_mark
from imipath.files import atomic_write

SUMMARY_COLUMNS: tuple[str, ...] = (
    "planner",
    "suite",
    "apl_mean",
    "apl_sd",
    "time_s",
    "sr_pct",
    "explored_mean",
    "explored_sd",
    "apl_p",
    "n",
    "solved",
    "steps_mean",
    "turns_mean",
    "collisions",
    "waits_mean",
)
"""Columns of ``summary.csv``: the paper's table, then counts and the extra metrics."""


@dataclass(frozen=True, kw_only=True)
class Summary:
    """A benchmark's table: one :class:`PlannerMetrics` per planner, in the order run.

    Attributes:
        suite: suite name.
        version: suite version.
        checksum: suite checksum.
        reference: the planner the marks compare against, or None (no marks).
        rows: per-planner metrics.
        scenes: a scene suite's table (it shows collisions and waits too).
        pogema: POGEMA's metrics, one per row in the same order, for a suite whose tables
            carry them (``metrics="pogema"``); empty otherwise (the table has no such columns).
    """

    suite: str
    version: int
    checksum: str
    reference: str | None
    rows: tuple[PlannerMetrics, ...]
    scenes: bool = False
    pogema: tuple[PogemaMetrics, ...] = ()

    def row(self, planner: str) -> PlannerMetrics:
        """The metrics of ``planner``.

        Raises:
            ConfigError: when the planner is not in the table.
        """
        for r in self.rows:
            if r.planner == planner:
                return r
        raise ConfigError(f"planner {planner!r} is not in the summary")

    def to_markdown(self) -> str:
        """The table in the paper's layout, with a heading line naming the suite and, when it has
        marks, their legend under it."""
        n = max((r.n for r in self.rows), default=0)
        ref = f"; marks against {self.reference}" if self.reference else ""
        extra = " Collisions | Waits |" if self.scenes else ""
        extra += " ISR | CSR | SoC | makespan |" if self.pogema else ""
        lines = [
            f"Suite `{self.suite}` v{self.version} ({n} instances, checksum "
            f"{self.checksum[:12]}){ref}",
            "",
            f"| Method | APL ± SD | Time(s) | SR(%) | Explored Nodes |{extra} APL_p |",
            "|---|---|---|---|---|---|" + "---|" * extra.count("|"),
        ]
        for k, r in enumerate(self.rows):
            cells = f" {r.collisions} | {_num(r.waits_mean, '.1f')} |" if self.scenes else ""
            if self.pogema:
                p = self.pogema[k]
                cells += (
                    f" {_num(p.isr, '.3f')} | {_num(p.csr, '.3f')} | {_num(p.soc_mean, '.1f')} | "
                    f"{_num(p.makespan_mean, '.1f')} |"
                )
            name = md_cell(r.planner)
            lines.append(
                f"| {name} | {_pm(r.apl_mean, r.apl_sd, 3)} | {_num(r.time_s, 'g')} | "
                f"{_num(r.sr_pct, '.1f')} | {_pm(r.explored_mean, r.explored_sd, 2)} |{cells} "
                f"{r.apl_p} |"
            )
        if self.pogema:
            lines += ["", pogema_note(self.pogema)]
        if self.reference:
            lines += ["", mark_legend(f"`{self.reference}`")]
        return "\n".join(lines) + "\n"


def pogema_note(rows: Sequence[PogemaMetrics]) -> str:
    """The footnote of POGEMA's columns: what they are with one agent, and each step budget."""
    budgets = {p.step_budget for p in rows}
    if len(budgets) == 1:
        (only,) = budgets
        budget = f"{only} steps" if only is not None else "none (offline searches)"
    else:
        budget = ", ".join(
            f"{md_cell(p.planner)} {p.step_budget if p.step_budget is not None else 'none'}"
            for p in rows
        )
    return (
        "ISR, CSR, SoC, makespan: POGEMA's metrics (pogema 1.4.0) of these one-agent episodes: "
        "ISR = CSR = SR / 100; SoC = the actions (moves and waits) until the agent reaches its "
        "target, a failed episode counting its whole step budget (POGEMA's "
        "`SumOfCostsAndMakespanMetric`), mean over the episodes; makespan = SoC with one agent. "
        f"Step budget (`max_steps`, default H x W): {budget}."
    )


def md_cell(text: str) -> str:
    """``text`` as one Markdown table cell: a ``|`` in it (a model path, say) escaped."""
    return text.replace("|", "\\|")


def _num(value: float, fmt: str) -> str:
    if math.isnan(value):
        return "n/a"
    if fmt == "g":  # 4 significant digits, never in exponent notation (the paper's Time(s))
        return str(
            np.format_float_positional(value, precision=4, unique=False, fractional=False, trim="-")
        )
    return format(value, fmt)


def _pm(mean: float, sd: float, digits: int) -> str:
    if math.isnan(mean):
        return "n/a"
    if math.isnan(sd):
        return f"{mean:.{digits}f}"
    return f"{mean:.{digits}f} ± {sd:.{digits}f}"


def summarize_records(
    records: Sequence[InstanceRecord],
    planners: Sequence[str],
    *,
    suite: str,
    version: int,
    checksum: str,
    reference: str | None = None,
    scenes: bool = False,
    metrics: str = "",
    step_budgets: Mapping[str, int | None] | None = None,
) -> Summary:
    """Aggregate records per planner and mark each against ``reference``.

    Args:
        records: rows of one suite (any order).
        planners: table order; each must have at least one record.
        suite: suite name; version, checksum: the suite's identity.
        reference: the planner the others are tested against, or None for no marks.
        scenes: a scene suite's records (the table shows collisions and waits).
        metrics: the suite's extra columns (``Suite.metrics``): ``"pogema"`` adds POGEMA's.
        step_budgets: per planner, the step budget of its episodes (actions; None: no
            episode), which a failed episode counts in POGEMA's SoC; a planner not in it has
            None.

    Raises:
        ConfigError: a planner without records, a reference not among ``planners``, or an
            unknown ``metrics``.
    """
    check_metric_set(metrics)
    if reference is not None and reference not in planners:
        raise ConfigError(
            f"reference {reference!r} is not one of the planners run: {', '.join(planners)}"
        )
    by_planner: dict[str, list[InstanceRecord]] = defaultdict(list)
    for r in records:
        by_planner[r.planner].append(r)
    missing = [p for p in planners if not by_planner[p]]
    if missing:
        raise ConfigError(f"no results for planner(s) {', '.join(missing)}")
    rows = [summarize(by_planner[p]) for p in planners]
    if reference is not None:
        ref = rows[list(planners).index(reference)]
        ref_len = {r.instance: r.length for r in by_planner[reference] if r.solved}
        marked = []
        for p, m in zip(planners, rows, strict=True):
            if p == reference:
                mark = Mark.REFERENCE
            else:
                mark = significance_mark(
                    {r.instance: r.length for r in by_planner[p] if r.solved},
                    ref_len,
                    baseline_sr_pct=m.sr_pct,
                    reference_sr_pct=ref.sr_pct,
                )
            marked.append(replace(m, apl_p=mark.value))
        rows = marked
    pogema: tuple[PogemaMetrics, ...] = ()
    if metrics == POGEMA_METRICS:
        budgets = step_budgets or {}
        pogema = tuple(pogema_metrics(by_planner[p], budgets.get(p)) for p in planners)
    return Summary(
        suite=suite,
        version=version,
        checksum=checksum,
        reference=reference,
        rows=tuple(rows),
        scenes=scenes,
        pogema=pogema,
    )


def write_summary(summary: Summary, out_dir: str | Path) -> tuple[Path, Path]:
    """Write ``summary.csv`` and ``summary.md`` into ``out_dir`` (atomically).

    ``summary.csv`` has the columns :data:`SUMMARY_COLUMNS`, then, for a summary with POGEMA's
    metrics, :data:`~imipath.evaluation.metrics.POGEMA_COLUMNS` (``step_budget`` empty where
    the planner runs no episode).

    Returns:
        The two paths.
    """
    out = Path(out_dir)
    csv_path, md_path = out / "summary.csv", out / "summary.md"
    columns = SUMMARY_COLUMNS + (POGEMA_COLUMNS if summary.pogema else ())
    with atomic_write(csv_path, newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns)
        writer.writeheader()
        for k, r in enumerate(summary.rows):
            values = {c: getattr(r, c) for c in SUMMARY_COLUMNS}
            if summary.pogema:
                values.update({c: getattr(summary.pogema[k], c) for c in POGEMA_COLUMNS})
            writer.writerow(
                {
                    c: repr(v) if isinstance(v, float) else "" if v is None else v
                    for c, v in values.items()
                }
            )
    with atomic_write(md_path, encoding="utf-8") as fh:
        fh.write(summary.to_markdown())
    return csv_path, md_path
