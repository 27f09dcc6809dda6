"""The benchmark runner: every planner on every instance of a suite, resumable, in processes.

Output folder ``DIR``:

- ``config.json``: the suite's identity (name, version, checksum), the planners with their full
  options, the sha256 of every model file they read, the reference, the package version and git
  commit. A rerun into the same ``DIR`` must have the same suite identity, planners/options and
  model files; otherwise it is refused (pick a new ``DIR`` or pass ``restart=True``).
- ``instances.csv``: one row per (suite, instance, planner), columns
  :data:`~imipath.evaluation.metrics.INSTANCE_COLUMNS`. Rewritten atomically every few seconds
  and at the end, so an interrupted run loses at most the last few rows; a rerun reads it back
  and runs only the missing rows.
- ``summary.csv`` and ``summary.md``: the paper's table (see :mod:`imipath.evaluation.report`).

Workers are processes (a local ``spawn`` pool, or Ray actors: :mod:`imipath.parallel`) running
one thread each: the usual thread-count variables are set to 1, and torch (when already imported)
is limited to one thread. The driver writes every file, so the executor never changes a row.
Each worker warms every planner up once on a tiny empty map, so compilation never lands in a
timed query. Stochastic planners get ``rng = default_rng(instance.seed)`` from the suite, so
results do not depend on the worker count or on the order the rows finish.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import logging
import math
import subprocess
import sys
import time
from collections.abc import Callable, Collection, Mapping, Sequence
from pathlib import Path
from typing import Any

from imipath import __version__
from imipath.errors import ConfigError
from imipath.evaluation.builders import load_suite
from imipath.evaluation.metrics import (
    INSTANCE_COLUMNS,
    LEGACY_COLUMNS,
    InstanceRecord,
    check_metric_set,
    current_names,
)
from imipath.evaluation.report import Summary, summarize_records, write_summary
from imipath.evaluation.suites import Suite, SuiteInstance
from imipath.files import (
    atomic_write,
    check_out_path,
    file_sha256,
    folder_lock,
    is_folder_of,
    remove_inside,
    write_json,
)
from imipath.grid.sampling import connected_components
from imipath.options import short_repr
from imipath.parallel import Executor, run_unordered
from imipath.planners import Planner, make_planner, planner_spec
from imipath.planners.engine.base import warm_up
from imipath.planners.engine.result import Status
from imipath.registry import Spec

logger = logging.getLogger(__name__)


FLUSH_EVERY_S = 3.0
"""Rewrite ``instances.csv`` at least this often (seconds) while rows arrive."""

FLUSH_EVERY_ROWS = 200
"""... and after this many new rows."""

IN_PROCESS_ROWS = 12
"""A local run of at most this many rows runs in this process whatever ``workers`` says:
starting worker processes (imports, compiled kernels, the network) costs more than they save
(``imipath reproduce --quick``: 10 rows per run, 2.3x faster in process)."""

RESULT_FILES = ("instances.csv", "summary.csv", "summary.md", "config.json")
"""The files a run writes (and ``restart`` removes)."""


# --- planners and options ----------------------------------------------------------------------


def shared_options(planners: Sequence[str | Spec], **options: Any) -> dict[str, dict[str, Any]]:
    """Per-planner options from options meant for all: each planner gets those it has.

    ``None`` values are dropped, and so is an option the planner's spec sets itself (the spec
    is more specific). Example: ``shared_options(["astar_global", "astar_local@fov=9"], fov=11,
    max_steps=500)`` gives ``max_steps`` only to ``astar_local@fov=9``.

    Raises:
        ConfigError: an unknown planner name or a malformed spec.
    """
    out: dict[str, dict[str, Any]] = {}
    for spec in map(planner_spec, planners):
        known = spec.values()
        out[spec.text] = {
            k: v
            for k, v in options.items()
            if v is not None and (known is None or k in known) and k not in spec.given
        }
    return out


def _build_planners(
    specs: Sequence[str | Spec],
    options: Mapping[str, Mapping[str, Any]] | None,
    *,
    scenes: bool = False,
) -> dict[str, Planner]:
    """The planners by name; for a scene suite, each spec's dynamic counterpart
    (:func:`~imipath.planners.dynamic.planners.scene_planner_spec`), given the options it has.

    Raises:
        ConfigError: no planner, one listed twice, options for a planner not run, an unknown
            spec, or (scenes) a planner that cannot play a scene.
    """
    if scenes:
        from imipath.planners.dynamic.planners import scene_planner_spec

        renamed = {str(s): scene_planner_spec(str(s)) for s in specs}
        specs = list(renamed.values())
        moved: dict[str, Mapping[str, Any]] = {}
        for key, opts in (options or {}).items():  # each keeps the options its counterpart has
            name = renamed.get(key, key)
            known = planner_spec(name).values() if key in renamed else None
            moved[name] = {o: v for o, v in opts.items() if known is None or o in known}
        options = moved
    names = [str(s) for s in specs]
    if not names:
        raise ConfigError("give at least one planner")
    dupes = sorted({n for n in names if list(names).count(n) > 1})
    if dupes:
        raise ConfigError(f"planner(s) listed twice: {', '.join(dupes)}")
    options = options or {}
    stray = sorted(set(options) - set(names))
    if stray:
        raise ConfigError(f"options given for planner(s) not run: {', '.join(stray)}")
    built = {str(s): make_planner(s, **dict(options.get(str(s), {}))) for s in specs}
    if scenes:
        bad = [n for n, p in built.items() if not callable(getattr(p, "plan_scene", None))]
        if bad:
            raise ConfigError(f"{', '.join(bad)}: not a planner of dynamic scenes")
    return built


def step_budget(planner: Planner, suite: Suite) -> int | None:
    """The step budget of ``planner``'s episodes on ``suite`` (actions): its ``max_steps``, or
    ``H * W`` (the default) when the suite's maps share one shape; None for a planner without
    ``max_steps`` (an offline search) or a default budget that differs between maps."""
    if not hasattr(planner, "max_steps"):
        return None
    if planner.max_steps is not None:
        return int(planner.max_steps)
    shapes = {inst.grid.shape for inst in suite.instances}
    if len(shapes) != 1:
        return None
    ((h, w),) = shapes
    return int(h * w)


def _describe(planner: Planner) -> dict[str, Any]:
    """The planner's full options, JSON-normalised."""
    opts: dict[str, Any] = {}
    if dataclasses.is_dataclass(planner) and not isinstance(planner, type):
        opts = dataclasses.asdict(planner)
    normalised: dict[str, Any] = json.loads(json.dumps(opts, sort_keys=True, default=str))
    return normalised


