"""The studies' protocol and settings: what every study of a folder shares, which runs a study
trains, and the dataset behind each."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from imipath import files
from imipath.data.generate import GenerateConfig
from imipath.errors import ConfigError


def read_study_json(path: Path) -> dict[str, Any]:
    """One of the study's own JSON files (protocol, validation, cells).

    Raises:
        ConfigError: a missing or corrupt file, or one that does not hold a JSON object.
    """
    return files.read_json(path, error=ConfigError)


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

UNITS: dict[str, str] = {"sample": "demos", "trajectory": "trajectories"}
"""What one demonstration counts -> its word in the labels. ``sample`` (the paper's dataset D,
indexed by sample, and spec §6): one observation and its expert move. ``trajectory`` (a labelled
variant, about 20-40x the data on maps of side 11..40): one whole expert trajectory."""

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

SAMPLES_PER_TRAJECTORY: dict[str, float] = {"astar": 19.1, "pfaco": 20.0, "as": 41.9}
"""Mean samples per expert trajectory on square maps of side 11..40 (measured on 2e4-sample
datasets); a dataset counted in trajectories is generated with :data:`DATASET_MARGIN` times this
per trajectory."""

DATASET_MARGIN = 1.1
"""Headroom of a trajectory-counted dataset over the expected samples of the trajectories."""

QUICK_FACTOR = 50
"""``--quick`` divides every demonstration count by this."""

TIE_TOL = 1e-9
"""Path lengths closer than this (cells) are a tie (a win)."""

CONFIDENCE = 0.95
"""Level of the t interval of the mean WR over seeds."""

ALPHA = 0.05
"""Level of the paired sign tests behind the verdicts (:func:`~.win_ratio.paired`)."""

TWIN = f"{IMIPATH}@model=uniform"
"""The ImiPath curve's prior-free twin: the same planner with a uniform prior (no training;
its outcomes are kept in ``validation.json`` with the reference's)."""


@dataclass(frozen=True, kw_only=True)
class Protocol:
    """What every study in one output folder shares.

    Attributes:
        instances: validation instances of the WR (the paper: 100).
        epochs: training epochs per run (WR after each).
        seeds: training seeds per setting (>= 3 for a confidence band).
        demo_scale: divisor of every demonstration count (1: the paper's; ``--quick``: 50).
        sizes: ``(low, high)`` sides of the square training and validation maps.
        data_seed: dataset seed of :mod:`imipath.data.generate` (also the validation maps').
        val_samples: samples of each dataset's val split (validation loss).
        batch_size: training batch size.
        fov_instances: instances of the FoV suite in the expert table.
        model_config: named network configuration of every run.
        unit: what one demonstration counts, a key of :data:`UNITS` (the paper: ``sample``).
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
    unit: str = "sample"

    def __post_init__(self) -> None:
        if self.unit not in UNITS:
            raise ConfigError(f"unit must be one of {', '.join(UNITS)}, got {self.unit!r}")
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
    """The ``--quick`` protocol: datasets / :data:`QUICK_FACTOR` on maps of side 11..20, 20
    instances, 2 epochs, 2 seeds."""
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
        word = UNITS[protocol.unit]
        return tuple(
            Setting(
                label=f"{_demo_label(n)} {word}{scale}", demonstrations=protocol.demonstrations(n)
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
    """The generation config of the dataset of a setting: ``demonstrations`` training samples
    (counted in trajectories: enough samples for that many, with :data:`DATASET_MARGIN`) and
    ``val_samples`` for validation.

    The datasets of one expert are nested: a shard's maps are seeded by ``(seed, split, shard,
    j)`` alone and the shards have a fixed size, so the first demonstrations of a smaller
    dataset are the first demonstrations of a larger one (its last shard is the other's
    corresponding shard cut short), and the validation split is the same.
    """
    train = demonstrations
    if protocol.unit == "trajectory":
        train = math.ceil(demonstrations * SAMPLES_PER_TRAJECTORY[expert] * DATASET_MARGIN)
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
