"""The training loop: AdamW on cross-entropy to the target distribution, early stopping on
validation, checkpoints, resume, and the DAgger rounds.

A run is a sequence of *stages*: stage 0 trains from scratch on the demonstrations for up to
``epochs`` epochs; stage ``r`` (``1 <= r <= dagger_rounds``) first collects DAgger round ``r``
with the model of stage ``r - 1`` (:mod:`imipath.training.dagger`), then retrains that model (warm
start, fresh AdamW at ``dagger_lr_ratio * lr``) on the demonstrations plus rounds ``1..r`` for up
to ``dagger_epochs`` epochs. Each stage keeps its best epoch (by ``stop_metric`` on the
validation maps) and stops after ``patience`` epochs without improvement.

Run folder (``out``)::

    config.json          the resolved TrainConfig, data folder, encoding, network config
    state.safetensors    resumable state, rewritten after every epoch (see training.state)
    stage-S.safetensors  the model of stage S (its best epoch), imipath.model.save_model format
    model.safetensors    the run's model: the stage with the best closed-loop success on the
                         validation maps (``val_rollouts`` > 0; ties: shorter paths, then the
                         later stage), else the last stage; config and metrics in its metadata
    metrics.json         per-epoch history, per-stage results, DAgger statistics, wall times
    dagger/              the DAgger rounds, a dataset folder (open_dataset(dagger, "train"))

The closed-loop parts (DAgger rollouts, closed-loop validation) run the learner's planner, which
the caller passes as ``episode`` (:data:`~imipath.training.episodes.LearnerEpisode`; the command
line passes :func:`imipath.planners.stapnet.learner_episode`).

Rerunning :func:`train` on the same folder resumes from ``state.safetensors``; the result is the
same as an uninterrupted run's (same weights, bit for bit, under the same thread count).
"""

from __future__ import annotations

import logging
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

import imipath
from imipath.data.shards import MANIFEST
from imipath.errors import ConfigError, DatasetError
from imipath.extras import needs
from imipath.files import (
    check_out_path,
    folder_lock,
    is_folder_of,
    read_json,
    remove_inside,
    write_json,
)
from imipath.grid.generators import FAMILIES
from imipath.grid.moves import NUM_MOVES
from imipath.model.stapnet.checkpoint import CheckpointMeta, save_model
from imipath.model.stapnet.prior import NetworkPrior
from imipath.model.stapnet.variants import build_model
from imipath.training.config import TrainConfig, resolve_target
from imipath.training.dagger import (
    DAGGER_FOLDER,
    collect_round,
    existing_rounds,
    store_round,
    verify_rounds,
)
from imipath.training.episodes import LearnerEpisode, require_episode
from imipath.training.samples import SampleArrays, TrainingData, concat, load_training_data
from imipath.training.state import STATE_FILE, load_state, save_state
from imipath.training.validate import (
    closed_loop,
    evaluate_samples,
    soft_cross_entropy,
    validation_instances,
)

with needs("train"):
    import torch

logger = logging.getLogger(__name__)

MODEL_FILE = "model.safetensors"
STAGE_FILE = "stage-{stage}.safetensors"
CONFIG_FILE = "config.json"
METRICS_FILE = "metrics.json"


@dataclass(frozen=True, kw_only=True)
class EpochMetrics:
    """One epoch's numbers.

    Attributes:
        stage: 0 (demonstrations) or the DAgger round.
        epoch: epoch index within the stage, from 0.
        train_loss: mean training loss (augmented samples).
        val_loss: validation loss (no augmentation).
        val_accuracy: share of validation samples whose argmax is an optimal move.
        val_top1: share whose argmax is the expert's move.
        lr: learning rate at the end of the epoch.
        samples: training samples seen in the epoch.
        seconds: wall time of the epoch (training and validation).
    """

    stage: int
    epoch: int
    train_loss: float
    val_loss: float
    val_accuracy: float
    val_top1: float
    lr: float
    samples: int
    seconds: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return dict(self.__dict__)


