"""Ablations of the decision prior (the paper's Fig. 4, its supplement's Fig. 1 and Table I):
data scale, network architecture and expert quality, as win-ratio curves over training epochs.

Win ratio (WR) of a policy on ``N`` fixed validation instances (the first ``N`` queries drawn from
the validation seed stream of the training maps, never a test suite): an instance is a *win*
when the policy's closed-loop rollout reaches the goal and the reference fails, or both reach it
and the policy's path is no longer than the reference's (ties are wins, as in the authors'
``train_multi.py``); :func:`is_win`. The reference is ``astar_local`` under its default recovery
rule. The policy is ``stapnet`` (argmax of phi, closed loop) with the checkpoint of each epoch;
the end-to-end "ImiPath" curve is ``imipath_astar_local`` with the same checkpoints.

Studies (:func:`study_settings`), each setting trained with ``seeds`` seeds:

- ``data-scale``: STAPNet on 1e4, 2e4, 1e5, 2e5, 3e5 A*_Global demonstrations (a demonstration
  is one expert trajectory, spec §6; the datasets are nested, see :func:`dataset_config`);
- ``architecture``: MLP, PolicyHead, CNN+PolicyHead, FCN+PolicyHead, STAPNet on the first 1e5,
  plus the ImiPath curve (the STAPNet runs' checkpoints);
- ``expert``: STAPNet on 1e5 demonstrations of AS, PFACO and A*_Global, and a table of the
  runs' models on the FoV suite (APL ± SD, time, SR).

Every run is trained by :func:`imipath.training.trainer.train` on one-hot targets of the expert's
own moves (the paper), no augmentation, no early stopping, no DAgger. Runs are keyed by
``(expert, arch, demonstrations, seed)``, so a run serves every study that needs it (STAPNet on
1e5 A*_Global demonstrations is a data-scale point, the architecture study's STAPNet and its
ImiPath curve, and the expert study's A*_Global row).

Output folder (``out``)::

    protocol.json          what every study of the folder shares (refused when it changes)
    validation.json        the reference's outcomes on the instances (rebuilt from the protocol)
    data/EXPERT-DEMOS/     one dataset per expert and demonstration count (imipath generate
                           format; nested, see dataset_config), reused by every study
    runs/EXPERT-ARCH-DEMOS/seed-S/
                           the trainer's run folder, plus epochs/epoch-EEE.safetensors (each
                           epoch's weights), outcomes.json (per planner and epoch, per
                           instance: solved and path length) and fov.json (expert study)
    STUDY/curves.csv       every curve point: setting, seed, epoch, WR, wins, ...
    STUDY/summary.csv      per setting and epoch: mean WR over seeds, SD, 95% t interval
    STUDY/table.csv        expert study: the FoV-suite table
    STUDY/figure.png|pdf   and ablations.md: drawn by ``imipath ablate``
                           (:mod:`imipath.viz.ablation`, :mod:`imipath.evaluation.ablation_report`)

Resume: rerunning the same study into the same folder skips finished shards, epochs and
evaluations; a run killed while training resumes from its state, and an epoch whose weights
reached ``state.safetensors`` but not ``epochs/`` is recovered from there.
"""

from __future__ import annotations

import csv
import io
import json
import logging
import math
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from imipath.data.generate import GenerateConfig, draw_instance, generate_dataset
from imipath.data.shards import read_json
from imipath.errors import CheckpointError, ConfigError, DatasetError, QueryError
from imipath.files import atomic_write, write_json
from imipath.grid.core import Cell
from imipath.options import short_repr
from imipath.parallel import Executor, run_unordered, session
from imipath.planners.registry import make_planner
from imipath.planners.result import Status

logger = logging.getLogger(__name__)

STUDIES: tuple[str, ...] = ("data-scale", "architecture", "expert")
"""Study names of ``imipath ablate --study``."""

REFERENCE = "astar_local"
"""The WR reference: A*_Local under its default recovery rule."""

POLICY = "stapnet"
"""The learned policy alone (closed-loop argmax of phi)."""

IMIPATH = "imipath_astar_local"
"""The end-to-end curve: ImiPath_A*_Local with the epoch's checkpoint."""

DATA_SCALES: tuple[int, ...] = (10_000, 20_000, 100_000, 200_000, 300_000)
"""Demonstrations of the data-scale study (the paper's five training sets)."""

