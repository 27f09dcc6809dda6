"""Reproduce the paper's tables: run every method through the benchmark runner, compare with
the published numbers, and write tables, a side-by-side comparison and plots (the tables are
rendered by :mod:`imipath.evaluation.tables`, the plots by :mod:`imipath.evaluation.plots`).

Output folder ``DIR``:

- ``runs/SUITE/PLANNER/``: one resumable :func:`~imipath.evaluation.runner.run_bench` folder per
  (suite, planner), so an interrupted reproduction resumes and methods added later run alone.
- ``tables/SLUG.{csv,md,tex}``: each table in the paper's layout (APL ± SD, Time(s), SR(%),
  Explored Nodes for deterministic planners, APL_p marks against the table's reference).
- ``side_by_side.{csv,md}``: every row next to the paper's, and the key ratios (ImiPath / its
  baseline, per scale) next to the paper's ratios.
- ``fair.{csv,md}``: each ImiPath variant against its own baseline, like for like (same view,
  memory, cadence and recovery rule), paired per instance (:mod:`imipath.evaluation.fair`).
- ``plots/MEASURE_ratio.png``: path length, explored nodes and time of each ImiPath variant over
  its baseline per scale, ours with its 95% band beside the paper's
  (:mod:`~imipath.evaluation.plots`).
- ``results.md``: all of it in one page, with the command, commit, model checksum and wall time.
- ``wall.json``: the wall time of every call into the folder (a resumed run reports the sum).
"""

from __future__ import annotations

import csv
import functools
import hashlib
import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from importlib import resources
from pathlib import Path

from imipath import __version__
from imipath.errors import ConfigError, ImipathError
from imipath.evaluation.builders import load_suite
from imipath.evaluation.experiments import (
    PAPER_TABLES,
    Block,
    TableSpec,
    suite_planners,
)
from imipath.evaluation.fair import FAIR_COLUMNS, fair_markdown, fair_rows
from imipath.evaluation.metrics import InstanceRecord
from imipath.evaluation.plots import plot_ratios, ratio_points
from imipath.evaluation.report import Summary, summarize_records
from imipath.evaluation.runner import git_commit, run_bench
from imipath.evaluation.suites import Suite
from imipath.evaluation.tables import (
    Reproduction,
    ratio_rows,
    side_by_side_markdown,
    table_latex,
    table_markdown,
    table_rows,
    verdict,
)
from imipath.extras import require_extra
from imipath.files import atomic_write, check_out_path, folder_lock, read_json, write_json
from imipath.parallel import Executor, session
from imipath.planners import available_planners
from imipath.registry import parse_spec

logger = logging.getLogger(__name__)

QUICK_INSTANCES = 10
"""Instances per suite in ``--quick`` mode."""

UNSEEN_CAPTION = "on the grids that are no window of a training map"
"""Caption suffix of the tables over a suite's unseen instances (the 11x11 and 15x15 paper
suites keep the small windows that recur naturally in training maps; docs/data.md)."""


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
    on_resume: Callable[[str, str, int, int], None] | None = None,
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
        on_resume: called with (suite, planner, kept rows, rows to run) for a run that resumes.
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
                resumed = None
                if on_resume is not None:
                    resumed = functools.partial(on_resume, suite_name, planner)
                run_bench(
                    suite,
                    [planner],
                    run_dir,
                    workers=workers,
                    progress=progress,
                    executor=executor,
                    on_resume=resumed,
                )
                records.setdefault(suite_name, []).extend(_read(run_dir / "instances.csv", suite))
    for table in tables:
        blocks = [b for b in table.blocks if b.suite in suites]
        every = [_summarize(b, suites[b.suite], records.get(b.suite, [])) for b in blocks]
        unseen = [
            _summarize_unseen(b, suites[b.suite], records.get(b.suite, []))
            for b in blocks
            if suites[b.suite].params.get("seen")
        ]
        # a block without a row (no unseen grid among a quick run's instances) is left out
        rep.tables[table.slug] = [s for s in every if s.rows]
        rep.unseen[table.slug] = [s for s in unseen if s.rows]
    rep.wall_s = time.perf_counter() - t0
    rep.walls = _record_wall(out, rep.wall_s)
    return rep


