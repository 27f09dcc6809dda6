"""OccNet, the shipped occupancy prior, its ONNX export and the calibration tools."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from imipath.data.occupancy import OccupancySamples, occupancy_episode  # noqa: E402
from imipath.errors import CheckpointError  # noqa: E402
from imipath.files import file_sha256  # noqa: E402
from imipath.grid.sampling import Instance  # noqa: E402
from imipath.model.dense.occnet import (  # noqa: E402
    OccNet,
    OccNetConfig,
    OccNetPrior,
    load_occnet,
    save_occnet,
)
from imipath.model.registry import find_model, load_prior  # noqa: E402
from imipath.prior import resolve  # noqa: E402
from imipath.prior.field import field_features  # noqa: E402
from imipath.training.occupancy import (  # noqa: E402
    OccTrainConfig,
    calibration,
    cell_weights,
    fit_affine,
    train_occnet,
)

SHIPPED = find_model("occupancy", "occupancy", suffixes=(".safetensors",))


def _features(seed: int = 0, shape: tuple[int, int] = (20, 26)) -> np.ndarray:
    rng = np.random.default_rng(seed)
    grid = rng.random(shape) < 0.3
    known = np.zeros(shape, dtype=bool)
    known[:8, :10] = True
    grid[15, 20] = False
    return field_features(grid & known, known, (15, 20))


def test_forward_shape_any_map_size() -> None:
    net = OccNet(OccNetConfig(width=8, dilations=(1, 2)))
    x = torch.from_numpy(_features()[None])
    assert net(x).shape == (1, 1, 20, 26)


def test_save_load_round_trip(tmp_path: Path) -> None:
    net = OccNet(OccNetConfig(width=8, dilations=(1, 2)))
    save_occnet(tmp_path / "m.safetensors", net, {"note": "test"}, temperature=2.0, bias=0.5)
    loaded, meta = load_occnet(tmp_path / "m.safetensors")
    assert meta.temperature == 2.0 and meta.bias == 0.5 and meta.training["note"] == "test"
    x = torch.from_numpy(_features()[None])
    assert torch.equal(loaded(x), net.eval()(x))
    (tmp_path / "bad.safetensors").write_bytes(b"not a model")
    with pytest.raises(CheckpointError):
        load_occnet(tmp_path / "bad.safetensors")


def test_shipped_model_record_and_onnx_match() -> None:
    record = json.loads(SHIPPED.with_suffix(".json").read_text())
    assert record["sha256"] == file_sha256(SHIPPED)
    assert record["calibration"]["temperature"] > 0
    onnx_prior = resolve(None, kind="occupancy")  # the ONNX export: no torch needed to plan
    torch_prior = OccNetPrior.load(SHIPPED)
    feats = _features(3, (31, 29))
    a, b = onnx_prior.occupancy(feats), torch_prior.occupancy(feats)
    assert a.shape == (31, 29) and a.dtype == np.float32
    assert np.all((a >= 0) & (a <= 1))
    np.testing.assert_allclose(a, b, atol=1e-4)
    with pytest.raises(CheckpointError, match="no shipped occupancy prior"):
        load_prior("nonesuch", "occupancy")


def test_shipped_model_predicts_better_than_the_density() -> None:
    """On a held-out generated map the model's Brier score near the seen cells beats the
    constant prior at the map's own density (the test fails for an untrained network)."""
    from imipath.evaluation.suites import GENERATED_FAMILIES
    from imipath.grid.sampling import generate_instance

    prior = resolve(None, kind="occupancy")
    briers, flat = [], []
    for i in range(6):
        rng = np.random.default_rng(np.random.SeedSequence([123_456, i]))
        inst = generate_instance(GENERATED_FAMILIES[i % 10], 30, rng=rng, min_distance=10)
        known = np.zeros(inst.grid.shape, dtype=bool)
        r, c = inst.start
        known[max(r - 5, 0) : r + 6, max(c - 5, 0) : c + 6] = True
        feats = field_features(inst.grid & known, known, inst.goal)
        near = cell_weights(torch.from_numpy(feats[None]), 4, 0.0)[0].numpy() > 0
        y = inst.grid[near]
        briers.append(np.mean((prior.occupancy(feats)[near] - y) ** 2))
        flat.append(np.mean((inst.grid.mean() - y) ** 2))
    assert np.mean(briers) < np.mean(flat)


def test_calibration_tools() -> None:
    rng = np.random.default_rng(0)
    p = rng.random(200_000)
    y = rng.random(200_000) < p
    assert calibration(p, y)["ece"] < 0.01
    assert calibration(np.clip(p + 0.2, 0, 1), y)["ece"] > 0.1
    z = np.log(p / (1 - p))
    t, b = fit_affine(2.0 * z - 1.0, y)  # logits scaled and shifted: Platt undoes it
    assert t == pytest.approx(2.0, rel=0.05) and b == pytest.approx(0.5, abs=0.05)


def test_cell_weights_band() -> None:
    feats = _features()
    w = cell_weights(torch.from_numpy(feats[None]), 2, 0.1)[0].numpy()
    assert np.all(w[:8, :10] == 0)  # seen
    assert w[9, 5] == 1.0 and w[15, 20] == pytest.approx(0.1)


def tiny_samples() -> OccupancySamples:
    """The samples of one short walk toward a wall on a 16x16 map (a few training steps)."""
    grid = np.zeros((16, 16), dtype=bool)
    grid[8, 2:14] = True
    inst = Instance(grid=grid, start=(1, 8), goal=(14, 8), family="wall")
    path = [(1, 8), (2, 8), (3, 8), (4, 8), (5, 8), (6, 8), (7, 7)]
    f, t = occupancy_episode(inst, lambda _: path, stride=1)
    return OccupancySamples(features=np.stack(f), truth=np.stack(t))


def test_tiny_training_run(tmp_path: Path) -> None:
    s = tiny_samples()
    cfg = OccTrainConfig(epochs=2, batch_size=4, width=8)
    train_occnet(s, s, tmp_path / "run", cfg, record={}, log=lambda _: None)
    history = json.loads((tmp_path / "run" / "history.json").read_text())
    assert [h["epoch"] for h in history] == [1, 2]
