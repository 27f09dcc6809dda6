"""The training configuration: one frozen dataclass, the single source of defaults and help text.

:class:`TrainConfig` is validated on construction (a :class:`~imipath.errors.ConfigError` names
the bad value and the allowed range). Its field docs below are what ``imipath train --help``
prints, and :meth:`TrainConfig.to_dict` is what every run folder and checkpoint records.
"""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from imipath.errors import ConfigError
from imipath.model.stapnet.config import known_fields
from imipath.observe.window import check_choice
from imipath.options import Bounds, check_value, option, validate

TARGET_KINDS: tuple[str, ...] = ("auto", "soft", "onehot")
"""Training targets: follow the expert (soft for A*_Global, else one-hot), uniform over the
optimal moves, or the expert's move."""

SOFT_EXPERTS: tuple[str, ...] = ("astar",)
"""Experts whose demonstrations take soft optimal-move targets without an opt-in (optimal ones:
their move is always in the optimal-move mask)."""

STOP_METRICS: tuple[str, ...] = ("val_loss", "val_accuracy")
"""What early stopping watches (lower loss is better, higher accuracy is better)."""


@dataclass(frozen=True, kw_only=True)
class DenseTrainConfig:
    """The optimisation shared by the dense-map trainers (FieldNet, OccNet).

    Attributes:
        epochs: passes over the training samples.
        batch_size: samples per step.
        lr: AdamW learning rate (cosine to 0 over the run).
        weight_decay: AdamW weight decay.
    """

    epochs: int = 4
    batch_size: int = 32
    lr: float = 2e-3
    weight_decay: float = 1e-4


