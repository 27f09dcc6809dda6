"""The reproduction's tables: each table in the paper's layout (Markdown, CSV rows, LaTeX), and
every row next to the paper's with the key ratios (ImiPath / its baseline).

Running the methods is :mod:`imipath.evaluation.reproduce`; the plots are
:mod:`imipath.evaluation.plots`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from imipath.evaluation.experiments import (
    NOT_REPRODUCED,
    SCALES,
    PaperRow,
    TableSpec,
    paper_method,
    paper_results,
)
from imipath.evaluation.metrics import InstanceRecord, PlannerMetrics
from imipath.evaluation.report import Summary
from imipath.evaluation.stats import Mark, mark_legend

PAPER_MARKS_NOTE = "APL_p paper: the paper's marks (+, -, approx, x) in the same glyphs."
"""The line under the side-by-side table that says the paper's marks were translated."""


@dataclass(kw_only=True)
class Reproduction:
    """What a reproduction produced.

    Attributes:
        tables: per table key, the summary of each block that ran, in block order.
        unseen: per table key, the blocks whose suite lists instances whose grid is a window of
            a training map (``params["seen"]``), summarised over the other instances only.
        records: per suite, every instance record that ran (for paired comparisons).
        skipped: human-readable reasons for every block or planner that did not run.
        wall_s: wall time of this call (s).
        walls: wall time (s) of every call that wrote the folder, this one last (a call killed
            before its end leaves its rows, which the next call keeps, but not its time).
        out_dir: the output folder.
    """

    tables: dict[str, list[Summary]] = field(default_factory=dict)
    unseen: dict[str, list[Summary]] = field(default_factory=dict)
    records: dict[str, list[InstanceRecord]] = field(default_factory=dict)
    skipped: list[str] = field(default_factory=list)
    wall_s: float = 0.0
    walls: list[float] = field(default_factory=list)
    out_dir: Path = Path(".")


def _pm(mean: float, sd: float, digits: int = 3) -> str:
    if math.isnan(mean):
        return "n/a"
    return f"{mean:.{digits}f}" if math.isnan(sd) else f"{mean:.{digits}f} ± {sd:.{digits}f}"


def _t(value: float) -> str:
    return "n/a" if math.isnan(value) else f"{value:.3e}"


def _ratio(a: float, b: float) -> float:
    return a / b if b and not (math.isnan(a) or math.isnan(b)) else math.nan


def paired_apl_ratio(records: Sequence[InstanceRecord], imi: str, base: str) -> tuple[float, int]:
    """Sum of ``imi``'s path lengths over ``base``'s, on the instances both solved, and their count.

    Mean APLs over each method's own successes compare different instance sets when success rates
    differ; this ratio compares the same instances.
    """
    solved = {(r.planner, r.instance): r.length for r in records if r.solved}
    both = [i for (p, i) in solved if p == imi and (base, i) in solved]
    if not both:
        return math.nan, 0
    return sum(solved[(imi, i)] for i in both) / sum(solved[(base, i)] for i in both), len(both)


def _r(value: float) -> str:
    return "n/a" if math.isnan(value) else f"{value:.3f}"


def _explored(table: TableSpec) -> bool:
    return any(b.explored for b in table.blocks)


def table_rows(table: TableSpec, summaries: Sequence[Summary]) -> list[dict[str, str]]:
    """The table's rows as strings, one dict per (scale, method)."""
    rows = []
    for s in summaries:
        for m in s.rows:
            row = {
                "scale": SCALES.get(s.suite, s.suite),
                "method": m.planner,
                "apl": _pm(m.apl_mean, m.apl_sd),
                "time_s": _t(m.time_s),
                "sr_pct": f"{m.sr_pct:.0f}",
                "apl_p": m.apl_p,
            }
            if _explored(table):
                row["explored"] = _pm(m.explored_mean, m.explored_sd, 2)
            if s.scenes:
                row["collisions"] = str(m.collisions)
                row["waits"] = f"{m.waits_mean:.1f}"
            rows.append(row)
    return rows


def table_markdown(table: TableSpec, summaries: Sequence[Summary]) -> str:
    """The table in the paper's layout, one block per scale."""
    out = [f"### {table.caption}", ""]
    for s in summaries:
        cols = ["APL ± SD", "Time(s)", "SR(%)"] + (["Explored Nodes"] if _explored(table) else [])
        cols += ["Collisions", "Waits"] if s.scenes else []
        head = "| Method | " + " | ".join(cols) + " | APL_p |"
        n = max((m.n for m in s.rows), default=0)
        ref = f", marks against `{s.reference}`" if s.reference else ""
        out += [f"**{SCALES.get(s.suite, s.suite)}** (suite `{s.suite}`, {n} instances{ref})", ""]
        out += [head, "|---" * (len(cols) + 2) + "|"]
        for row in table_rows(table, [s]):
            cells = [row["apl"], row["time_s"], row["sr_pct"]]
            cells += [row["explored"]] if "explored" in row else []
            cells += [row["collisions"], row["waits"]] if s.scenes else []
            out.append(f"| {row['method']} | " + " | ".join(cells) + f" | {row['apl_p']} |")
        out.append("")
        if s.reference:
            out += [mark_legend(f"`{s.reference}`"), ""]
    return "\n".join(out)


