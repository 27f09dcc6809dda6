"""A study: its data, its runs in processes, its curves, summaries and tables."""

from __future__ import annotations

import csv
import io
import math
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from imipath.data.generate import generate_dataset
from imipath.errors import ConfigError
from imipath.evaluation.ablation.protocol import (
    ARCHITECTURES,
    DATA_SCALES,
    EXPERTS,
    IMIPATH,
    POLICY,
    REFERENCE,
    STUDIES,
    TWIN,
    Protocol,
    Setting,
    data_dir,
    dataset_config,
    quick_protocol,
    read_study_json,
    study_settings,
)
from imipath.evaluation.ablation.runs import (
    FOV_FILE,
    FOV_SUITE,
    RunTask,
    _read_outcomes,
    run_dir,
    run_task,
    state_info,
)
from imipath.evaluation.ablation.validation import _outcomes_of, reference_outcomes, twin_outcomes
from imipath.evaluation.ablation.win_ratio import Outcome, is_win, paired, t_interval, win_ratio
from imipath.files import atomic_write, check_out_path, folder_lock, write_json
from imipath.parallel import Executor, run_unordered, session


@dataclass(frozen=True, kw_only=True)
class StudyResult:
    """What :func:`run_study` wrote.

    Attributes:
        study: the study name.
        folder: ``out / study``.
        points: every curve point (rows of ``curves.csv``).
        summary: per setting and epoch (rows of ``summary.csv``); ``instances.csv`` beside
            them holds every run's last-epoch outcome per instance (:func:`instance_rows`).
        table: the expert table's rows (expert study; else empty).
        wall_s: wall time of this call.
    """

    study: str
    folder: Path
    points: list[dict[str, Any]]
    summary: list[dict[str, Any]]
    table: list[dict[str, Any]] = field(default_factory=list)
    wall_s: float = 0.0


def read_protocol(out: Path) -> Protocol:
    """The protocol an ablation folder was run under.

    Raises:
        ConfigError: ``out`` holds no ablation study.
    """
    path = out / "protocol.json"
    if not path.is_file():
        raise ConfigError(f"{out} holds no ablation study (no protocol.json)")
    data = read_study_json(path)
    missing = sorted({f.name for f in fields(Protocol)} - set(data))
    if missing:
        raise ConfigError(f"{path}: not an ablation protocol (no {', '.join(missing)})")
    try:
        return Protocol(**data)
    except TypeError as exc:
        raise ConfigError(f"{path}: not an ablation protocol ({exc})") from None


def _check_protocol(out: Path, protocol: Protocol) -> None:
    path = out / "protocol.json"
    if path.is_file():
        old = read_study_json(path)
        if old != protocol.to_dict():
            raise ConfigError(
                f"{out} holds studies run under another protocol ({old}); use another --out"
            )
        return
    out.mkdir(parents=True, exist_ok=True)
    write_json(path, protocol.to_dict())


def prepare_data(
    out: Path,
    expert: str,
    demonstrations: int,
    protocol: Protocol,
    *,
    workers: int = 1,
    executor: Executor | None = None,
    progress: bool = False,
) -> Path:
    """Generate (or finish, or just check) a setting's dataset; returns its folder."""
    config = dataset_config(expert, demonstrations, protocol)
    folder = data_dir(out, expert, demonstrations)
    bar = _bar(progress, total=config.samples, desc=f"data {folder.name}", unit="sample")
    generate_dataset(
        folder,
        config,
        workers=workers,
        executor=executor,
        progress=bar.update if bar is not None else None,
    )
    if bar is not None:
        bar.close()
    return folder


def _bar(progress: bool, *, total: int, desc: str, unit: str) -> Any:
    if not progress:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, leave=False)


def study_tasks(
    study: str, out: Path, protocol: Protocol, *, threads: int = 1, progress: bool = False
) -> list[RunTask]:
    """The runs of ``study``, setting by setting (seeds inner), each once with every curve
    the study needs of it."""
    planners: dict[tuple[str, str, int], list[str]] = {}
    for s in study_settings(study, protocol):
        planners.setdefault((s.expert, s.arch, s.demonstrations), []).append(s.planner)
    return [
        RunTask(
            out=str(out),
            expert=e,
            arch=a,
            demonstrations=d,
            seed=seed,
            planners=tuple(dict.fromkeys(names)),
            protocol=protocol.to_dict(),
            fov=study == "expert",
            threads=threads,
            progress=progress,
        )
        for (e, a, d), names in planners.items()
        for seed in range(protocol.seeds)
    ]