@dataclass(frozen=True, kw_only=True)
class TrainResult:
    """What a finished run produced.

    Attributes:
        run_dir: the run folder.
        model_path: ``run_dir / model.safetensors``.
        metrics: the final metrics (also in the checkpoint).
        history: every epoch's :class:`EpochMetrics` as dicts.
        wall_s: wall time of this call (a resumed run counts only the resumed part).
    """

    run_dir: Path
    model_path: Path
    metrics: dict[str, Any]
    history: list[dict[str, Any]] = field(default_factory=list)
    wall_s: float = 0.0


def _better(metric: str, value: float, best: float | None) -> bool:
    if best is None:
        return True
    return value < best if metric == "val_loss" else value > best


def _lr_at(config: TrainConfig, base: float, step: int, total: int, spent: float = 0.0) -> float:
    """The learning rate at ``step`` of ``total``; with a ``time_budget_s``, the cosine follows
    whichever of the step count and the spent training seconds is further along."""
    if config.lr_schedule == "constant" or total <= 1:
        return base
    low = base * config.lr_min_ratio
    done = min(step, total) / total
    if config.time_budget_s > 0:
        done = max(done, min(spent / config.time_budget_s, 1.0))
    return low + (base - low) * 0.5 * (1.0 + math.cos(math.pi * done))


def _resolved(config: TrainConfig, data: Path, training: TrainingData) -> dict[str, Any]:
    return {
        "train_config": config.to_dict(),
        "data": str(data),
        "data_fingerprint": training.manifest.get("fingerprint"),
        "encoding": training.encoding,
        "network": config.network_config().to_dict(),
        "package_version": imipath.__version__,
    }


def _run_files(run: Path) -> set[str]:
    """The names a training run writes into its folder."""
    stages = {p.name for p in run.glob(STAGE_FILE.format(stage="*"))}
    return {CONFIG_FILE, STATE_FILE, MODEL_FILE, METRICS_FILE, DAGGER_FOLDER, *stages}


def _check_run_dir(run: Path, resolved: dict[str, Any], resume: bool) -> None:
    path = run / CONFIG_FILE
    if not is_folder_of(run, ("train_config", "data"), _run_files(run)):
        raise ConfigError(
            f"{path} is not a training run's config; train writes only into training runs "
            "(--restart too): pick another --out"
        )
    if path.is_file() and resume:
        try:
            old = read_json(path, error=ConfigError)
        except ConfigError as exc:
            raise ConfigError(f"{exc}; pass --restart to discard the run") from None
        if (
            old.get("train_config") != resolved["train_config"]
            or old.get("data") != resolved["data"]
        ):
            raise ConfigError(
                f"{run} holds a run with another config or dataset; use a new --out folder "
                "or --restart to discard it"
            )
    if not resume:
        remove_inside(run, (STATE_FILE, MODEL_FILE, METRICS_FILE))
        dagger = run / DAGGER_FOLDER
        try:
            rounds = [str(rec.get("file")) for rec in existing_rounds(dagger)]
        except (
            DatasetError,
            AttributeError,
            TypeError,
        ):  # a corrupt manifest: only the manifest goes
            rounds = []
        remove_inside(run, [f"{DAGGER_FOLDER}/{name}" for name in (*rounds, MANIFEST)])
    write_json(path, resolved)


def _check_network(config: TrainConfig, encoding: dict[str, Any]) -> None:
    """The network must read the dataset's windows and give one logit per move.

    Raises:
        ConfigError: another ``fov`` or ``num_actions`` than the dataset's (``--model-overrides``).
    """
    network = config.network_config()
    fov = encoding.get("fov")
    if network.fov != fov:
        raise ConfigError(
            f"the network reads {network.fov}x{network.fov} windows but the dataset holds "
            f"{fov}x{fov} ones: drop fov from the model overrides"
        )
    if network.num_actions != NUM_MOVES:
        raise ConfigError(
            f"num_actions {network.num_actions}: a dataset of moves trains {NUM_MOVES} logits "
            "(the 9-action models of dynamic scenes have their own training); drop num_actions "
            "from the model overrides"
        )