# --- config and resume -------------------------------------------------------------------------


def git_commit() -> str | None:
    """The commit of the checkout this package runs from, or None outside a git checkout."""
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=Path(__file__).resolve().parent,
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None


def _identity(suite: Suite, planners: Mapping[str, Planner]) -> dict[str, Any]:
    """What must match for a rerun to reuse rows (with ``models`` where a planner reads a
    model file)."""
    identity: dict[str, Any] = {
        "suite": {"name": suite.name, "version": suite.version, "checksum": suite.checksum},
        "planners": [[n, _describe(p)] for n, p in planners.items()],
    }
    models = _model_files(planners)
    if models:
        identity["models"] = models
    return identity


def _model_files(planners: Mapping[str, Planner]) -> dict[str, str]:
    """The SHA-256 of every model file the planners read, by the path given."""
    paths = {getattr(p, "model", None) for p in planners.values()}
    return {
        path: file_sha256(path)
        for path in sorted(p for p in paths if isinstance(p, str) and Path(p).is_file())
    }


def _is_bench_folder(out: Path) -> bool:
    """True when ``out/config.json`` is absent or a benchmark run's (it names a suite).

    ``restart`` removes only such folders' files: a training run's ``config.json`` is kept.
    """
    return is_folder_of(out, ("suite", "planners"), RESULT_FILES)