def curve_points(
    out: Path, study: str, protocol: Protocol, reference: Sequence[Outcome]
) -> list[dict[str, Any]]:
    """Every evaluated (setting, seed, epoch) of ``study`` found in ``out``: the WR (ties
    count as wins, :func:`win_ratio`), and the wins, ties and losses against the reference
    (:func:`paired`: a tie is an equal path or two failures, not a win)."""
    points = []
    for s in study_settings(study, protocol):
        for seed in range(protocol.seeds):
            per_epoch = _read_outcomes(run_dir(out, s, seed)).get(s.planner, {})
            for key in sorted(per_epoch, key=int):
                outcomes = _outcomes_of(per_epoch[key])
                versus = paired(outcomes, reference)
                points.append(
                    {
                        "study": study,
                        "setting": s.label,
                        "arch": s.arch,
                        "expert": s.expert,
                        "demonstrations": s.demonstrations,
                        "planner": s.planner,
                        "seed": seed,
                        "epoch": int(key) + 1,
                        "wr": win_ratio(outcomes, reference),
                        "wins": versus.wins,
                        "ties": versus.ties,
                        "losses": versus.losses,
                        "solved": sum(o.solved for o in outcomes),
                        "instances": len(outcomes),
                    }
                )
    return points


REFERENCE_LABEL = "A*_Local (reference)"
"""The reference's setting label in ``instances.csv``."""

TWIN_LABEL = "ImiPath, uniform prior (twin)"
"""The prior-free twin's setting label in ``instances.csv`` and the tables."""


def instance_rows(
    out: Path, study: str, protocol: Protocol, baselines: Mapping[str, Sequence[Outcome]]
) -> list[dict[str, Any]]:
    """Per instance, the outcome of every run of ``study`` at its last evaluated epoch, and
    of the untrained ``baselines`` (label -> outcomes; no seed, no epoch): the rows of
    ``instances.csv``, from which the paired verdicts are computed."""
    rows: list[dict[str, Any]] = []

    def add(label: str, planner: str, seed: int | str, epoch: int | str, outs: Any) -> None:
        rows.extend(
            {
                "setting": label,
                "planner": planner,
                "seed": seed,
                "epoch": epoch,
                "instance": i,
                "solved": int(o.solved),
                "length": o.length,
            }
            for i, o in enumerate(outs)
        )

    for label, outcomes in baselines.items():
        add(label, {REFERENCE_LABEL: REFERENCE, TWIN_LABEL: TWIN}[label], "", "", outcomes)
    for s in study_settings(study, protocol):
        for seed in range(protocol.seeds):
            per_epoch = _read_outcomes(run_dir(out, s, seed)).get(s.planner, {})
            if per_epoch:
                last = max(per_epoch, key=int)
                add(s.label, s.planner, seed, int(last) + 1, _outcomes_of(per_epoch[last]))
    return rows