class _Run:
    """The mutable state of one run (kept out of the public API)."""

    def __init__(
        self,
        config: TrainConfig,
        run: Path,
        data: TrainingData,
        episode: LearnerEpisode | None = None,
    ) -> None:
        self.config = config
        self.run = run
        self.data = data
        self.episode = episode
        self.target = resolve_target(
            config, str(data.manifest.get("config", {}).get("expert", "astar"))
        )
        if config.dagger_rounds and data.manifest.get("config", {}).get("source") == "datasets":
            raise ConfigError(
                "DAgger rollouts draw procedural maps; use dagger_rounds 0 with a dataset "
                "made from the public datasets (--source datasets)"
            )
        self.stage = 0
        self.epoch = 0
        self.best_value: float | None = None
        self.best_epoch = -1
        self.best_metrics: dict[str, Any] = {}
        self.bad_epochs = 0
        self.history: list[dict[str, Any]] = []
        self.stages: list[dict[str, Any]] = []
        self.dagger: list[dict[str, Any]] = []
        self.train_seconds = 0.0  # optimisation time of the current stage (time_budget_s)
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(config.seed)
            self.model = build_model(config.arch, config.network_config())
        self.best: dict[str, torch.Tensor] = self._copy_weights()
        self.optimizer = self._new_optimizer()

    def _copy_weights(self) -> dict[str, torch.Tensor]:
        return {k: v.detach().clone() for k, v in self.model.state_dict().items()}

    def _new_optimizer(self) -> torch.optim.Optimizer:
        return torch.optim.AdamW(
            self.model.parameters(),
            lr=self.stage_lr(),
            weight_decay=self.config.weight_decay,
        )

    def stage_lr(self) -> float:
        return self.config.lr * (1.0 if self.stage == 0 else self.config.dagger_lr_ratio)

    def stage_epochs(self) -> int:
        return self.config.epochs if self.stage == 0 else self.config.dagger_epochs

    def info(self) -> dict[str, Any]:
        return {
            "stage": self.stage,
            "epoch": self.epoch,
            "best_value": self.best_value,
            "best_epoch": self.best_epoch,
            "best_metrics": self.best_metrics,
            "bad_epochs": self.bad_epochs,
            "history": self.history,
            "stages": self.stages,
            "dagger": self.dagger,
            "train_seconds": self.train_seconds,
            "train_config": self.config.to_dict(),
        }

    def save(self) -> None:
        save_state(
            self.run / STATE_FILE,
            model=self.model,
            best=self.best,
            optimizer=self.optimizer,
            info=self.info(),
        )

    def restore(self) -> None:
        best, info = load_state(self.run / STATE_FILE, model=self.model, optimizer=self.optimizer)
        if info.get("train_config") != self.config.to_dict():
            raise ConfigError(f"{self.run / STATE_FILE} was written under another config")
        self.best = best
        self.stage = int(info["stage"])
        self.epoch = int(info["epoch"])
        self.best_value = info["best_value"]
        self.best_epoch = int(info["best_epoch"])
        self.best_metrics = dict(info["best_metrics"])
        self.bad_epochs = int(info["bad_epochs"])
        self.history = list(info["history"])
        self.stages = list(info["stages"])
        self.dagger = list(info["dagger"])
        self.train_seconds = float(info.get("train_seconds", 0.0))

    def budget_spent(self) -> bool:
        """True when the stage's ``time_budget_s`` (if any) is used up."""
        budget = self.config.time_budget_s
        return budget > 0 and self.train_seconds >= budget


def _epoch_order(r: _Run, n: int, rng: np.random.Generator) -> np.ndarray:
    """The shuffled sample indices of one epoch (a demonstration subset in DAgger stages)."""
    demos = len(r.data.train)
    fraction = r.config.dagger_demo_fraction
    if r.stage == 0 or fraction >= 1.0:
        return rng.permutation(n)
    keep = rng.permutation(demos)[: max(1, int(round(fraction * demos)))]
    return rng.permutation(np.concatenate([keep, np.arange(demos, n)]))


