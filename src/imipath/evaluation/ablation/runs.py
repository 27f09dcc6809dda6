"""One run: train, keep every epoch's weights, evaluate each epoch; and the expert table's rows
on the FoV suite."""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from imipath.errors import CheckpointError, DatasetError
from imipath.evaluation.ablation.protocol import (
    POLICY,
    Protocol,
    Setting,
    data_dir,
    read_study_json,
)
from imipath.evaluation.ablation.validation import (
    Query,
    _outcomes_json,
    rollouts,
    validation_queries,
)
from imipath.files import write_json
from imipath.options import short_repr
from imipath.planners.engine.registry import make_planner

EPOCHS_FOLDER = "epochs"
OUTCOMES_FILE = "outcomes.json"
FOV_FILE = "fov.json"


def run_dir(out: Path, setting: Setting, seed: int) -> Path:
    """The trainer's run folder of ``setting`` with ``seed``."""
    return out / "runs" / setting.run_name / f"seed-{seed}"


def epoch_file(run: Path, epoch: int) -> Path:
    """Weights after epoch ``epoch`` (from 0)."""
    return run / EPOCHS_FOLDER / f"epoch-{epoch:03d}.safetensors"


def samples_for_demonstrations(data: Path, demonstrations: int, unit: str) -> int:
    """Training samples of the first ``demonstrations`` demonstrations of a dataset, counted in
    ``unit`` (a sample is one; a trajectory is the samples of one train map, in storage order:
    the trainer's ``max_train_samples`` takes samples in that order).

    Raises:
        DatasetError: the dataset holds fewer demonstrations.
    """
    from imipath.data import open_dataset

    split = open_dataset(data, "train", verify=False)
    held = len(split) if unit == "sample" else len(split.maps)
    if held < demonstrations:
        raise DatasetError(
            f"{data} holds {held} demonstrations ({unit}s), fewer than the {demonstrations} "
            "needed; delete it (or raise DATASET_MARGIN) and run again"
        )
    if unit == "sample":
        return demonstrations
    return int(split.maps[:demonstrations, -1].sum())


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

    from imipath.model.stapnet.checkpoint import CheckpointMeta, save_model
    from imipath.model.stapnet.variants import build_model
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
    from imipath.planners.stapnet import learner_episode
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

    train(
        data,
        run,
        config,
        resume=True,
        progress=progress,
        on_epoch=keep,
        episode=learner_episode,
    )


def epoch_planner(name: str, checkpoint: Path, threads: int) -> Any:
    """``name`` (:data:`POLICY` or :data:`IMIPATH`) with the prior of ``checkpoint``."""
    from imipath.model.stapnet.prior import NetworkPrior

    prior = NetworkPrior.load(checkpoint, num_threads=threads)
    return make_planner(name, model=prior)


def _read_outcomes(run: Path) -> dict[str, Any]:
    """``outcomes.json``: planner -> epoch -> outcomes, and ``seconds`` per evaluation."""
    path = run / OUTCOMES_FILE
    return read_study_json(path) if path.is_file() else {}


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
        samples_for_demonstrations(data, setting.demonstrations, protocol.unit),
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
    from imipath.planners.engine.base import warm_up

    path = run / FOV_FILE
    if path.is_file():
        rows = read_study_json(path)["records"]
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
