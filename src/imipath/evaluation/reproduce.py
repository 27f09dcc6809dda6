"""Reproduce the paper's tables: run every method through the benchmark runner, compare with
the published numbers, and write tables, a side-by-side comparison and plots.

Output folder ``DIR``:

- ``runs/SUITE/PLANNER/``: one resumable :func:`~imipath.evaluation.runner.run_bench` folder per
  (suite, planner), so an interrupted reproduction resumes and methods added later run alone.
- ``tables/SLUG.{csv,md,tex}``: each table in the paper's layout (APL ± SD, Time(s), SR(%),
  Explored Nodes for deterministic planners, APL_p marks against the table's reference).
- ``side_by_side.{csv,md}``: every row next to the paper's, and the key ratios (ImiPath / its
  baseline, per scale) next to the paper's ratios.
- ``fair.{csv,md}``: each ImiPath variant against its own baseline, like for like (same view,
  memory, cadence and recovery rule), paired per instance (:mod:`imipath.evaluation.fair`).
- ``plots/*.png``: APL, time, explored nodes and SR per scale for the main methods.
- ``results.md``: all of it in one page, with the command, commit, model checksum and wall time.
"""

from __future__ import annotations

import csv
import hashlib
import logging
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from imipath import __version__
from imipath.errors import ConfigError
from imipath.evaluation.builders import load_suite
from imipath.evaluation.experiments import (
    NOT_REPRODUCED,
    PAPER_TABLES,
    SCALES,
    Block,
    PaperRow,
    TableSpec,
    paper_method,
    paper_results,
    suite_planners,
)
from imipath.evaluation.fair import FAIR_COLUMNS, fair_markdown, fair_rows
from imipath.evaluation.metrics import InstanceRecord, PlannerMetrics
from imipath.evaluation.report import Summary, summarize_records
from imipath.evaluation.runner import git_commit, run_bench
from imipath.evaluation.suites import Suite
from imipath.extras import needs, require_extra
from imipath.files import atomic_write
from imipath.parallel import Executor, session
from imipath.planners import available_planners
from imipath.registry import parse_spec

logger = logging.getLogger(__name__)

QUICK_INSTANCES = 10
"""Instances per suite in ``--quick`` mode."""

PLOT_METHODS = (
    "astar_local",
    "imipath_astar_local",
    "dstar_lite",
    "pfaco",
    "imipath_pfaco",
    "stapnet",
)
"""Methods drawn in the per-scale plots (when they ran)."""


@dataclass(kw_only=True)
class Reproduction:
    """What a reproduction produced.

    Attributes:
        tables: per table key, the summary of each block that ran, in block order.
        records: per suite, every instance record that ran (for paired comparisons).
        skipped: human-readable reasons for every block or planner that did not run.
        wall_s: wall time of the whole reproduction (s).
        out_dir: the output folder.
    """

    tables: dict[str, list[Summary]] = field(default_factory=dict)
    records: dict[str, list[InstanceRecord]] = field(default_factory=dict)
    skipped: list[str] = field(default_factory=list)
    wall_s: float = 0.0
    out_dir: Path = Path(".")


def model_checksums(tables: Sequence[TableSpec]) -> dict[str, str | None]:
    """sha256 of each packaged model the tables' rows name (``@model=NAME``), and of the default.

    A model that is not a file shipped in ``imipath/model/pretrained/`` maps to None.
    """
    names = {"default"}
    for spec in {p for ps in suite_planners(tuple(tables)).values() for p in ps}:
        model = parse_spec(spec)[1].get("model")
        if isinstance(model, str) and model != "uniform":
            names.add(model)
    out: dict[str, str | None] = {}
    for name in sorted(names):
        ref = resources.files("imipath.model").joinpath("pretrained", f"{name}.safetensors")
        out[name] = hashlib.sha256(ref.read_bytes()).hexdigest() if ref.is_file() else None
    return out


def _load_suites(
    names: Sequence[str], quick: bool, data_dir: str | Path | None, skipped: list[str]
) -> dict[str, Suite]:
    suites = {}
    for name in names:
        try:
            suite = load_suite(name, data_dir=data_dir)
        except ConfigError as exc:
            skipped.append(f"suite `{name}`: {exc}")
            continue
        suites[name] = suite.head(QUICK_INSTANCES) if quick else suite
    return suites