def _train_epoch(r: _Run, train: SampleArrays, progress: bool) -> tuple[float, float, int]:
    """One pass over ``train`` (cut short when the time budget runs out); returns
    ``(mean loss, last lr, samples seen)``."""
    config = r.config
    seq = np.random.SeedSequence([config.seed, r.stage, r.epoch])
    shuffle_seq, augment_seq, torch_seq = seq.spawn(3)
    order = _epoch_order(r, len(train), np.random.default_rng(shuffle_seq))
    aug_rng = np.random.default_rng(augment_seq) if config.augment else None
    steps = math.ceil(len(order) / config.batch_size)
    total = steps * r.stage_epochs()
    base = r.stage_lr()
    r.model.train()
    loss_sum = 0.0
    seen = 0
    lr = base
    t_start = time.perf_counter()
    spent_before = r.train_seconds
    bar = _progress_bar(
        progress, total=steps, desc=f"stage {r.stage} epoch {r.epoch + 1}", unit="step"
    )
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(int(torch_seq.generate_state(1, np.uint64)[0] >> np.uint64(1)))
        for i in range(steps):
            spent = spent_before + time.perf_counter() - t_start
            if config.time_budget_s > 0 and spent >= config.time_budget_s:
                break
            index = np.sort(order[i * config.batch_size : (i + 1) * config.batch_size])
            obs, pi, _, _ = train.decode(index, target=r.target, rng=aug_rng)
            lr = _lr_at(config, base, r.epoch * steps + i, total, spent)
            for group in r.optimizer.param_groups:
                group["lr"] = lr
            logits = r.model(torch.from_numpy(obs))
            loss = soft_cross_entropy(logits, torch.from_numpy(pi))
            r.optimizer.zero_grad(set_to_none=True)
            loss.backward()
            r.optimizer.step()
            loss_sum += float(loss.detach()) * len(index)
            seen += len(index)
            if bar is not None:
                bar.update(1)
                if i % 50 == 0:
                    bar.set_postfix(loss=f"{float(loss):.4f}")
    if bar is not None:
        bar.close()
    r.train_seconds = spent_before + time.perf_counter() - t_start
    return loss_sum / max(seen, 1), lr, seen


def _progress_bar(progress: bool, *, total: int, desc: str, unit: str) -> Any:
    """A transient tqdm bar on stderr when ``progress``, else None."""
    if not progress:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, leave=False)


def _stage_data(r: _Run) -> SampleArrays:
    """Demonstrations plus the DAgger rounds ``1..stage``."""
    if r.stage == 0:
        return r.data.train
    from imipath.data import open_dataset
    from imipath.training.samples import from_dataset

    extra = from_dataset(open_dataset(r.run / DAGGER_FOLDER, "train"))
    keep = (extra.map_ids >> 32) <= r.stage
    return concat([r.data.train, extra.take(np.flatnonzero(keep))])


def _prior(r: _Run) -> NetworkPrior:
    """The current network as the rollouts' prior (ONNX Runtime, one thread, when installed)."""
    from imipath.model.stapnet.inference import onnx_available

    backend = "onnx" if onnx_available() else "jit"
    return NetworkPrior.from_model(r.model, r.data.encoding, backend=backend, num_threads=1)


def _collect(r: _Run, progress: bool) -> None:
    """Make sure DAgger round ``r.stage`` is stored (collect it with the current model)."""
    folder = r.run / DAGGER_FOLDER
    if verify_rounds(folder, r.stage):
        return
    config = r.config
    families = list(r.data.manifest.get("config", {}).get("families", []))
    if not families:
        families = list(FAMILIES)
    t0 = time.perf_counter()
    bar = _progress_bar(
        progress, total=config.dagger_episodes, desc=f"dagger round {r.stage}", unit="episode"
    )
    arrays, stats = collect_round(
        _prior(r),
        seed=config.seed,
        round_index=r.stage,
        episodes=config.dagger_episodes,
        sizes=config.dagger_sizes,
        families=families,
        episode=require_episode(r.episode, "DAgger"),
        max_steps_factor=config.dagger_max_steps_factor,
        corner_cutting=bool(r.data.manifest.get("config", {}).get("corner_cutting", False)),
        progress=bar.update if bar is not None else None,
    )
    if bar is not None:
        bar.close()
    r.model.train()
    store_round(
        folder,
        arrays,
        stats,
        encoding=r.data.encoding,
        families=families,
        fingerprint=str(r.data.manifest.get("fingerprint", "")),
    )
    entry = {**stats.to_dict(), "seconds": time.perf_counter() - t0}
    r.dagger = [d for d in r.dagger if d["round"] != r.stage] + [entry]
    logger.info("DAgger round %d: %s", r.stage, entry)