def _prepare_dir(out: Path, identity: dict[str, Any], *, restart: bool) -> None:
    config_path = out / "config.json"
    if restart:
        if not _is_bench_folder(out):
            raise ConfigError(
                f"{config_path} is not a benchmark run's config; --restart discards only "
                f"benchmark results: pick another --out"
            )
        remove_inside(out, RESULT_FILES)
        return
    if not config_path.is_file():
        if (out / "instances.csv").is_file():
            raise ConfigError(
                f"{out} holds instances.csv but no config.json; pick a new --out or pass --restart"
            )
        return
    try:
        old = json.loads(config_path.read_text(encoding="utf-8"))
    except (ValueError, RecursionError) as exc:
        raise ConfigError(f"{config_path} is not valid JSON ({exc}); pass --restart") from None
    if not isinstance(old, dict):
        raise ConfigError(f"{config_path} is not a JSON object; pick a new --out")
    before = old.get("models")
    before = before if isinstance(before, dict) else {}
    changed = [
        p for p, digest in identity.get("models", {}).items() if before.get(p, digest) != digest
    ]
    if changed:
        raise ConfigError(
            f"the model file {', '.join(changed)} changed since {out} was run (its sha256 "
            f"differs): pass --restart to discard the old rows or pick another --out"
        )
    mismatch = [k for k in ("suite", "planners", "models") if old.get(k) != identity.get(k)]
    if mismatch:
        raise ConfigError(
            f"{out} holds results of a different run ({' and '.join(mismatch)} differ); "
            f"pick a new --out or pass --restart to discard them"
        )


def _write_config(out: Path, identity: dict[str, Any], extra: dict[str, Any]) -> None:
    write_json(out / "config.json", {**identity, **extra})


def read_instances(
    path: str | Path,
    *,
    suite: str | None = None,
    planners: Collection[str] | None = None,
    instances: Sequence[SuiteInstance] | None = None,
) -> list[InstanceRecord]:
    """Read ``instances.csv`` back (an absent file reads as no rows); a resume trusts only
    rows that a run could have written.

    Args:
        path: the file (UTF-8, a byte order mark allowed).
        suite: when given, every row must be of this suite.
        planners: when given, every row must be of one of these planners.
        instances: when given, the suite's instances: a solved row must have gone at least
            the octile distance (and the king-move count) from its start to its goal.

    Raises:
        ConfigError: an empty file, text that is not UTF-8 or not CSV, a header other than
            :data:`INSTANCE_COLUMNS`, a torn or impossible row (see
            :meth:`InstanceRecord.from_row`), a row of another suite or planner, a solved row
            shorter than its query allows, a ``no_path`` row of a connected query, or a
            (suite, instance, planner) key written twice. The message ends with the fix.
    """
    p = Path(path)
    if not p.is_file():
        return []
    fix = f"delete {p.parent} or pass a new --out (or --restart to discard its rows)"
    try:
        with p.open(newline="", encoding="utf-8-sig") as fh:
            return _trusted_rows(csv.DictReader(fh), str(p), suite, planners, instances)
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{p}: byte {exc.start} is not UTF-8 text; {fix}") from None
    except csv.Error as exc:
        raise ConfigError(f"{p}: not CSV ({exc}); {fix}") from None
    except ConfigError as exc:
        raise ConfigError(f"{exc}; {fix}") from None


def _trusted_rows(
    reader: csv.DictReader[str],
    name: str,
    suite: str | None,
    planners: Collection[str] | None,
    instances: Sequence[SuiteInstance] | None,
) -> list[InstanceRecord]:
    if reader.fieldnames is None:
        raise ConfigError(f"{name} is empty: not even the header row")
    if current_names(reader.fieldnames) not in (INSTANCE_COLUMNS, LEGACY_COLUMNS):
        raise ConfigError(
            f"{name}: the header {short_repr(','.join(reader.fieldnames))} is not "
            f"{','.join(INSTANCE_COLUMNS)}"
        )
    records: list[InstanceRecord] = []
    lines: dict[tuple[str, int, str], int] = {}
    for row in reader:
        where = f"{name} line {reader.line_num}"
        record = InstanceRecord.from_row(row, where)
        if suite is not None and record.suite != suite:
            raise ConfigError(f"{where} is of suite {short_repr(record.suite)}, not {suite!r}")
        if planners is not None and record.planner not in planners:
            raise ConfigError(f"{where} is of planner {short_repr(record.planner)}, not run here")
        if record.key in lines:
            raise ConfigError(f"{where} repeats the row of line {lines[record.key]}")
        if instances is not None and record.instance < len(instances):
            problem = _impossible(record, instances[record.instance])
            if problem:
                raise ConfigError(f"{where}: {problem}")
        lines[record.key] = reader.line_num
        records.append(record)
    return records