def run_all(
    tables: Sequence[TableSpec],
    out_dir: str | Path,
    *,
    quick: bool = False,
    workers: int = 2,
    data_dir: str | Path | None = None,
    progress: bool = False,
    on_run: Callable[[str, str], None] | None = None,
    executor: Executor | None = None,
) -> Reproduction:
    """Run every (suite, planner) the tables need and summarise each block.

    Args:
        tables: the tables to reproduce (e.g. :data:`PAPER_TABLES`).
        out_dir: output folder; runs go to ``out_dir/runs/SUITE/PLANNER``.
        quick: only :data:`QUICK_INSTANCES` instances per suite.
        workers: worker processes per run.
        data_dir: external data folder for the data suites.
        progress: progress bars on stderr.
        on_run: called with (suite, planner) before each run (for CLI messages).
        executor: where the rows run (:class:`~imipath.parallel.Executor`; default local).
    """
    t0 = time.perf_counter()
    out = Path(out_dir)
    rep = Reproduction(out_dir=out)
    registered = set(available_planners())
    needed = suite_planners(tuple(tables))
    specs = {p for ps in needed.values() for p in ps}
    known = {p for p in specs if parse_spec(p)[0] in registered}
    missing = sorted(specs - known)
    rep.skipped += [f"planner `{p}`: not registered in this installation" for p in missing]
    suites = _load_suites(list(needed), quick, data_dir, rep.skipped)
    records = rep.records
    with session(executor, workers):
        for suite_name, suite in suites.items():
            for planner in needed[suite_name]:
                if planner not in known:
                    continue
                if on_run is not None:
                    on_run(suite_name, planner)
                run_dir = out / "runs" / suite_name / planner
                run_bench(
                    suite, [planner], run_dir, workers=workers, progress=progress, executor=executor
                )
                records.setdefault(suite_name, []).extend(_read(run_dir / "instances.csv", suite))
    for table in tables:
        rep.tables[table.slug] = [
            _summarize(block, suites[block.suite], records.get(block.suite, []))
            for block in table.blocks
            if block.suite in suites
        ]
    rep.wall_s = time.perf_counter() - t0
    return rep


def _read(path: Path, suite: Suite) -> list[InstanceRecord]:
    from imipath.evaluation.runner import read_instances

    return [r for r in read_instances(path) if r.instance < len(suite)]


def _summarize(block: Block, suite: Suite, records: list[InstanceRecord]) -> Summary:
    ran = {r.planner for r in records}
    planners = [p for p in block.planners if p in ran]
    reference = block.reference if block.reference in ran else None
    return summarize_records(
        [r for r in records if r.planner in planners],
        planners,
        suite=suite.name,
        version=suite.version,
        checksum=suite.checksum,
        reference=reference,
    )


# --- formatting ---------------------------------------------------------------------------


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
            rows.append(row)
    return rows


def table_markdown(table: TableSpec, summaries: Sequence[Summary]) -> str:
    """The table in the paper's layout, one block per scale."""
    cols = ["APL ± SD", "Time(s)", "SR(%)"] + (["Explored Nodes"] if _explored(table) else [])
    head = "| Method | " + " | ".join(cols) + " | APL_p |"
    out = [f"### {table.caption}", ""]
    for s in summaries:
        n = max((m.n for m in s.rows), default=0)
        ref = f", marks against `{s.reference}`" if s.reference else ""
        out += [f"**{SCALES.get(s.suite, s.suite)}** (suite `{s.suite}`, {n} instances{ref})", ""]
        out += [head, "|---" * (len(cols) + 2) + "|"]
        for row in table_rows(table, [s]):
            cells = [row["apl"], row["time_s"], row["sr_pct"]]
            cells += [row["explored"]] if "explored" in row else []
            out.append(f"| {row['method']} | " + " | ".join(cells) + f" | {row['apl_p']} |")
        out.append("")
    return "\n".join(out)


_TEX_MARK = {"-": "$-$", "+": "$+$", "≈": r"$\approx$", "×": r"$\times$", "": ""}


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


# --- plots --------------------------------------------------------------------------------