_TEX_MARK: dict[str, str] = {
    Mark.BASELINE_SHORTER: r"$\blacktriangledown$",
    Mark.REFERENCE_SHORTER: r"$\blacktriangle$",
    Mark.NO_DIFFERENCE: r"$\approx$",
    Mark.UNRELIABLE: r"$\times$",
    Mark.REFERENCE: "",
}
"""LaTeX of each mark (the triangles need ``amssymb``)."""


def table_latex(table: TableSpec, summaries: Sequence[Summary]) -> str:
    """The table as a LaTeX ``tabular`` (booktabs), one block per scale."""
    explored = _explored(table)
    ncol = 5 + explored
    cols = r"\textit{Method} & \textit{APL $\pm$ SD} & \textit{Time(s)} & \textit{SR(\%)}"
    cols += r" & \textit{Explored Nodes}" if explored else ""
    lines = [
        f"% {table.caption}",
        r"\begin{tabular}{@{} l" + "c" * (ncol - 1) + " @{}}",
        r"\toprule",
        cols + r" & \textit{$\mathrm{APL}_{\mathrm{p}}$} \\",
        r"\midrule",
    ]
    for s in summaries:
        label = SCALES.get(s.suite, s.suite)
        lines += [
            rf"\multicolumn{{{ncol}}}{{@{{}}l}}{{\textit{{Map Scale: {label}}}}} \\",
            r"\midrule",
        ]
        for row in table_rows(table, [s]):
            cells = [row["method"].replace("_", r"\_"), row["apl"].replace("±", r"$\pm$")]
            cells += [row["time_s"], row["sr_pct"]]
            cells += [row["explored"].replace("±", r"$\pm$")] if explored else []
            cells.append(_TEX_MARK.get(row["apl_p"], row["apl_p"]))
            lines.append(" & ".join(cells) + r" \\")
        lines.append(r"\midrule")
    lines[-1] = r"\bottomrule"
    lines.append(r"\end{tabular}")
    return "\n".join(lines) + "\n"


@dataclass(frozen=True, kw_only=True)
class SideBySide:
    """One of our rows next to the paper's row for the same method and scale."""

    table: str
    scale: str
    method: str
    ours: PlannerMetrics
    paper: PaperRow | None


def side_by_side(rep: Reproduction, tables: Sequence[TableSpec]) -> list[SideBySide]:
    """Every row we ran, paired with the paper's row (None where the paper has none)."""
    published = paper_results()
    rows = []
    for table in tables:
        for s in rep.tables.get(table.slug, []):
            scale = SCALES.get(s.suite, s.suite)
            for m in s.rows:
                name = paper_method(table.key, m.planner)
                paper = published.get((table.key, scale, name)) if name else None
                rows.append(
                    SideBySide(table=table.slug, scale=scale, method=m.planner, ours=m, paper=paper)
                )
    return rows


def _paper_num(row: PaperRow | None, attr: str) -> float:
    return getattr(row, attr) if row is not None else math.nan


def ratio_rows(rep: Reproduction, tables: Sequence[TableSpec]) -> list[dict[str, str]]:
    """For each (ImiPath, baseline) pair and scale: our ratios of APL, explored nodes and time,
    next to the paper's."""
    published = paper_results()
    out = []
    for table in tables:
        for summary in rep.tables.get(table.slug, []):
            scale = SCALES.get(summary.suite, summary.suite)
            ran = {m.planner: m for m in summary.rows}
            for imi, base in table.ratios:
                if imi not in ran or base not in ran:
                    continue
                p_imi = published.get((table.key, scale, paper_method(table.key, imi) or ""))
                p_base = published.get((table.key, scale, paper_method(table.key, base) or ""))
                row = {"table": table.slug, "scale": scale, "pair": f"{imi} / {base}"}
                for attr, label in (("apl_mean", "apl"), ("explored_mean", "explored"),
                                    ("time_s", "time")):  # fmt: skip
                    ours = _ratio(getattr(ran[imi], attr), getattr(ran[base], attr))
                    theirs = _ratio(_paper_num(p_imi, attr), _paper_num(p_base, attr))
                    row[f"{label}_ours"] = _r(ours)
                    row[f"{label}_paper"] = _r(theirs)
                paired, n_both = paired_apl_ratio(rep.records.get(summary.suite, []), imi, base)
                row["apl_paired_ours"] = f"{_r(paired)} (n={n_both})"
                row["sr_ours"] = f"{ran[imi].sr_pct:.0f} / {ran[base].sr_pct:.0f}"
                row["sr_paper"] = (
                    f"{p_imi.sr_pct:.0f} / {p_base.sr_pct:.0f}" if p_imi and p_base else "n/a"
                )
                out.append(row)
    return out


