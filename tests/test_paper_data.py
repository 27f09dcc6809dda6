"""The paper's data: crops of the public datasets for training, the paper suites from their test
splits (golden checksums, no training map in a suite), and targets that follow the expert."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from imipath.data.generate import GenerateConfig, draw_instance, fingerprint, generate_dataset
from imipath.data.sources import (
    DATASET_GROUPS,
    PNG_SIDE,
    TRAINING_GROUPS,
    _pool,
    dataset_maps,
    draw_crop_instance,
    source_key,
    split_keys,
)
from imipath.errors import ConfigError
from imipath.evaluation.builders import load_suite
from imipath.grid.moves import octile
from imipath.training.config import TrainConfig, resolve_target

PAPER_SUITES: dict[str, tuple[int, str]] = {
    "paper_fov": (11, "eb530f2de9e5a261ad3913003f09895c8067250e1888a5c086999ca3cded9e51"),
    "paper_small": (15, "78d1180b5370121cbe74e9dce67bb5074835fcd2bf65178e8498d12bbe7c121c"),
    "paper_medium": (20, "fbbc55e64707763db58fb162dfed67d742ba7c49b0f5925b8b3dc98fca4f7d91"),
    "paper_medium_large": (
        25,
        "56f3e7134c14a403286b99ffd96257a14f65e58d67f53c7b778bce2f87b59909",
    ),
    "paper_large": (30, "58c03874f5989d2a2321fcd4f6f0fc66353caefddf7810d0d3a4f951caf18d4c"),
}
"""Side and golden checksum of each paper suite on the shared data (paper_fov and paper_small
version 1; from side 20, version 2: crops that are windows of training maps redrawn)."""


# --- map sources -------------------------------------------------------------------------------


def test_pool_blocks_a_cell_when_any_pixel_is_blocked() -> None:
    grid = np.zeros((201, 201), dtype=bool)
    grid[100, 7] = True  # one pixel
    pooled = _pool(grid, PNG_SIDE)
    assert pooled.shape == (PNG_SIDE, PNG_SIDE) and pooled.sum() == 1
    # cell r covers pixels [r * 201 // 64, (r + 1) * 201 // 64): pixel 100 is in cell 32
    starts = np.arange(PNG_SIDE) * 201 // PNG_SIDE
    row, col = np.searchsorted(starts, [100, 7], side="right") - 1
    assert starts[row] <= 100 < starts[row + 1] and pooled[row, col]


def test_datasets_config_checks_groups_and_refuses_test_maps(shared_data: Path) -> None:
    config = GenerateConfig(samples=10, source="datasets", data_dir=str(shared_data))
    assert config.families == TRAINING_GROUPS
    with pytest.raises(ConfigError, match="unknown dataset map groups"):
        GenerateConfig(samples=10, source="datasets", families=("forest",))
    with pytest.raises(ConfigError, match="held out of training"):
        GenerateConfig(samples=10, source="datasets", families=("mpd32/shifting_gaps",))
    with pytest.raises(ConfigError, match="test splits are the paper"):
        GenerateConfig(samples=10, source="datasets", test_fraction=0.1)
    with pytest.raises(ConfigError, match="source must be"):
        GenerateConfig(samples=10, source="maps")


def test_fingerprint_holds_the_data_not_its_path(shared_data: Path) -> None:
    procedural = GenerateConfig(samples=10)
    assert fingerprint(procedural) == fingerprint(GenerateConfig(samples=10, data_dir="/x"))
    here = GenerateConfig(samples=10, source="datasets", data_dir=str(shared_data))
    link = GenerateConfig(samples=10, source="datasets", data_dir=f"{shared_data}/.")
    assert fingerprint(here) == fingerprint(link) != fingerprint(procedural)


def test_training_crops_come_from_train_and_val_files(shared_data: Path) -> None:
    keys = {split: split_keys(shared_data, split) for split in ("train", "val", "test")}
    assert not keys["train"] & keys["val"]
    assert not keys["test"] & (keys["train"] | keys["val"])
    rng = np.random.default_rng(3)
    for split in ("train", "val"):
        maps = dataset_maps(str(shared_data), split)
        for group in TRAINING_GROUPS:
            inst, crop = draw_crop_instance(maps, group, 25, rng=rng, min_distance=25 / 3)
            assert source_key(crop.source) in keys[split], crop.source
            assert inst.family == group and inst.grid.shape == (crop.side, crop.side)
            assert crop.side == 25
            assert octile(inst.start, inst.goal) >= 25 / 3 * crop.side / 25 - 1e-9


def test_datasets_source_generates_and_resumes(shared_data: Path, tmp_path: Path) -> None:
    config = GenerateConfig(
        samples=400,
        shard_size=200,
        source="datasets",
        data_dir=str(shared_data),
        families=("mpd32/mazes", "city"),
    )
    first = generate_dataset(tmp_path / "d", config)
    again = generate_dataset(tmp_path / "d", config)
    assert first == again and first["config"]["source"] == "datasets"
    stats = first["splits"]["train"]["stats"]["maps_per_family"]
    assert set(stats) == {"mpd32/mazes", "city"}
    inst, _ = draw_instance(config, "val", 0, 1)
    assert inst.family == "city" and inst.grid.shape[0] <= 40


# --- paper suites ------------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(PAPER_SUITES))
def test_paper_suite_checksum(name: str, shared_data: Path) -> None:
    side, golden = PAPER_SUITES[name]
    suite = load_suite(name, data_dir=shared_data)
    assert len(suite) == 100 and suite.checksum == golden
    assert {inst.grid.shape for inst in suite.instances} == {(side, side)}
    assert {inst.family for inst in suite.instances} == set(DATASET_GROUPS)
    mind = 3.0 if side == 11 else side / 3.0
    assert all(octile(i.start, i.goal) >= mind - 1e-9 for i in suite.instances)


@pytest.mark.parametrize("name", list(PAPER_SUITES))
def test_paper_suite_maps_are_test_maps_only(name: str, shared_data: Path) -> None:
    suite = load_suite(name, data_dir=shared_data)
    test = split_keys(shared_data, "test")
    training = split_keys(shared_data, "train") | split_keys(shared_data, "val")
    used = {source_key(crop[0]) for crop in suite.params["crops"]}
    assert used <= test
    assert not used & training


# --- targets -----------------------------------------------------------------------------------


def test_auto_target_follows_the_expert() -> None:
    auto = TrainConfig()
    assert auto.target == "auto"
    assert resolve_target(auto, "astar") == "soft"
    assert resolve_target(auto, "pfaco") == "onehot"
    assert resolve_target(TrainConfig(target="onehot"), "astar") == "onehot"


def test_soft_targets_on_pfaco_need_the_opt_in() -> None:
    with pytest.raises(ConfigError, match="relabel the 'pfaco' demonstrations"):
        resolve_target(TrainConfig(target="soft"), "pfaco")
    assert resolve_target(TrainConfig(target="soft", soft_any_expert=True), "pfaco") == "soft"
    with pytest.raises(ConfigError, match="soft_any_expert must be"):
        TrainConfig(soft_any_expert=1)  # type: ignore[arg-type]


def test_cli_generate_from_the_datasets(shared_data: Path, tmp_path: Path) -> None:
    from imipath.cli.main import main

    out = tmp_path / "d"
    args = ["generate", "--out", str(out), "--samples", "120", "--source", "datasets"]
    args += ["--data-dir", str(shared_data), "--families", "city", "--no-progress"]
    assert main(args) == 0
    config = GenerateConfig.from_dict(json.loads((out / "manifest.json").read_text())["config"])
    assert config.source == "datasets" and config.families == ("city",)
    assert main([*args[:-2], "forest", "--no-progress"]) == 2
    assert main([*args[:-2], "mpd32/shifting_gaps", "--no-progress"]) == 2