@dataclass(frozen=True, kw_only=True)
class TrainConfig:
    """How to train a decision prior.

    Attributes:
        arch: network architecture, one of :data:`imipath.model.ARCH_NAMES` (``"stapnet"``).
        model_config: named network configuration (:func:`imipath.model.named_config`):
            ``"default"`` (CPU-sized, shipped) or ``"paper"``.
        model_overrides: fields of that configuration to override, e.g. ``{"dropout": 0.1}``.
        lr: AdamW learning rate (paper: 1e-3), in (0, 1].
        weight_decay: AdamW weight decay (paper: 1e-4), in [0, 1].
        batch_size: samples per optimisation step, in [1, 65536].
        epochs: maximum epochs over the training data, in [1, 10000].
        patience: epochs without improvement of ``stop_metric`` before stopping; 0 disables
            early stopping. The best epoch's weights are the run's model either way.
        stop_metric: ``"val_loss"`` (lower is better) or ``"val_accuracy"`` (higher is better).
        target: ``"auto"`` (follow the expert: ``"soft"`` on an A*_Global dataset, ``"onehot"``
            on any other), ``"soft"`` (uniform over the moves that keep an optimal path; beyond
            the paper) or ``"onehot"`` (the expert's move, the paper). See
            :func:`resolve_target`.
        soft_any_expert: opt-in for ``"soft"`` targets on a dataset whose expert is not one of
            :data:`SOFT_EXPERTS` (they relabel its samples with Dijkstra's optimal moves).
        augment: draw one of the 8 D4 symmetries per sample and step (exact for this encoder).
        val_fraction: when the dataset has no ``val`` split, this share of the training maps
            (chosen by map id, never by sample) is held out; in (0, 0.5].
        lr_schedule: ``"cosine"`` (per step, from ``lr`` down to ``lr_min_ratio * lr`` at the
            last planned step) or ``"constant"``.
        lr_min_ratio: the cosine schedule's final learning rate as a fraction of ``lr``, [0, 1].
        max_train_samples: use only the first N training samples (0: all), for reduced budgets.
        time_budget_s: seconds of optimisation (validation excluded) after which a stage stops,
            cutting the epoch in progress short; the cosine schedule then follows whichever of
            the planned steps and the budget is further along, so it ends at the budget. 0: no
            budget. The result depends on the machine's speed (a wall-clock recipe).
        val_rollouts: closed-loop ``stapnet`` episodes on the first validation maps after each
            stage (reported as ``rollout_sr``; 0: none), in [0, 100000].
        seed: seed of the initial weights, the shuffling and the augmentation, >= 0.
        num_threads: torch threads while training (0: leave torch's current setting).
        dagger_rounds: DAgger rounds after the initial training (0: none).
        dagger_episodes: learner rollouts on fresh training maps per round, >= 1.
        dagger_epochs: epochs of warm-started retraining on the aggregated data per round.
        dagger_sizes: ``(low, high)`` sides of the rollout maps, inclusive, >= 11.
        dagger_max_steps_factor: a rollout stops after ``factor * side`` moves (a looping learner
            would otherwise flood the data with one loop), in [1, 100].
        dagger_lr_ratio: learning rate of the retraining as a fraction of ``lr``, in (0, 1].
        dagger_demo_fraction: each DAgger epoch sees every DAgger sample and a fresh random
            subset of this share of the demonstrations (1: all), in (0, 1].
    """

    arch: str = "stapnet"
    model_config: str = "default"
    model_overrides: Mapping[str, Any] = field(default_factory=dict)
    lr: float = option(1e-3, gt=0, le=1)
    weight_decay: float = option(1e-4, ge=0, le=1)
    batch_size: int = option(256, ge=1, le=65536)
    epochs: int = option(20, ge=1, le=10000)
    patience: int = option(5, ge=0, le=10000)
    stop_metric: str = option("val_loss", choices=STOP_METRICS)
    target: str = option("auto", choices=TARGET_KINDS)
    soft_any_expert: bool = False
    augment: bool = True
    val_fraction: float = option(0.05, gt=0, le=0.5)
    lr_schedule: str = option("cosine", choices=("cosine", "constant"))
    lr_min_ratio: float = option(0.05, ge=0, le=1)
    max_train_samples: int = option(0, ge=0, le=2**40)
    time_budget_s: float = option(0.0, ge=0, le=1e7)
    val_rollouts: int = option(100, ge=0, le=100000)
    seed: int = option(0, ge=0, le=2**63 - 1)
    num_threads: int = option(0, ge=0, le=1024)
    dagger_rounds: int = option(0, ge=0, le=100)
    dagger_episodes: int = option(2000, ge=1, le=10**7)
    dagger_epochs: int = option(2, ge=1, le=10000)
    dagger_sizes: tuple[int, int] = (11, 40)
    dagger_max_steps_factor: float = option(4.0, ge=1, le=100)
    dagger_lr_ratio: float = option(0.3, gt=0, le=1)
    dagger_demo_fraction: float = option(1.0, gt=0, le=1)

    def __post_init__(self) -> None:
        from imipath.model.stapnet.config import ARCH_NAMES, MODEL_CONFIGS, named_config

        check_choice("arch", self.arch, ARCH_NAMES)
        if not isinstance(self.model_config, str):
            raise ConfigError(f"model_config must be a name, got {self.model_config!r}")
        MODEL_CONFIGS.entry(self.model_config)
        if not isinstance(self.model_overrides, Mapping):
            raise ConfigError(
                f"model_overrides must be a JSON object, got {self.model_overrides!r}"
            )
        object.__setattr__(self, "model_overrides", dict(self.model_overrides))
        named_config(self.model_config, **self.model_overrides)  # validates the overrides
        validate(self)
        for f in dataclasses.fields(self):  # numbers given as integers are stored as floats
            if f.type in ("float", float):
                object.__setattr__(self, f.name, float(getattr(self, f.name)))
        sizes = tuple(self.dagger_sizes)
        if len(sizes) != 2:
            raise ConfigError(f"dagger_sizes must be a pair [low, high], got {self.dagger_sizes!r}")
        for side in sizes:
            check_value("dagger_sizes", side, int, Bounds(ge=11, le=4096))
        low, high = (int(side) for side in sizes)
        if low > high:
            raise ConfigError(f"dagger_sizes must have low <= high, got {low}, {high}")
        object.__setattr__(self, "dagger_sizes", (low, high))

    def network_config(self) -> Any:
        """The :class:`~imipath.model.STAPNetConfig` this config trains."""
        from imipath.model.stapnet.config import named_config

        return named_config(self.model_config, **self.model_overrides)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict of every field (tuples as lists)."""
        out = dataclasses.asdict(self)
        out["model_overrides"] = dict(self.model_overrides)
        out["dagger_sizes"] = list(self.dagger_sizes)
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> TrainConfig:
        """The inverse of :meth:`to_dict`.

        Raises:
            ConfigError: an unknown field or a value out of range.
        """
        return cls(**known_fields(cls, data, "training option", tuples=("dagger_sizes",)))

    @classmethod
    def from_json(cls, path: str | os.PathLike[str]) -> TrainConfig:
        """Read a config file (a JSON object of fields; missing fields take their defaults).

        Raises:
            ConfigError: a missing or malformed file, or a bad field.
        """
        p = Path(path)
        try:
            data = json.loads(p.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise ConfigError(f"config file not found: {p}") from None
        except (OSError, ValueError, RecursionError) as exc:
            raise ConfigError(f"config file {p} is not valid JSON: {exc}") from None
        if not isinstance(data, dict):
            raise ConfigError(f"config file {p} must hold a JSON object of training options")
        return cls.from_dict(data)

    def replace(self, **changes: Any) -> TrainConfig:
        """A copy with ``changes`` applied (validated)."""
        return dataclasses.replace(self, **changes)


def resolve_target(config: TrainConfig, expert: str) -> str:
    """The target kind (``"soft"`` or ``"onehot"``) a run uses on a dataset of ``expert``.

    ``"auto"`` follows the expert: soft for the experts of :data:`SOFT_EXPERTS`, one-hot (the
    expert's own moves) for the others.

    Raises:
        ConfigError: ``"soft"`` on a dataset of another expert without ``soft_any_expert``.
    """
    if config.target == "auto":
        return "soft" if expert in SOFT_EXPERTS else "onehot"
    if config.target == "soft" and expert not in SOFT_EXPERTS and not config.soft_any_expert:
        raise ConfigError(
            f"target soft would relabel the {expert!r} demonstrations with Dijkstra's optimal "
            "moves; use target onehot or auto (the expert's own moves), or set soft_any_expert "
            "(--soft-any-expert) to opt in"
        )
    return config.target


__all__ = [
    "SOFT_EXPERTS",
    "STOP_METRICS",
    "TARGET_KINDS",
    "TrainConfig",
    "resolve_target",
]
