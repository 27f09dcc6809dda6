"""The TransPath networks: padding, checkpoints without pickle, the ONNX export, the loader."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from imipath.data.transpath import TransPathDataConfig, generate, load_split
from imipath.errors import CheckpointError, ConfigError
from imipath.grid.paths import check_path
from imipath.model.registry import load_prior
from imipath.model.transpath.network import (
    TorchGuidance,
    TransPathConfig,
    TransPathNet,
    count_flops,
    export_onnx,
    parameter_count,
    save_checkpoint,
)
from imipath.model.transpath.onnx import OnnxGuidance, encode_query, padded_side
from imipath.planners import make_planner
from imipath.prior.guidance import DEFAULT_MODELS, cf_target, ppm_target
from imipath.training.transpath import TransPathTrainConfig, train


def test_sides_are_padded_to_a_multiple_of_eight_and_at_least_64() -> None:
    assert [padded_side(s) for s in (1, 11, 64, 65, 72, 100)] == [64, 64, 64, 72, 72, 104]
    grid = np.zeros((11, 13), dtype=bool)
    x = encode_query(grid, (1, 2), (10, 12), 3)
    assert x.shape == (1, 3, 64, 64) and x.dtype == np.float32
    assert x[0, 0, :11, :13].sum() == 0 and x[0, 0].sum() == 64 * 64 - 11 * 13  # padding blocked
    assert x[0, 1, 10, 12] == 1 and x[0, 2, 1, 2] == 1 and x[0, 1:].sum() == 2
    assert encode_query(grid, (1, 2), (10, 12), 2).shape == (1, 2, 64, 64)


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory: pytest.TempPathFactory) -> Path:
    torch.manual_seed(0)
    model = TransPathNet(TransPathConfig(kind="ppm", channels=(4, 8, 8), dim=16, depth=1))
    return save_checkpoint(tmp_path_factory.mktemp("tp") / "ppm.safetensors", model, {"x": 1})


def test_onnx_export_equals_torch_at_every_padded_size(checkpoint: Path) -> None:
    onnx_file = export_onnx(checkpoint)
    a, b = OnnxGuidance.load(onnx_file), TorchGuidance.load(checkpoint)
    assert a.kind == b.kind == "ppm"
    rng = np.random.default_rng(0)
    for side in (5, 11, 64, 70):
        grid = rng.random((side, side + 3)) < 0.2
        grid[0, 0] = grid[-1, -1] = False
        pa = a.predict(grid, (0, 0), (side - 1, side + 2))
        pb = b.predict(grid, (0, 0), (side - 1, side + 2))
        assert pa.shape == grid.shape and ((pa >= 0) & (pa <= 1)).all()
        np.testing.assert_allclose(pa, pb, atol=1e-5)


def test_a_changed_or_foreign_file_is_refused(checkpoint: Path, tmp_path: Path) -> None:
    bad = tmp_path / "bad.safetensors"
    data = bytearray(checkpoint.read_bytes())
    data[-1] ^= 0xFF
    bad.write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match="checksum"):
        TorchGuidance.load(bad)
    with pytest.raises(CheckpointError, match="not found"):
        load_prior(str(tmp_path / "missing.onnx"), "ppm")
    with pytest.raises(CheckpointError, match="no shipped TransPath model"):
        load_prior("no_such_model", "ppm")


def test_size_is_reported() -> None:
    model = TransPathNet(TransPathConfig(kind="cf"))
    assert 50_000 < parameter_count(model) < 1_000_000
    assert 10e6 < count_flops(model, 64) < 200e6


def test_planners_reach_a_network_file_through_the_loader(checkpoint: Path) -> None:
    onnx_file = checkpoint.with_suffix(".onnx")
    if not onnx_file.is_file():
        export_onnx(checkpoint)
    grid = np.zeros((12, 12), dtype=bool)
    grid[5, 1:] = True
    res = make_planner("fs_ppm", model=str(onnx_file), w=1.5).plan(grid, (0, 6), (11, 6))
    assert res.solved and res.info["inference_s"] > 0
    check_path(grid, res.path, (0, 6), (11, 6))


def test_dataset_targets_and_a_resumed_training(tmp_path: Path) -> None:
    data = tmp_path / "data"
    generate(TransPathDataConfig(train=24, val=8, seed=3), data, progress=False)
    split = load_split(data, "val")
    assert split["grids"].shape == (8, 64, 64)
    for i in range(8):
        grid, start, goal = split["grids"][i], tuple(split["starts"][i]), tuple(split["goals"][i])
        np.testing.assert_allclose(split["cf"][i], cf_target(grid, goal), atol=1e-3)
        np.testing.assert_allclose(split["ppm"][i], ppm_target(grid, start, goal), atol=1e-3)
    small = TransPathConfig(kind="cf", channels=(4, 8, 8), dim=16, depth=1)
    run, out = tmp_path / "run", tmp_path / "cf.safetensors"
    config = TransPathTrainConfig(steps=4, batch=4, val_every=2, warmup=2)
    assert train(data, run, small, config, out=out, until=2) is None  # stopped after step 2
    assert not out.exists()
    whole = train(data, tmp_path / "whole", small, config, out=tmp_path / "whole.safetensors")
    resumed = train(data, run, small, config, out=out, progress=False)  # steps 2..4
    assert whole is not None and resumed is not None and TorchGuidance.load(resumed).kind == "cf"
    assert resumed.with_suffix(".onnx").is_file() and resumed.with_suffix(".json").is_file()
    a = TorchGuidance.load(resumed).predict(split["grids"][0], (0, 0), (1, 1))
    b = TorchGuidance.load(whole).predict(split["grids"][0], (0, 0), (1, 1))
    np.testing.assert_allclose(a, b, atol=1e-5)
    with pytest.raises(ConfigError, match="another config"):
        train(data, run, small, TransPathTrainConfig(steps=6, batch=4), out=out)


@pytest.mark.parametrize("kind", sorted(DEFAULT_MODELS))
def test_shipped_models_load_without_torch_and_plan(kind: str) -> None:
    guidance = load_prior(DEFAULT_MODELS[kind], kind)
    assert isinstance(guidance, OnnxGuidance) and guidance.kind == kind
    grid = np.zeros((64, 64), dtype=bool)
    grid[30, 5:] = True
    out = guidance.predict(grid, (0, 40), (63, 40))
    assert out.shape == (64, 64) and ((out >= 0) & (out <= 1)).all()
    name = "wastar_cf" if kind == "cf" else "fs_ppm"
    res = make_planner(name).plan(grid, (0, 40), (63, 40))
    assert res.solved
    check_path(grid, res.path, (0, 40), (63, 40))