STUDY_DEMONSTRATIONS = 100_000
"""Demonstrations of the architecture and expert studies (the paper does not say; its middle
scale)."""

ARCHITECTURES: dict[str, str] = {
    "mlp": "MLP",
    "policy_head": "PolicyHead",
    "cnn": "CNN+PolicyHead",
    "fcn": "FCN+PolicyHead",
    "stapnet": "STAPNet",
}
"""Architecture name -> the paper's label, in the paper's order."""

EXPERTS: dict[str, str] = {"as": "AS", "pfaco": "PFACO", "astar": "A*_Global"}
"""Expert name -> label, weakest first."""

SAMPLES_PER_DEMONSTRATION: dict[str, float] = {"astar": 19.1, "pfaco": 20.0, "as": 41.9}
"""Mean samples per demonstration on square maps of side 11..40 (measured on 2e4-sample
datasets); a dataset is generated with :data:`DATASET_MARGIN` times this per demonstration."""

DATASET_MARGIN = 1.1
"""Headroom of the dataset size over the expected samples of the demonstrations needed."""

QUICK_FACTOR = 500
"""``--quick`` divides every demonstration count by this."""

TIE_TOL = 1e-9
"""Path lengths closer than this (cells) are a tie (a win)."""

CONFIDENCE = 0.95
"""Level of the t interval of the mean WR over seeds."""