def _select_stage(stages: list[dict[str, Any]]) -> int:
    """The stage whose model the run keeps.

    With closed-loop validation (``val_rollouts > 0``): the highest ``rollout_sr``, then the
    lowest ``rollout_ratio`` (shorter paths), then the later stage. Without it: the last stage.
    """
    if not all("rollout_sr" in s for s in stages):
        return int(stages[-1]["stage"])

    def key(s: dict[str, Any]) -> tuple[float, float, int]:
        ratio = s["rollout_ratio"]
        return (s["rollout_sr"], -(ratio if ratio == ratio else 1e9), s["stage"])

    return int(max(stages, key=key)["stage"])


def _finish_stage(r: _Run) -> None:
    """Best weights -> model, closed-loop validation, model.safetensors, next stage."""
    r.model.load_state_dict(r.best)
    instances = validation_instances(r.data.manifest, r.data.val_maps, r.config.val_rollouts)
    rollout = (
        closed_loop(
            _prior(r), instances, episode=require_episode(r.episode, "closed-loop validation")
        )
        if instances
        else {}
    )
    r.model.train()
    summary = {"stage": r.stage, "best_epoch": r.best_epoch, **r.best_metrics, **rollout}
    r.stages = [s for s in r.stages if s["stage"] != r.stage] + [summary]
    selected = _select_stage(r.stages)
    metrics = {**summary, "dagger": r.dagger, "stages": r.stages, "selected_stage": selected}
    meta = CheckpointMeta(
        encoding=r.data.encoding,
        training={
            **r.config.to_dict(),
            "resolved_target": r.target,
            "data_fingerprint": r.data.manifest.get("fingerprint"),
        },
        metrics=metrics,
    )
    stage_file = r.run / STAGE_FILE.format(stage=r.stage)
    save_model(stage_file, r.model, meta)
    if selected == r.stage:
        save_model(r.run / MODEL_FILE, r.model, meta)
    else:  # keep the earlier stage's model; record the later stages in its metrics
        from imipath.model.stapnet.checkpoint import load_model

        model, old = load_model(r.run / STAGE_FILE.format(stage=selected))
        old_metrics = {**dict(old.metrics), "stages": r.stages, "dagger": r.dagger}
        old_metrics["selected_stage"] = selected
        save_model(r.run / MODEL_FILE, model, replace(old, metrics=old_metrics))
    r.stage += 1
    r.epoch = 0
    r.best_value, r.best_epoch, r.best_metrics, r.bad_epochs = None, -1, {}, 0
    r.best = r._copy_weights()
    r.optimizer = r._new_optimizer()


def train(
    data: str | os.PathLike[str],
    out: str | os.PathLike[str],
    config: TrainConfig,
    *,
    resume: bool = True,
    progress: bool = False,
    on_epoch: Callable[[EpochMetrics], None] | None = None,
    episode: LearnerEpisode | None = None,
) -> TrainResult:
    """Train (or resume training) a decision prior.

    Args:
        data: dataset folder written by ``imipath generate``.
        out: run folder (created when missing).
        config: the training configuration.
        resume: continue from ``out/state.safetensors`` when present (False: start over,
            deleting the earlier state, model and DAgger rounds of ``out``).
        progress: show tqdm progress bars on stderr.
        on_epoch: called after every epoch (after the state is saved); an exception raised
            there stops the run, which can then be resumed.
        episode: runs the learner's planner in closed loop, for the DAgger rounds and the
            closed-loop validation (e.g. :func:`imipath.planners.stapnet.learner_episode`);
            needed when ``config.dagger_rounds > 0`` or when ``config.val_rollouts > 0`` on a
            generated dataset.

    Returns:
        The :class:`TrainResult`.

    Raises:
        DatasetError: a missing or corrupt dataset.
        ConfigError: ``out`` is empty, in use by another run, not a training run's folder or
            holds a run with another config; a network that does not fit the dataset; no
            ``episode`` for a run that needs one.
        CheckpointError: a corrupt state file.
    """
    data_dir, run = Path(data), check_out_path(out)
    with folder_lock(run):
        return _train(data_dir, run, config, resume, progress, on_epoch, episode)