WALL_FILE = "wall.json"
"""Per output folder: the wall time of every reproduction call that wrote it (resumes add)."""


def _record_wall(out: Path, wall_s: float) -> list[float]:
    """Append ``wall_s`` to ``out/wall.json``; every call's wall time so far, in order."""
    path = out / WALL_FILE
    walls: list[float] = []
    if path.is_file():
        try:
            walls = [float(w) for w in read_json(path).get("walls_s", [])]
        except (ImipathError, TypeError, ValueError):
            walls = []  # an unreadable record starts again; the rows themselves are kept
    walls.append(round(wall_s, 1))
    out.mkdir(parents=True, exist_ok=True)
    write_json(path, {"walls_s": walls})
    return walls


def _wall_line(rep: Reproduction) -> str:
    """``wall time 24.8 min``; after resumes, the sum over the calls and this call's share."""
    walls = rep.walls or [rep.wall_s]
    line = f"wall time {sum(walls) / 60:.1f} min"
    if len(walls) > 1:
        line += f" over {len(walls)} calls into this folder (this one: {walls[-1] / 60:.1f} min)"
    return line


def _read(path: Path, suite: Suite) -> list[InstanceRecord]:
    from imipath.evaluation.runner import read_instances

    return [r for r in read_instances(path) if r.instance < len(suite)]


def _summarize(
    block: Block, suite: Suite, records: list[InstanceRecord], label: str | None = None
) -> Summary:
    ran = {r.planner for r in records}
    planners = [p for p in block.planners if p in ran]
    reference = block.reference if block.reference in ran else None
    return summarize_records(
        [r for r in records if r.planner in planners],
        planners,
        suite=label or suite.name,
        version=suite.version,
        checksum=suite.checksum,
        reference=reference,
        scenes=suite.scenes,
    )


def _summarize_unseen(block: Block, suite: Suite, records: list[InstanceRecord]) -> Summary:
    """The block over the instances whose grid is no window of a training map."""
    seen = set(suite.params["seen"])
    label = f"{suite.name}, the {len(suite) - len(seen & set(range(len(suite))))} unseen grids"
    kept = [r for r in records if r.instance not in seen]
    return _summarize(block, suite, kept, label)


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
    plots = plot_ratios(ratio_points(rep, tables), out / "plots")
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
        f"- Instances per suite: {n}; {_wall_line(rep)}",
        "",
    ]
    head += ["### Verdict", "", *(f"- {line}" for line in verdict(rep, tables)), ""]
    if rep.skipped:
        head += ["Not run:", ""] + [f"- {s}" for s in rep.skipped] + [""]
    body = [table_markdown(t, rep.tables[t.slug]) for t in tables if rep.tables.get(t.slug)]
    body += [
        table_markdown(replace(t, caption=f"{t.caption}: {UNSEEN_CAPTION}"), rep.unseen[t.slug])
        for t in tables
        if rep.unseen.get(t.slug)
    ]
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
    on_resume: Callable[[str, str, int, int], None] | None = None,
) -> tuple[Reproduction, Path]:
    """Run the tables and write every output; returns the reproduction and ``results.md``.

    Raises:
        MissingExtraError: matplotlib (``imipath[viz]``) is missing; checked before running.
        ConfigError: ``out_dir`` is empty, a file, or in use by another run.
    """
    require_extra("viz")
    with folder_lock(check_out_path(out_dir)):
        rep = run_all(
            tables,
            out_dir,
            quick=quick,
            workers=workers,
            data_dir=data_dir,
            progress=progress,
            on_run=on_run,
            executor=executor,
            on_resume=on_resume,
        )
        return rep, write_outputs(rep, tables, command=command, quick=quick, title=title)