@dataclass(frozen=True, kw_only=True)
class Protocol:
    """What every study in one output folder shares.

    Attributes:
        instances: validation instances of the WR (the paper: 100).
        epochs: training epochs per run (WR after each).
        seeds: training seeds per setting (>= 3 for a confidence band).
        demo_scale: divisor of every demonstration count (1: the paper's; ``--quick``: 500).
        sizes: ``(low, high)`` sides of the square training and validation maps.
        data_seed: dataset seed of :mod:`imipath.data.generate` (also the validation maps').
        val_samples: samples of each dataset's val split (validation loss).
        batch_size: training batch size.
        fov_instances: instances of the FoV suite in the expert table.
        model_config: named network configuration of every run.
    """

    instances: int = 100
    epochs: int = 10
    seeds: int = 3
    demo_scale: int = 1
    sizes: tuple[int, int] = (11, 40)
    data_seed: int = 0
    val_samples: int = 5000
    batch_size: int = 256
    fov_instances: int = 100
    model_config: str = "default"

    def __post_init__(self) -> None:
        for name in ("instances", "epochs", "seeds", "demo_scale", "val_samples", "batch_size"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ConfigError(f"{name} must be a positive integer, got {value!r}")
        object.__setattr__(self, "sizes", tuple(self.sizes))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        out = asdict(self)
        out["sizes"] = list(self.sizes)
        return out

    def demonstrations(self, count: int) -> int:
        """A demonstration count of the paper's protocol at this scale (at least 10)."""
        return max(10, count // self.demo_scale)


def quick_protocol() -> Protocol:
    """The ``--quick`` protocol: tiny datasets on maps of side 11..20, 20 instances, 2 epochs,
    2 seeds."""
    return Protocol(
        instances=20,
        epochs=2,
        seeds=2,
        demo_scale=QUICK_FACTOR,
        sizes=(11, 20),
        val_samples=600,
        fov_instances=20,
    )


@dataclass(frozen=True, kw_only=True)
class Setting:
    """One line of a study's figure.

    Attributes:
        label: legend text.
        arch: network architecture.
        expert: the demonstrations' expert.
        demonstrations: demonstrations trained on (after the protocol's scale).
        planner: whose WR the line shows: :data:`POLICY` or :data:`IMIPATH`.
    """

    label: str
    arch: str = "stapnet"
    expert: str = "astar"
    demonstrations: int
    planner: str = POLICY

    @property
    def run_name(self) -> str:
        """The folder of the setting's runs under ``runs/``."""
        return f"{self.expert}-{self.arch}-{self.demonstrations}"


def _demo_label(n: int) -> str:
    """``10000`` -> ``"1e4"``, ``20000`` -> ``"2e4"``; other counts as digits."""
    exp = int(math.floor(math.log10(n)))
    mant = n / 10**exp
    return f"{mant:g}e{exp}" if mant == int(mant) else str(n)


def study_settings(study: str, protocol: Protocol) -> tuple[Setting, ...]:
    """The lines of ``study`` under ``protocol``.

    Raises:
        ConfigError: an unknown study.
    """
    if study not in STUDIES:
        raise ConfigError(f"unknown study {study!r}; choose from {', '.join(STUDIES)}")
    mid = protocol.demonstrations(STUDY_DEMONSTRATIONS)
    if study == "data-scale":
        scale = f" / {protocol.demo_scale}" if protocol.demo_scale > 1 else ""
        return tuple(
            Setting(
                label=f"{_demo_label(n)} demos{scale}", demonstrations=protocol.demonstrations(n)
            )
            for n in DATA_SCALES
        )
    if study == "architecture":
        arch = [
            Setting(label=label, arch=a, demonstrations=mid) for a, label in ARCHITECTURES.items()
        ]
        return (*arch, Setting(label="ImiPath", demonstrations=mid, planner=IMIPATH))
    return tuple(
        Setting(label=f"STAPNet ({label})", expert=e, demonstrations=mid)
        for e, label in EXPERTS.items()
    )


def dataset_config(expert: str, demonstrations: int, protocol: Protocol) -> GenerateConfig:
    """The generation config of the dataset of a setting: enough training samples for
    ``demonstrations`` of ``expert`` (with :data:`DATASET_MARGIN`) and ``val_samples`` for
    validation.

    The datasets of one expert are nested: a shard's maps are seeded by ``(seed, split, shard,
    j)`` alone and the shards have a fixed size, so the first demonstrations of a smaller
    dataset are the first demonstrations of a larger one (its last shard is the other's
    corresponding shard cut short), and the validation split is the same.
    """
    train = math.ceil(demonstrations * SAMPLES_PER_DEMONSTRATION[expert] * DATASET_MARGIN)
    total = train + protocol.val_samples
    return GenerateConfig(
        samples=total,
        expert=expert,
        seed=protocol.data_seed,
        sizes=protocol.sizes,
        val_fraction=protocol.val_samples / total,
    )


def data_dir(out: Path, expert: str, demonstrations: int) -> Path:
    """The dataset folder of a setting's runs."""
    return out / "data" / f"{expert}-{demonstrations}"


# --- the win ratio and its confidence interval ------------------------------------------------


@dataclass(frozen=True)
class Outcome:
    """A closed-loop rollout's result: reached the goal, and the executed path length (cells)."""

    solved: bool
    length: float


def is_win(policy: Outcome, reference: Outcome) -> bool:
    """The WR rule: the policy reaches the goal, and the reference fails or its path is not
    shorter than the policy's (a tie, within :data:`TIE_TOL`, is a win)."""
    if not policy.solved:
        return False
    return not reference.solved or policy.length <= reference.length + TIE_TOL


def win_ratio(policy: Sequence[Outcome], reference: Sequence[Outcome]) -> float:
    """Share of instances won, in [0, 1]; paired by position.

    Raises:
        ConfigError: different lengths or no instances.
    """
    if len(policy) != len(reference) or not policy:
        raise ConfigError(
            f"win_ratio needs paired outcomes, got {len(policy)} and {len(reference)}"
        )
    return sum(is_win(p, r) for p, r in zip(policy, reference, strict=True)) / len(policy)


def t_interval(
    values: Sequence[float], confidence: float = CONFIDENCE
) -> tuple[float, float, float]:
    """``(mean, low, high)``: the two-sided t interval of the mean (SD with ``ddof = 1``).

    One value gives ``(value, nan, nan)``; identical values a zero-width interval.
    """
    from scipy import stats

    x = np.asarray(values, dtype=np.float64)
    if x.size == 0:
        raise ConfigError("t_interval needs at least one value")
    mean = float(x.mean())
    if x.size < 2:
        return mean, math.nan, math.nan
    half = float(stats.t.ppf(0.5 + confidence / 2, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size))
    return mean, mean - half, mean + half


# --- validation instances and the reference ----------------------------------------------------


Query = tuple[np.ndarray, Cell, Cell]


def validation_queries(protocol: Protocol) -> list[Query]:
    """The WR instances: the first ``protocol.instances`` maps (with their queries) of the
    validation seed stream of the datasets (split ``val``, shard 0), which no dataset trains on.
    The same for every expert (the expert does not enter the map draw)."""
    config = GenerateConfig(samples=1, seed=protocol.data_seed, sizes=protocol.sizes)
    out: list[Query] = []
    j = 0
    while len(out) < protocol.instances:
        try:
            inst, _ = draw_instance(config, "val", 0, j)
        except QueryError:
            j += 1
            continue
        out.append((inst.grid, inst.start, inst.goal))
        j += 1
    return out


def rollouts(planner: Any, queries: Sequence[Query]) -> list[Outcome]:
    """One closed-loop episode of ``planner`` per query (seed 0)."""
    out = []
    for grid, start, goal in queries:
        result = planner.plan(grid, start, goal, rng=np.random.default_rng(0))
        out.append(Outcome(result.status == Status.SOLVED, float(result.length)))
    return out


def _outcomes_json(outcomes: Sequence[Outcome]) -> list[list[Any]]:
    return [[o.solved, o.length] for o in outcomes]


def _outcomes_of(rows: Iterable[Sequence[Any]]) -> list[Outcome]:
    return [Outcome(bool(s), float(n)) for s, n in rows]


def reference_outcomes(out: Path, protocol: Protocol) -> list[Outcome]:
    """The reference's outcomes on the validation instances (computed once, kept in
    ``validation.json``)."""
    path = out / "validation.json"
    if path.is_file():
        data = read_json(path)
        if data.get("protocol") == protocol.to_dict() and data.get("reference") == REFERENCE:
            return _outcomes_of(data["outcomes"])
    outcomes = rollouts(make_planner(REFERENCE), validation_queries(protocol))
    write_json(
        path,
        {
            "protocol": protocol.to_dict(),
            "reference": REFERENCE,
            "outcomes": _outcomes_json(outcomes),
        },
    )
    return outcomes


# --- one run: train, keep every epoch, evaluate ------------------------------------------------

EPOCHS_FOLDER = "epochs"
OUTCOMES_FILE = "outcomes.json"
FOV_FILE = "fov.json"


def run_dir(out: Path, setting: Setting, seed: int) -> Path:
    """The trainer's run folder of ``setting`` with ``seed``."""
    return out / "runs" / setting.run_name / f"seed-{seed}"


def epoch_file(run: Path, epoch: int) -> Path:
    """Weights after epoch ``epoch`` (from 0)."""
    return run / EPOCHS_FOLDER / f"epoch-{epoch:03d}.safetensors"


def samples_for_demonstrations(data: Path, demonstrations: int) -> int:
    """Training samples of the first ``demonstrations`` demonstrations of a dataset (its train
    maps in storage order; the trainer's ``max_train_samples`` takes samples in that order).

    Raises:
        DatasetError: the dataset holds fewer demonstrations.
    """
    from imipath.data import open_dataset

    maps = open_dataset(data, "train", verify=False).maps
    if len(maps) < demonstrations:
        raise DatasetError(
            f"{data} holds {len(maps)} demonstrations, fewer than the {demonstrations} needed; "
            "raise DATASET_MARGIN and use a new output folder"
        )
    return int(maps[:demonstrations, -1].sum())


def train_config(
    setting: Setting, seed: int, protocol: Protocol, max_samples: int, threads: int
) -> Any:
    """The :class:`~imipath.training.config.TrainConfig` of one run."""
    from imipath.training.config import TrainConfig

    return TrainConfig(
        arch=setting.arch,
        model_config=protocol.model_config,
        epochs=protocol.epochs,
        patience=0,
        target="onehot",
        augment=False,
        batch_size=protocol.batch_size,
        val_rollouts=0,
        max_train_samples=max_samples,
        seed=seed,
        num_threads=threads,
    )


def state_info(run: Path) -> dict[str, Any] | None:
    """The JSON part of the run's training state (stage, epochs done, history), if any.

    Raises:
        CheckpointError: a state file that is truncated, corrupt, or lacks its stage and epoch.
    """
    from imipath.training.state import STATE_FILE, STATE_KEY

    path = run / STATE_FILE
    if not path.is_file():
        return None
    from safetensors import safe_open

    try:
        with safe_open(str(path), framework="pt") as fh:
            info = json.loads(fh.metadata()[STATE_KEY])
    except Exception as exc:  # safetensors' own error type on bad bytes, a missing key, bad JSON
        problem = short_repr(f"{type(exc).__name__}: {exc}")
        raise CheckpointError(
            f"{path}: corrupt training state ({problem}); delete {run} to train that run again"
        ) from None
    if not (isinstance(info, dict) and all(type(info.get(k)) is int for k in ("stage", "epoch"))):
        raise CheckpointError(
            f"{path}: the training state has no stage and epoch; delete {run} to train it again"
        )
    return info


def _save_epoch(
    run: Path, config: Any, encoding: Mapping[str, Any], epoch: int, metrics: Any
) -> None:
    """Copy the current weights of ``state.safetensors`` to ``epochs/epoch-EEE.safetensors``."""
    from safetensors import safe_open

    from imipath.model.checkpoint import CheckpointMeta, save_model
    from imipath.model.variants import build_model
    from imipath.training.state import STATE_FILE

    with safe_open(str(run / STATE_FILE), framework="pt") as fh:
        names = fh.keys()
        weights = {k[6:]: fh.get_tensor(k) for k in names if k.startswith("model.")}
    model = build_model(config.arch, config.network_config())
    model.load_state_dict(weights, strict=True)
    meta = CheckpointMeta(
        encoding=dict(encoding),
        training=config.to_dict(),
        metrics={"epoch": epoch, **(metrics or {})},
    )
    save_model(epoch_file(run, epoch), model, meta)


def _train_run(
    data: Path, run: Path, config: Any, epochs: int, progress: bool, evaluate: Callable[[], None]
) -> None:
    """Train (or resume) a run until every epoch's weights are in ``epochs/``, calling
    ``evaluate`` after each epoch (so a study's partial curves grow while a run trains)."""
    from imipath.data import open_dataset
    from imipath.training.trainer import train

    if all(epoch_file(run, e).is_file() for e in range(epochs)):
        return
    encoding = open_dataset(data, "train", verify=False).manifest["encoding"]
    info = state_info(run)
    if info is not None and int(info["stage"]) == 0 and int(info["epoch"]) >= 1:
        last = int(info["epoch"]) - 1  # killed after the state was saved, before the copy
        if not epoch_file(run, last).is_file():
            _save_epoch(run, config, encoding, last, None)

    def keep(m: Any) -> None:
        _save_epoch(run, config, encoding, m.epoch, m.to_dict())
        evaluate()

    train(data, run, config, resume=True, progress=progress, on_epoch=keep)


def epoch_planner(name: str, checkpoint: Path, threads: int) -> Any:
    """``name`` (:data:`POLICY` or :data:`IMIPATH`) with the prior of ``checkpoint``."""
    from imipath.model.prior import NetworkPrior

    prior = NetworkPrior.load(checkpoint, num_threads=threads)
    return make_planner(name, model=prior)


def _read_outcomes(run: Path) -> dict[str, Any]:
    """``outcomes.json``: planner -> epoch -> outcomes, and ``seconds`` per evaluation."""
    path = run / OUTCOMES_FILE
    return read_json(path) if path.is_file() else {}


def evaluate_run(
    run: Path,
    planners: Sequence[str],
    epochs: int,
    queries: Sequence[Query],
    threads: int,
) -> dict[str, Any]:
    """Rollouts of each planner with each stored epoch checkpoint not yet in ``outcomes.json``
    (rewritten after each)."""
    data = _read_outcomes(run)
    for name in planners:
        per_epoch = data.setdefault(name, {})
        for epoch in range(epochs):
            if str(epoch) in per_epoch or not epoch_file(run, epoch).is_file():
                continue
            t0 = time.perf_counter()
            outcomes = rollouts(epoch_planner(name, epoch_file(run, epoch), threads), queries)
            per_epoch[str(epoch)] = _outcomes_json(outcomes)
            data.setdefault("seconds", {})[f"{name}/{epoch}"] = time.perf_counter() - t0
            write_json(run / OUTCOMES_FILE, data)
    return data


@dataclass(frozen=True, kw_only=True)
class RunTask:
    """One unit of work: a run of a setting's model with one seed (picklable).

    Attributes:
        out: the study folder.
        expert, arch, demonstrations: the run's model.
        seed: training seed.
        planners: the curves to evaluate on its checkpoints.
        protocol: the shared protocol, as a dict.
        fov: also run the final model on the FoV suite (expert study).
        threads: torch threads.
        progress: show the trainer's progress bars (in-process runs only).
    """

    out: str
    expert: str
    arch: str
    demonstrations: int
    seed: int
    planners: tuple[str, ...]
    protocol: dict[str, Any]
    fov: bool = False
    threads: int = 1
    progress: bool = False

    def setting(self) -> Setting:
        return Setting(
            label="", arch=self.arch, expert=self.expert, demonstrations=self.demonstrations
        )


def run_task(task: RunTask) -> str:
    """Train, keep every epoch's weights, evaluate; returns the run folder (a worker function)."""
    protocol = Protocol(**task.protocol)
    out = Path(task.out)
    setting = task.setting()
    run = run_dir(out, setting, task.seed)
    data = data_dir(out, setting.expert, setting.demonstrations)
    config = train_config(
        setting,
        task.seed,
        protocol,
        samples_for_demonstrations(data, setting.demonstrations),
        task.threads,
    )
    queries = validation_queries(protocol)

    def evaluate() -> None:
        evaluate_run(run, task.planners, protocol.epochs, queries, task.threads)

    _train_run(data, run, config, protocol.epochs, task.progress, evaluate)
    evaluate()
    if task.fov:
        fov_records(run, protocol, task.threads)
    return str(run)


# --- the expert table on the FoV suite ----------------------------------------------------------

FOV_SUITE = "fov"
"""Suite of the expert table (our generated FoV-scale suite: the training maps are generated)."""


def fov_records(run: Path, protocol: Protocol, threads: int) -> list[Any]:
    """``stapnet`` with the run's model (``model.safetensors``, the best validation loss) on the
    first ``fov_instances`` of the FoV suite; kept in ``fov.json``."""
    from imipath.evaluation.builders import load_suite
    from imipath.evaluation.metrics import InstanceRecord
    from imipath.planners.base import warm_up

    path = run / FOV_FILE
    if path.is_file():
        rows = read_json(path)["records"]
        if len(rows) == protocol.fov_instances:
            return [InstanceRecord.from_row(r) for r in rows]
    suite = load_suite(FOV_SUITE).head(protocol.fov_instances)
    planner = epoch_planner(POLICY, run / "model.safetensors", threads)
    warm_up(planner)
    records = []
    for inst in suite.instances:
        result = planner.plan(inst.grid, inst.start, inst.goal, rng=inst.rng())
        records.append(InstanceRecord.from_result(suite.name, inst.index, POLICY, result))
    write_json(path, {"suite": suite.name, "records": [r.to_row() for r in records]})
    return records


# --- the study -------------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class StudyResult:
    """What :func:`run_study` wrote.

    Attributes:
        study: the study name.
        folder: ``out / study``.
        points: every curve point (rows of ``curves.csv``).
        summary: per setting and epoch (rows of ``summary.csv``).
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
    try:
        return Protocol(**read_json(path))
    except TypeError as exc:
        raise ConfigError(f"{path}: not an ablation protocol ({exc})") from None


def _check_protocol(out: Path, protocol: Protocol) -> None:
    path = out / "protocol.json"
    if path.is_file():
        old = read_json(path)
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
    """Every evaluated (setting, seed, epoch) of ``study`` found in ``out``: WR and counts."""
    points = []
    for s in study_settings(study, protocol):
        for seed in range(protocol.seeds):
            per_epoch = _read_outcomes(run_dir(out, s, seed)).get(s.planner, {})
            for key in sorted(per_epoch, key=int):
                outcomes = _outcomes_of(per_epoch[key])
                wins = sum(is_win(p, r) for p, r in zip(outcomes, reference, strict=True))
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
                        "wr": wins / len(outcomes),
                        "wins": wins,
                        "solved": sum(o.solved for o in outcomes),
                        "instances": len(outcomes),
                    }
                )
    return points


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
                records.extend(InstanceRecord.from_row(r) for r in read_json(path)["records"])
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
    """Write ``STUDY/curves.csv``, ``summary.csv`` (and ``table.csv``) from what ``out`` holds."""
    reference = reference_outcomes(out, protocol)
    points = curve_points(out, study, protocol, reference)
    summary = summarize_points(points)
    folder = out / study
    folder.mkdir(parents=True, exist_ok=True)
    write_csv(folder / "curves.csv", points)
    write_csv(folder / "summary.csv", summary)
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
        ConfigError: an unknown study, a folder of another protocol, bad counts.
        DatasetError: a dataset with too few demonstrations.
    """
    t0 = time.perf_counter()
    root = Path(out)
    study_settings(study, protocol)  # an unknown study fails before anything is written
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
    "StudyResult",
    "collect",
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