def summarize_points(points: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per setting and epoch: seeds, mean WR, SD and the 95% t interval of the mean."""
    groups: dict[tuple[str, int], list[float]] = {}
    for p in points:
        groups.setdefault((str(p["setting"]), int(p["epoch"])), []).append(float(p["wr"]))
    rows = []
    for (setting, epoch), values in groups.items():
        mean, low, high = t_interval(values)
        rows.append(
            {
                "setting": setting,
                "epoch": epoch,
                "seeds": len(values),
                "wr_mean": mean,
                "wr_sd": float(np.std(values, ddof=1)) if len(values) > 1 else math.nan,
                "ci_low": low,
                "ci_high": high,
            }
        )
    return rows


def expert_table(out: Path, protocol: Protocol) -> list[dict[str, Any]]:
    """Per expert: ``stapnet`` with each seed's model on the FoV suite, pooled over seeds:
    APL mean ± SD over solved instances, mean time per instance, SR (%), seeds."""
    from imipath.evaluation.metrics import InstanceRecord, summarize

    rows = []
    for s in study_settings("expert", protocol):
        records: list[InstanceRecord] = []
        seeds = 0
        for seed in range(protocol.seeds):
            path = run_dir(out, s, seed) / FOV_FILE
            if path.is_file():
                records.extend(InstanceRecord.from_row(r) for r in read_study_json(path)["records"])
                seeds += 1
        if not records:
            continue
        m = summarize(records)
        rows.append(
            {
                "expert": EXPERTS[s.expert],
                "setting": s.label,
                "suite": FOV_SUITE,
                "seeds": seeds,
                "instances": m.n,
                "apl_mean": m.apl_mean,
                "apl_sd": m.apl_sd,
                "time_s": m.time_s,
                "sr_pct": m.sr_pct,
                "paper_apl": "n/a",
                "paper_time_s": "n/a",
                "paper_sr_pct": "n/a",
            }
        )
    return rows


def write_csv(path: Path, rows: Sequence[Mapping[str, Any]]) -> None:
    """Rows as CSV (floats in round-trip form), atomically; an empty list writes nothing."""
    if not rows:
        return
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: repr(v) if isinstance(v, float) else v for k, v in row.items()})
    with atomic_write(path, "w") as fh:
        fh.write(buf.getvalue())


def read_csv(path: Path) -> list[dict[str, str]]:
    """The rows of a CSV written by :func:`write_csv` (empty when missing)."""
    if not path.is_file():
        return []
    with path.open(newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def collect(out: Path, study: str, protocol: Protocol) -> StudyResult:
    """Write ``STUDY/curves.csv``, ``summary.csv``, ``instances.csv`` (and ``table.csv``) from
    what ``out`` holds."""
    reference = reference_outcomes(out, protocol)
    points = curve_points(out, study, protocol, reference)
    summary = summarize_points(points)
    folder = out / study
    folder.mkdir(parents=True, exist_ok=True)
    write_csv(folder / "curves.csv", points)
    write_csv(folder / "summary.csv", summary)
    baselines = {REFERENCE_LABEL: reference, TWIN_LABEL: twin_outcomes(out, protocol)}
    write_csv(folder / "instances.csv", instance_rows(out, study, protocol, baselines))
    table = expert_table(out, protocol) if study == "expert" else []
    write_csv(folder / "table.csv", table)
    return StudyResult(study=study, folder=folder, points=points, summary=summary, table=table)


def run_study(
    study: str,
    out: str | Path,
    protocol: Protocol,
    *,
    workers: int = 1,
    threads: int = 1,
    executor: Executor | None = None,
    progress: bool = False,
) -> StudyResult:
    """Run (or resume) ``study`` in ``out`` and write its CSV files.

    Args:
        study: one of :data:`STUDIES`.
        out: the output folder (shared by the studies of one protocol).
        protocol: the shared protocol.
        workers: runs trained at once (and dataset shards built at once); 1 runs in this process.
        threads: torch threads per run.
        executor: where the runs go (:class:`~imipath.parallel.Executor`; default the local
            pool). Every worker writes its run folder, so under Ray ``out`` must be a shared path.
        progress: progress bars on stderr.

    Raises:
        ConfigError: an unknown study, a folder in use by another run or of another protocol,
            bad counts.
        DatasetError: a dataset with too few demonstrations.
    """
    root = check_out_path(out)
    study_settings(study, protocol)  # an unknown study fails before anything is written
    with folder_lock(root):
        t0 = time.perf_counter()
        _check_protocol(root, protocol)
        with session(executor, workers):
            reference_outcomes(root, protocol)
            in_process = workers == 1 and (executor is None or executor.kind == "local")
            tasks = study_tasks(
                study, root, protocol, threads=threads, progress=progress and in_process
            )
            ready: set[tuple[str, int]] = set()

            def data_of(task: RunTask) -> RunTask:
                key = (task.expert, task.demonstrations)
                if key not in ready:
                    prepare_data(
                        root, *key, protocol, workers=workers, executor=executor, progress=progress
                    )
                    ready.add(key)
                return task

            bar = _bar(progress, total=len(tasks), desc=study, unit="run")
            results: Iterable[Any]
            if in_process:  # each setting's data just before its runs: small settings finish first
                results = ((t, run_task(data_of(t))) for t in tasks)
            else:
                results = run_unordered(
                    run_task, [data_of(t) for t in tasks], workers=workers, executor=executor
                )
            for _task, _run in results:
                collect(root, study, protocol)  # partial results stay readable while a study runs
                if bar is not None:
                    bar.update(1)
            if bar is not None:
                bar.close()
        result = collect(root, study, protocol)
        return replace(result, wall_s=time.perf_counter() - t0)


__all__ = [
    "ARCHITECTURES",
    "DATA_SCALES",
    "EXPERTS",
    "IMIPATH",
    "POLICY",
    "REFERENCE",
    "STUDIES",
    "Outcome",
    "Protocol",
    "RunTask",
    "Setting",
    "REFERENCE_LABEL",
    "StudyResult",
    "TWIN_LABEL",
    "collect",
    "instance_rows",
    "is_win",
    "read_csv",
    "read_protocol",
    "state_info",
    "quick_protocol",
    "run_study",
    "study_settings",
    "summarize_points",
    "t_interval",
    "win_ratio",
]