def _impossible(record: InstanceRecord, inst: SuiteInstance) -> str:
    """What makes a row impossible for its query (``""``: nothing): solved in fewer moves or
    a shorter length than its start and goal are apart, or ``no_path`` where a path joins
    them on the true map (static queries; a scene's moving obstacles can close its paths)."""
    if record.status == Status.NO_PATH.value and inst.scene is None:
        labels = connected_components(inst.grid)
        if labels[inst.start] == labels[inst.goal]:
            return "no_path, but a path joins its start and goal on the map"
    if not record.solved:
        return ""
    dr, dc = abs(inst.start[0] - inst.goal[0]), abs(inst.start[1] - inst.goal[1])
    moves, octile = max(dr, dc), abs(dr - dc) + math.sqrt(2.0) * min(dr, dc)
    if record.steps < moves or record.length < octile - 1e-6:
        return (
            f"solved in {record.steps} steps of length {record.length:g}, but its start and goal "
            f"are {moves} moves (length {octile:.3f}) apart"
        )
    return ""


def _write_instances(
    path: Path, records: Mapping[tuple[str, int, str], InstanceRecord], planners: Sequence[str]
) -> None:
    """Rows sorted by suite, instance, then ``planners`` order (others after, by name)."""
    order = {name: k for k, name in enumerate(planners)}
    rows = sorted(
        records.values(),
        key=lambda r: (r.suite, r.instance, order.get(r.planner, len(order)), r.planner),
    )
    with atomic_write(path, newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=INSTANCE_COLUMNS)
        writer.writeheader()
        writer.writerows(r.to_row() for r in rows)


# --- workers -----------------------------------------------------------------------------------

_WORKER: dict[str, Any] = {}
"""Per-process state: the suite's instances and the planners (set by :func:`_init_worker`)."""


def _torch_one_thread() -> int | None:
    """Limit torch to one thread if it is imported; returns the previous count."""
    torch = sys.modules.get("torch")
    if torch is None:
        return None
    previous = int(torch.get_num_threads())
    torch.set_num_threads(1)
    return previous


def _init_worker(
    suite_name: str,
    instances: tuple[SuiteInstance, ...],
    planners: dict[str, Planner],
    warmup: bool,
) -> None:
    _torch_one_thread()
    _WORKER.update(suite=suite_name, instances=instances, planners=planners)
    if warmup:
        for planner in planners.values():
            warm_up(planner)


def _run_task(task: tuple[int, str]) -> InstanceRecord:
    index, planner_name = task
    inst: SuiteInstance = _WORKER["instances"][index]
    planner: Planner = _WORKER["planners"][planner_name]
    if inst.scene is not None:  # an episode in a scene suite
        result = planner.plan_scene(inst.scene, rng=inst.rng())  # type: ignore[attr-defined]
    else:
        result = planner.plan(inst.grid, inst.start, inst.goal, rng=inst.rng())
    return InstanceRecord.from_result(_WORKER["suite"], inst.index, planner_name, result)


# --- the run -----------------------------------------------------------------------------------