def _train(
    data_dir: Path,
    run: Path,
    config: TrainConfig,
    resume: bool,
    progress: bool,
    on_epoch: Callable[[EpochMetrics], None] | None,
    episode: LearnerEpisode | None,
) -> TrainResult:
    t0 = time.perf_counter()
    training = load_training_data(
        data_dir,
        val_fraction=config.val_fraction,
        seed=config.seed,
        max_train_samples=config.max_train_samples,
    )
    if config.dagger_rounds > 0:
        require_episode(episode, "DAgger")
    elif validation_instances(training.manifest, training.val_maps, min(config.val_rollouts, 1)):
        require_episode(episode, "closed-loop validation")
    _check_network(config, training.encoding)
    _check_run_dir(run, _resolved(config, data_dir, training), resume)
    previous_threads = torch.get_num_threads()
    if config.num_threads:
        torch.set_num_threads(config.num_threads)
    try:
        r = _Run(config, run, training, episode)
        if resume and (run / STATE_FILE).is_file():
            r.restore()
            logger.info("resuming %s at stage %d epoch %d", run, r.stage, r.epoch)
        _run_stages(r, progress, on_epoch)
    finally:
        torch.set_num_threads(previous_threads)
    metrics = dict(r.stages[-1]) if r.stages else {}
    metrics["dagger"] = r.dagger
    wall = time.perf_counter() - t0
    write_json(
        run / METRICS_FILE,
        {
            "final": metrics,
            "stages": r.stages,
            "history": r.history,
            "dagger": r.dagger,
            "wall_s_last_call": wall,
        },
    )
    return TrainResult(
        run_dir=run, model_path=run / MODEL_FILE, metrics=metrics, history=r.history, wall_s=wall
    )


def _run_stages(r: _Run, progress: bool, on_epoch: Callable[[EpochMetrics], None] | None) -> None:
    config = r.config
    while r.stage <= config.dagger_rounds:
        if r.stage > 0:
            _collect(r, progress)
        train_data = _stage_data(r)
        stopped = False
        while r.epoch < r.stage_epochs() and not stopped:
            t0 = time.perf_counter()
            train_loss, lr, seen = _train_epoch(r, train_data, progress)
            val = evaluate_samples(r.model, r.data.val, target=r.target)
            r.model.train()
            metrics = EpochMetrics(
                stage=r.stage,
                epoch=r.epoch,
                train_loss=train_loss,
                val_loss=val.loss,
                val_accuracy=val.accuracy,
                val_top1=val.top1,
                lr=lr,
                samples=seen,
                seconds=time.perf_counter() - t0,
            )
            value = val.loss if config.stop_metric == "val_loss" else val.accuracy
            if _better(config.stop_metric, value, r.best_value):
                r.best_value, r.best_epoch, r.bad_epochs = value, r.epoch, 0
                r.best = r._copy_weights()
                r.best_metrics = {
                    "train_loss": train_loss,
                    "val_loss": val.loss,
                    "val_accuracy": val.accuracy,
                    "val_top1": val.top1,
                }
            else:
                r.bad_epochs += 1
            r.history.append(metrics.to_dict())
            r.epoch += 1
            stopped = config.patience > 0 and r.bad_epochs >= config.patience
            stopped = stopped or r.budget_spent()
            if stopped:
                r.epoch = r.stage_epochs()
            logger.info("stage %d epoch %d: %s", metrics.stage, metrics.epoch, metrics.to_dict())
            r.save()
            if on_epoch is not None:
                on_epoch(metrics)
        _finish_stage(r)
        r.train_seconds = 0.0
        r.save()


__all__ = ["CONFIG_FILE", "METRICS_FILE", "MODEL_FILE", "EpochMetrics", "TrainResult", "train"]