def plot_scales(rep: Reproduction, out_dir: Path) -> list[Path]:
    """PNG line plots of APL, time, explored nodes and SR per scale for :data:`PLOT_METHODS`."""
    with needs("viz"):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

    per: dict[str, dict[str, PlannerMetrics]] = {}
    for summaries in rep.tables.values():
        for s in summaries:
            for m in s.rows:
                if m.planner in PLOT_METHODS:
                    per.setdefault(m.planner, {})[s.suite] = m
    order = [s for s in SCALES if any(s in v for v in per.values())]
    paths = []
    for attr, label, log in (
        ("apl_mean", "APL (cells)", False),
        ("time_s", "time per instance (s)", True),
        ("explored_mean", "explored nodes", True),
        ("sr_pct", "success rate (%)", False),
    ):
        fig, ax = plt.subplots(figsize=(6.5, 4.0))
        for planner, by_suite in per.items():
            xs = [i for i, s in enumerate(order) if s in by_suite]
            ys = [getattr(by_suite[order[i]], attr) for i in xs]
            ax.plot(xs, ys, "o-", label=planner)
        ax.set_xticks(range(len(order)), [SCALES[s] for s in order], rotation=20)
        ax.set_ylabel(label)
        if log:
            ax.set_yscale("log")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        path = out_dir / f"{attr.split('_')[0]}_per_scale.png"
        with atomic_write(path, "wb") as fh:
            fig.savefig(fh, format="png", dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


# --- writing ------------------------------------------------------------------------------


def write_outputs(
    rep: Reproduction,
    tables: Sequence[TableSpec],
    *,
    command: str,
    quick: bool,
    title: str = "Results: the paper's tables, reproduced",
) -> Path:
    """Write tables, the side-by-side comparison, plots and ``results.md``; return its path."""
    out = rep.out_dir
    for table in tables:
        summaries = rep.tables.get(table.slug, [])
        if not summaries:
            continue
        rows = table_rows(table, summaries)
        with atomic_write(out / "tables" / f"{table.slug}.csv", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
        with atomic_write(out / "tables" / f"{table.slug}.md") as fh:
            fh.write(table_markdown(table, summaries))
        with atomic_write(out / "tables" / f"{table.slug}.tex") as fh:
            fh.write(table_latex(table, summaries))
    fair = fair_rows([(b.suite, b.fair) for t in tables for b in t.blocks if b.fair], rep.records)
    fair_md = fair_markdown(fair)
    with atomic_write(out / "fair.csv", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(FAIR_COLUMNS))
        writer.writeheader()
        writer.writerows(row.to_row() for row in fair)
    with atomic_write(out / "fair.md") as fh:
        fh.write(fair_md)
    sbs = side_by_side_markdown(rep, tables)
    with atomic_write(out / "side_by_side.md") as fh:
        fh.write(sbs)
    with atomic_write(out / "side_by_side.csv", newline="") as fh:
        ratio = ratio_rows(rep, tables)
        if ratio:
            writer = csv.DictWriter(fh, fieldnames=list(ratio[0]))
            writer.writeheader()
            writer.writerows(ratio)
    plots = plot_scales(rep, out / "plots")
    models = ", ".join(
        f"`{name}` (sha256 `{digest or 'not a shipped model'}`)"
        for name, digest in model_checksums(tables).items()
    )
    n = QUICK_INSTANCES if quick else 100
    head = [
        f"# {title}",
        "",
        f"- Command: `{command}`",
        f"- imipath {__version__}, commit `{git_commit() or 'unknown'}`",
        f"- Models: {models}",
        f"- Instances per suite: {n}; wall time {rep.wall_s / 60:.1f} min",
        "",
    ]
    if rep.skipped:
        head += ["Not run:", ""] + [f"- {s}" for s in rep.skipped] + [""]
    body = [table_markdown(t, rep.tables[t.slug]) for t in tables if rep.tables.get(t.slug)]
    body += [fair_md] if fair else []
    pics = ["### Plots", ""] + [f"![{p.stem}](plots/{p.name})" for p in plots]
    page = "\n".join(head + body + [sbs] + pics) + "\n"
    with atomic_write(out / "results.md") as fh:
        fh.write(page)
    return out / "results.md"


def reproduce(
    out_dir: str | Path,
    *,
    quick: bool = False,
    workers: int = 2,
    data_dir: str | Path | None = None,
    progress: bool = False,
    tables: Sequence[TableSpec] = PAPER_TABLES,
    command: str = "imipath reproduce",
    title: str = "Results: the paper's tables, reproduced",
    on_run: Callable[[str, str], None] | None = None,
    executor: Executor | None = None,
) -> tuple[Reproduction, Path]:
    """Run the tables and write every output; returns the reproduction and ``results.md``.

    Raises:
        MissingExtraError: matplotlib (``imipath[viz]``) is missing; checked before running.
    """
    require_extra("viz")
    rep = run_all(
        tables,
        out_dir,
        quick=quick,
        workers=workers,
        data_dir=data_dir,
        progress=progress,
        on_run=on_run,
        executor=executor,
    )
    return rep, write_outputs(rep, tables, command=command, quick=quick, title=title)