def run_bench(
    suite: Suite | str,
    planners: Sequence[str | Spec],
    out_dir: str | Path,
    *,
    workers: int = 1,
    reference: str | None = None,
    planner_options: Mapping[str, Mapping[str, Any]] | None = None,
    progress: bool = False,
    restart: bool = False,
    warmup: bool = True,
    executor: Executor | None = None,
    on_resume: Callable[[int, int], None] | None = None,
) -> Summary:
    """Run ``planners`` on every instance of ``suite`` and write the result files to ``out_dir``.

    Args:
        suite: a :class:`Suite` (e.g. ``load_suite("large").head(10)``) or a suite name. The
            instances of a scene suite (``dynamic``) are played as episodes.
        planners: specs (text, or parsed by :func:`~imipath.planners.planner_spec`), in table
            order; on a scene suite a static name runs as its dynamic counterpart
            (``astar_local`` as ``dynamic_astar_local``, ``astar_global`` as ``dynamic_oracle``).
        out_dir: the output folder (created when missing); see the module docstring.
        workers: processes; 1 (or a run of at most :data:`IN_PROCESS_ROWS` rows) runs in this
            process.
        reference: the planner the others are marked against (APL_p), or None.
        planner_options: per-planner options, ``{name: {option: value}}``
            (see :func:`shared_options`).
        progress: show a tqdm progress bar on stderr.
        restart: discard earlier results in ``out_dir`` instead of resuming.
        warmup: run each planner once on a tiny map before timing (per worker).
        executor: where the rows run (:class:`~imipath.parallel.Executor`; default the local
            pool). The rows do not depend on it: a run resumes under another executor.
        on_resume: called with ``(kept, to_run)`` before running when ``out_dir`` already holds
            rows of this run (the CLI prints "kept N rows, running M").

    Returns:
        The summary of all rows of this suite and these planners.

    Raises:
        ConfigError: bad arguments (an unknown ``suite.metrics`` too), or ``out_dir`` holding
            results of another configuration.
    """
    out = check_out_path(out_dir)
    if isinstance(suite, str):
        suite = load_suite(suite)
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(f"workers must be a positive integer, got {workers!r}")
    check_metric_set(suite.metrics)  # before any row runs
    built = _build_planners(planners, planner_options, scenes=suite.scenes)
    if reference is not None and reference not in built:
        raise ConfigError(f"reference {reference!r} is not one of the planners: {', '.join(built)}")
    identity = _identity(suite, built)
    with folder_lock(out):
        _prepare_dir(out, identity, restart=restart)
        records = {
            r.key: r
            for r in read_instances(
                out / "instances.csv",
                suite=suite.name,
                planners=built,
                instances=suite.instances,
            )
        }
        _write_config(
            out,
            identity,
            {
                "n": len(suite),
                "limit": suite.limit,
                "reference": reference,
                "workers": workers,
                "imipath_version": __version__,
                "git_commit": git_commit(),
            },
        )
        todo = [
            (i, name)
            for i in range(len(suite))
            for name in built
            if (suite.name, i, name) not in records
        ]
        logger.info("%s: %d rows done, %d to run", out, len(records), len(todo))
        if records and on_resume is not None:
            on_resume(len(records), len(todo))
        _execute(
            suite, built, todo, records, out / "instances.csv", workers, progress, warmup, executor
        )
        wanted = sorted(  # in instance order, so the summary's float sums never depend on timing
            (r for r in records.values() if r.instance < len(suite)),
            key=lambda r: (r.instance, r.planner),
        )
        summary = summarize_records(
            wanted,
            list(built),
            suite=suite.name,
            version=suite.version,
            checksum=suite.checksum,
            reference=reference,
            scenes=suite.scenes,
            metrics=suite.metrics,
            step_budgets={name: step_budget(p, suite) for name, p in built.items()},
        )
        write_summary(summary, out)
    return summary


def _execute(
    suite: Suite,
    planners: dict[str, Planner],
    todo: list[tuple[int, str]],
    records: dict[tuple[str, int, str], InstanceRecord],
    csv_path: Path,
    workers: int,
    progress: bool,
    warmup: bool,
    executor: Executor | None,
) -> None:
    """Run ``todo`` and add the records, flushing ``csv_path`` as rows arrive."""
    from tqdm import tqdm

    bar = tqdm(total=len(todo), desc=suite.name, unit="run", disable=not progress, file=sys.stderr)
    pending = 0
    last_flush = time.monotonic()

    def add(record: InstanceRecord) -> None:
        nonlocal pending, last_flush
        records[record.key] = record
        pending += 1
        bar.update(1)
        if pending >= FLUSH_EVERY_ROWS or time.monotonic() - last_flush >= FLUSH_EVERY_S:
            _write_instances(csv_path, records, list(planners))
            pending, last_flush = 0, time.monotonic()

    try:
        if not todo:
            return
        local = executor is None or executor.kind == "local"
        if local and (workers == 1 or len(todo) <= IN_PROCESS_ROWS):
            previous = _torch_one_thread()
            try:
                _init_worker(suite.name, suite.instances, planners, warmup)
                for task in todo:
                    add(_run_task(task))
            finally:
                _WORKER.clear()
                if previous is not None:
                    sys.modules["torch"].set_num_threads(previous)
        else:
            results = run_unordered(
                _run_task,
                todo,
                workers=workers,
                initializer=_init_worker,
                initargs=(suite.name, suite.instances, planners, warmup),
                executor=executor,
            )
            for _, record in results:
                add(record)
    finally:
        bar.close()
        if pending or not csv_path.is_file():
            _write_instances(csv_path, records, list(planners))