def side_by_side_markdown(rep: Reproduction, tables: Sequence[TableSpec]) -> str:
    """The side-by-side tables (rows, then ratios) as Markdown."""
    lines = [
        "### Our numbers next to the paper's",
        "",
        "| Table | Scale | Method | APL ours | APL paper | SR ours | SR paper | Time(s) ours "
        "| Time(s) paper | Explored ours | Explored paper | APL_p ours | APL_p paper |",
        "|---" * 13 + "|",
    ]
    for r in side_by_side(rep, tables):
        p = r.paper
        lines.append(
            f"| {r.table} | {r.scale} | {r.method} | {_pm(r.ours.apl_mean, r.ours.apl_sd)} | "
            f"{_pm(p.apl_mean, p.apl_sd) if p else 'n/a'} | {r.ours.sr_pct:.0f} | "
            f"{f'{p.sr_pct:.0f}' if p else 'n/a'} | {_t(r.ours.time_s)} | "
            f"{_t(p.time_s) if p else 'n/a'} | "
            f"{_pm(r.ours.explored_mean, r.ours.explored_sd, 1)} | "
            f"{_pm(p.explored_mean, p.explored_sd, 1) if p else 'n/a'} | {r.ours.apl_p} | "
            f"{p.apl_p if p else 'n/a'} |"
        )
    lines += [
        "",
        mark_legend("the table's reference") + " " + PAPER_MARKS_NOTE,
    ]
    lines += [
        "",
        "### Key ratios (ImiPath / its baseline), ours next to the paper's",
        "",
        "APL ours divides the mean APLs (each over its own successes); APL paired ours divides the "
        "summed lengths over the instances both solved.",
        "",
        "| Table | Scale | Pair | APL ours | APL paired ours | APL paper | Explored ours "
        "| Explored paper | Time ours | Time paper | SR ours | SR paper |",
        "|---" * 12 + "|",
    ]
    for q in ratio_rows(rep, tables):
        lines.append(
            f"| {q['table']} | {q['scale']} | {q['pair']} | {q['apl_ours']} | "
            f"{q['apl_paired_ours']} | {q['apl_paper']} | "
            f"{q['explored_ours']} | {q['explored_paper']} | {q['time_ours']} | "
            f"{q['time_paper']} | {q['sr_ours']} | {q['sr_paper']} |"
        )
    if NOT_REPRODUCED:
        lines += ["", "Paper rows without a counterpart here:", ""]
        lines += [f"- {name}: {why}" for name, why in NOT_REPRODUCED.items()]
    return "\n".join(lines) + "\n"


VERDICT_EXAMPLES = 3
"""How many findings that did not reproduce the verdict names (one per table)."""


def verdict(rep: Reproduction, tables: Sequence[TableSpec]) -> tuple[str, str]:
    """Two lines: which of the paper's findings reproduced here and which did not.

    A finding is a baseline's APL_p mark against ImiPath (ours must be the paper's), or an
    ImiPath / baseline explored-nodes ratio (ours on the same side of 1 as the paper's).
    """
    held: list[str] = []
    failed: list[str] = []  # the node ratios first (the paper's headline), then the marks
    for q in ratio_rows(rep, tables):
        ours, paper = q["explored_ours"], q["explored_paper"]
        if "n/a" in (ours, paper):
            continue
        (held if (float(ours) < 1) == (float(paper) < 1) else failed).append(
            f"{q['table']} {q['scale']} {q['pair']}: explored {ours}x (paper {paper}x)"
        )
    for r in side_by_side(rep, tables):
        if r.paper is None or not r.paper.apl_p or not r.ours.apl_p:
            continue
        (held if r.ours.apl_p == r.paper.apl_p else failed).append(
            f"{r.table} {r.scale} {r.method}: APL_p {r.ours.apl_p} (paper {r.paper.apl_p})"
        )
    marks = sum("APL_p" in f for f in held), sum("APL_p" in f for f in held + failed)
    nodes = len(held) - marks[0], len(held) + len(failed) - marks[1]
    if not held and not failed:
        return (
            "reproduced: nothing to compare (no published row matches the rows that ran)",
            "not reproduced: nothing to compare",
        )
    first = (
        f"reproduced: {len(held)} of the paper's {len(held) + len(failed)} findings here "
        f"({marks[0]} of {marks[1]} APL_p marks, {nodes[0]} of {nodes[1]} explored-node ratios "
        "on the paper's side of 1)"
    )
    per_table = {f.split(" ", 1)[0]: f for f in reversed(failed)}  # each table's first
    examples = [f for f in failed if f in per_table.values()][:VERDICT_EXAMPLES]
    shown = "; ".join(examples)
    more = f"; and {len(failed) - len(examples)} more" if len(failed) > len(examples) else ""
    second = f"not reproduced: {len(failed)}" + (f", e.g. {shown}{more}" if failed else "")
    return first, second
