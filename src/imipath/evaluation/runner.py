"""The benchmark runner: every planner on every instance of a suite, resumable, in processes.

Output folder ``DIR``:

- ``config.json``: the suite's identity (name, version, checksum), the planners with their full
  options, the reference, the package version and git commit. A rerun into the same ``DIR``
  must have the same suite identity and planners/options; otherwise it is refused
  (pick a new ``DIR`` or pass ``restart=True``).
- ``instances.csv``: one row per (suite, instance, planner), columns
  :data:`~imipath.evaluation.metrics.INSTANCE_COLUMNS`. Rewritten atomically every few seconds
  and at the end, so an interrupted run loses at most the last few rows; a rerun reads it back
  and runs only the missing rows.
- ``summary.csv`` and ``summary.md``: the paper's table (see :mod:`imipath.evaluation.report`).

Workers are processes (``spawn`` context) running one thread each: the usual thread-count
variables are set to 1 while the pool lives, and torch (when already imported) is limited to one
thread. Each worker warms every planner up once on a tiny empty map, so compilation never lands in
a timed query. Stochastic planners get ``rng = default_rng(instance.seed)`` from the suite, so
results do not depend on the worker count or on the order the rows finish.
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import json
import logging
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np

from imipath import __version__
from imipath.atomic import atomic_write
from imipath.errors import ConfigError, ImipathError
from imipath.evaluation.metrics import INSTANCE_COLUMNS, InstanceRecord
from imipath.evaluation.report import Summary, summarize_records, write_summary
from imipath.evaluation.suites import Suite, SuiteInstance, load_suite
from imipath.planners import Planner, make_planner, planner_class

logger = logging.getLogger(__name__)

THREAD_ENV: tuple[str, ...] = (
    "OMP_NUM_THREADS",
    "MKL_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "NUMEXPR_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
    "NUMBA_NUM_THREADS",
)
"""Environment variables set to ``1`` for worker processes."""

FLUSH_EVERY_S = 3.0
"""Rewrite ``instances.csv`` at least this often (seconds) while rows arrive."""

FLUSH_EVERY_ROWS = 200
"""... and after this many new rows."""

RESULT_FILES = ("instances.csv", "summary.csv", "summary.md", "config.json")
"""The files a run writes (and ``restart`` removes)."""


# --- planners and options ----------------------------------------------------------------------


def shared_options(planners: Sequence[str], **options: Any) -> dict[str, dict[str, Any]]:
    """Per-planner options from options meant for all: each planner gets those it has.

    ``None`` values are dropped. Example: ``shared_options(["astar_global", "astar_local"],
    fov=11)`` gives ``fov`` to ``astar_local`` only.

    Raises:
        ConfigError: an unknown planner name.
    """
    out: dict[str, dict[str, Any]] = {}
    for name in planners:
        cls = planner_class(name)
        known = (
            {f.name for f in dataclasses.fields(cls)} if dataclasses.is_dataclass(cls) else set()
        )
        out[name] = {k: v for k, v in options.items() if v is not None and k in known}
    return out


def _build_planners(
    names: Sequence[str], options: Mapping[str, Mapping[str, Any]] | None
) -> dict[str, Planner]:
    if not names:
        raise ConfigError("give at least one planner")
    dupes = sorted({n for n in names if list(names).count(n) > 1})
    if dupes:
        raise ConfigError(f"planner(s) listed twice: {', '.join(dupes)}")
    options = options or {}
    stray = sorted(set(options) - set(names))
    if stray:
        raise ConfigError(f"options given for planner(s) not run: {', '.join(stray)}")
    return {n: make_planner(n, **dict(options.get(n, {}))) for n in names}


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
    """What must match for a rerun to reuse rows."""
    return {
        "suite": {"name": suite.name, "version": suite.version, "checksum": suite.checksum},
        "planners": [[n, _describe(p)] for n, p in planners.items()],
    }


def _is_bench_folder(out: Path) -> bool:
    """True when ``out/config.json`` is absent or a benchmark run's (it names a suite).

    ``restart`` removes only such folders' files: a training run's ``config.json`` is kept.
    A config that is not JSON counts as a benchmark's only when the folder holds nothing else.
    """
    config_path = out / "config.json"
    if not config_path.exists():
        return True
    try:
        config = json.loads(config_path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {p.name for p in out.iterdir() if not p.name.startswith(".")} <= set(RESULT_FILES)
    return isinstance(config, dict) and {"suite", "planners"} <= set(config)


def _prepare_dir(out: Path, identity: dict[str, Any], *, restart: bool) -> None:
    config_path = out / "config.json"
    if restart:
        if not _is_bench_folder(out):
            raise ConfigError(
                f"{config_path} is not a benchmark run's config; --restart discards only "
                f"benchmark results: pick another --out"
            )
        for name in RESULT_FILES:
            (out / name).unlink(missing_ok=True)
        return
    if not config_path.is_file():
        if (out / "instances.csv").is_file():
            raise ConfigError(
                f"{out} holds instances.csv but no config.json; pick a new --out or pass --restart"
            )
        return
    try:
        old = json.loads(config_path.read_text())
    except json.JSONDecodeError as exc:
        raise ConfigError(f"{config_path} is not valid JSON ({exc}); pass --restart") from None
    if not isinstance(old, dict):
        raise ConfigError(f"{config_path} is not a JSON object; pick a new --out")
    mismatch = [k for k in identity if old.get(k) != identity[k]]
    if mismatch:
        raise ConfigError(
            f"{out} holds results of a different run ({' and '.join(mismatch)} differ); "
            f"pick a new --out or pass --restart to discard them"
        )


def _write_config(out: Path, identity: dict[str, Any], extra: dict[str, Any]) -> None:
    with atomic_write(out / "config.json") as fh:
        json.dump({**identity, **extra}, fh, indent=2, sort_keys=True)
        fh.write("\n")


def read_instances(path: str | Path) -> list[InstanceRecord]:
    """Read ``instances.csv`` back (an absent file reads as no rows).

    Raises:
        ConfigError: a header other than :data:`INSTANCE_COLUMNS` or a malformed row.
    """
    p = Path(path)
    if not p.is_file():
        return []
    with p.open(newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        if tuple(reader.fieldnames or ()) != INSTANCE_COLUMNS:
            raise ConfigError(
                f"{p}: columns {reader.fieldnames} are not {list(INSTANCE_COLUMNS)}; "
                f"pick a new --out or pass --restart"
            )
        return [InstanceRecord.from_row(row) for row in reader]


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

_WARMUP_GRID = np.zeros((5, 5), dtype=bool)


@contextlib.contextmanager
def _one_thread_env() -> Iterator[None]:
    """Set :data:`THREAD_ENV` to 1 while the block runs (child processes inherit it)."""
    saved = {k: os.environ.get(k) for k in THREAD_ENV}
    os.environ.update(dict.fromkeys(THREAD_ENV, "1"))
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@contextlib.contextmanager
def _workers_ignore_ctrl_c() -> Iterator[None]:
    """Ignore SIGINT while worker processes start (they inherit it): Ctrl-C reaches the parent
    alone, which stops the pool and exits with one line instead of a traceback per worker."""
    try:
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:  # not the main thread: leave the signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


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
        for name, planner in planners.items():
            try:
                planner.plan(_WARMUP_GRID, (0, 0), (4, 4), rng=np.random.default_rng(0))
            except ImipathError as exc:  # it rejects tiny maps; it warms up on its first row
                logger.debug("warm-up of %s skipped: %s", name, exc)


def _run_task(index: int, planner_name: str) -> InstanceRecord:
    inst: SuiteInstance = _WORKER["instances"][index]
    planner: Planner = _WORKER["planners"][planner_name]
    result = planner.plan(inst.grid, inst.start, inst.goal, rng=inst.rng())
    return InstanceRecord.from_result(_WORKER["suite"], inst.index, planner_name, result)


# --- the run -----------------------------------------------------------------------------------


def run_bench(
    suite: Suite | str,
    planners: Sequence[str],
    out_dir: str | Path,
    *,
    workers: int = 1,
    reference: str | None = None,
    planner_options: Mapping[str, Mapping[str, Any]] | None = None,
    progress: bool = False,
    restart: bool = False,
    warmup: bool = True,
) -> Summary:
    """Run ``planners`` on every instance of ``suite`` and write the result files to ``out_dir``.

    Args:
        suite: a :class:`Suite` (e.g. ``load_suite("large").head(10)``) or a suite name.
        planners: registry names, in table order.
        out_dir: the output folder (created when missing); see the module docstring.
        workers: processes; 1 runs in this process.
        reference: the planner the others are marked against (APL_p), or None.
        planner_options: per-planner options, ``{name: {option: value}}``
            (see :func:`shared_options`).
        progress: show a tqdm progress bar on stderr.
        restart: discard earlier results in ``out_dir`` instead of resuming.
        warmup: run each planner once on a tiny map before timing (per worker).

    Returns:
        The summary of all rows of this suite and these planners.

    Raises:
        ConfigError: bad arguments, or ``out_dir`` holding results of another configuration.
    """
    if isinstance(suite, str):
        suite = load_suite(suite)
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(f"workers must be a positive integer, got {workers!r}")
    built = _build_planners(planners, planner_options)
    if reference is not None and reference not in built:
        raise ConfigError(f"reference {reference!r} is not one of the planners: {', '.join(built)}")
    out = Path(out_dir)
    identity = _identity(suite, built)
    _prepare_dir(out, identity, restart=restart)
    out.mkdir(parents=True, exist_ok=True)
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
    records = {r.key: r for r in read_instances(out / "instances.csv")}
    todo = [
        (i, name)
        for i in range(len(suite))
        for name in built
        if (suite.name, i, name) not in records
    ]
    logger.info("%s: %d rows done, %d to run", out, len(records), len(todo))
    _execute(suite, built, todo, records, out / "instances.csv", workers, progress, warmup)
    wanted = [
        r
        for r in records.values()
        if r.suite == suite.name and r.instance < len(suite) and r.planner in built
    ]
    summary = summarize_records(
        wanted,
        list(built),
        suite=suite.name,
        version=suite.version,
        checksum=suite.checksum,
        reference=reference,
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
        if workers == 1:
            previous = _torch_one_thread()
            try:
                _init_worker(suite.name, suite.instances, planners, warmup)
                for i, name in todo:
                    add(_run_task(i, name))
            finally:
                _WORKER.clear()
                if previous is not None:
                    sys.modules["torch"].set_num_threads(previous)
        else:
            _run_pool(suite, planners, todo, workers, warmup, add)
    finally:
        bar.close()
        if pending or not csv_path.is_file():
            _write_instances(csv_path, records, list(planners))


def _run_pool(
    suite: Suite,
    planners: dict[str, Planner],
    todo: list[tuple[int, str]],
    workers: int,
    warmup: bool,
    add: Any,
) -> None:
    with _one_thread_env():
        with _workers_ignore_ctrl_c():  # every worker starts at a submit, inside this block
            pool = ProcessPoolExecutor(
                max_workers=min(workers, len(todo)),
                mp_context=get_context("spawn"),
                initializer=_init_worker,
                initargs=(suite.name, suite.instances, planners, warmup),
            )
            futures: set[Future[InstanceRecord]] = {pool.submit(_run_task, i, n) for i, n in todo}
        try:
            while futures:
                done, futures = wait(futures, timeout=FLUSH_EVERY_S, return_when=FIRST_COMPLETED)
                for fut in done:
                    add(fut.result())
        except KeyboardInterrupt:
            _stop_workers(pool)  # rows already added are kept (the caller flushes them)
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


def _stop_workers(pool: ProcessPoolExecutor) -> None:
    """Terminate the workers now rather than wait for their running instances."""
    processes = getattr(pool, "_processes", None) or {}
    for process in list(processes.values()):
        with contextlib.suppress(OSError, AttributeError):
            process.terminate()
