"""FieldNet, the ImiPath+ field prior's network: its files, its training loop (loss,
agreement, resume) and the shipped export. Needs torch; the rest of ImiPath+ is tested in
``test_plus.py`` without it."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from imipath.errors import CheckpointError
from imipath.prior.field import field_features

torch = pytest.importorskip("torch")


def test_fieldnet_file_round_trip_and_bad_files(tmp_path: Path) -> None:
    from imipath.model.dense.fieldnet import FieldNet, FieldNetConfig, load_fieldnet, save_fieldnet

    net = FieldNet(FieldNetConfig(width=8, dilations=(1, 2)))
    path = tmp_path / "f.safetensors"
    save_fieldnet(path, net, {"note": "test"})
    loaded, meta = load_fieldnet(path)
    x = torch.rand(1, 5, 9, 13)
    with torch.no_grad():
        assert torch.allclose(net.eval()(x), loaded(x))
    assert meta.training == {"note": "test"} and meta.config["width"] == 8
    bad = tmp_path / "bad.safetensors"
    bad.write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointError):
        load_fieldnet(bad)
    with pytest.raises(CheckpointError):
        load_fieldnet(tmp_path / "missing.safetensors")


def _samples(episodes: int, seed: int) -> object:
    from imipath.data.fields import FieldSamples, episode_samples, training_instance
    from imipath.planners.engine.registry import make_planner

    planner = make_planner("astar_local")
    feats: list[np.ndarray] = []
    masks: list[np.ndarray] = []
    for i in range(episodes):
        inst = training_instance(i, 14, seed=seed, data_dir=None)
        if inst is None:
            continue
        f, m = episode_samples(inst, lambda x: planner.plan(x.grid, x.start, x.goal).path)
        feats += f
        masks += m
    return FieldSamples(features=np.stack(feats), masks=np.stack(masks))


def _weights(path: Path) -> dict[str, object]:
    from imipath.model.dense.fieldnet import load_fieldnet

    return load_fieldnet(path)[0].state_dict()


def test_training_lowers_the_loss_and_resumes(tmp_path: Path) -> None:
    """A run stopped after epoch 1 resumes from its state: epoch 1 is not trained again, and
    epoch 2 starts from epoch 1's weights (with a zero learning rate it leaves them as they
    are; a run that started again from fresh weights would not)."""
    from imipath.model.dense.fieldnet import FieldNetConfig, load_fieldnet
    from imipath.training.fieldnet import FieldTrainConfig, train_fieldnet

    train, val = _samples(12, 0), _samples(4, 1)
    small = FieldNetConfig(width=8, dilations=(1, 2, 1))
    config = FieldTrainConfig(epochs=1, batch_size=8, lr=5e-3, num_threads=1)
    quiet = {"log": lambda s: None}
    train_fieldnet(train, val, tmp_path, config, small, **quiet)
    epochs = tmp_path / "epochs"
    first_bytes = (epochs / "epoch-001.safetensors").read_bytes()
    first_row = json.loads((tmp_path / "history.json").read_text())[0]
    frozen = FieldTrainConfig(**{**config.__dict__, "epochs": 2, "lr": 0.0})
    train_fieldnet(train, val, tmp_path, frozen, small, **quiet)
    assert (epochs / "epoch-001.safetensors").read_bytes() == first_bytes
    one, two = (_weights(epochs / f"epoch-00{e}.safetensors") for e in (1, 2))
    assert all(torch.equal(one[k], two[k]) for k in one)
    more = FieldTrainConfig(**{**config.__dict__, "epochs": 4})
    model = train_fieldnet(train, val, tmp_path, more, small, **quiet)
    _, meta = load_fieldnet(model)
    rows = meta.training["history"]
    assert rows[0] == first_row  # epoch 1 kept as trained, its wall time included
    assert [r["epoch"] for r in rows] == [1, 2, 3, 4]
    assert rows[-1]["train_loss"] < rows[0]["train_loss"]


class _AlwaysNorth(torch.nn.Module):
    """Logits that favour move 0 (N) at every cell."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        out = torch.zeros(x.shape[0], 8, *x.shape[2:])
        out[:, 0] = 1.0
        return out


def test_agreement_and_loss_by_hand() -> None:
    """One sample of four cells: optimal moves {N}, {N, E}, {SE} and none (unlabelled). A
    network whose logits are 1 for N and 0 elsewhere agrees on 2 of the 3 labelled cells; its
    soft cross-entropy is written out below."""
    from imipath.data.fields import FieldSamples, pack_masks
    from imipath.training.fieldnet import evaluate

    masks = np.zeros((1, 1, 4, 8), dtype=bool)
    masks[0, 0, 0, 0] = True
    masks[0, 0, 1, [0, 2]] = True
    masks[0, 0, 2, 3] = True
    samples = FieldSamples(
        features=np.zeros((1, 5, 1, 4), dtype=np.float16), masks=pack_masks(masks)
    )
    got = evaluate(_AlwaysNorth(), samples)
    assert got["agreement"] == pytest.approx(2 / 3)
    # cell 0: -log p(N); cell 1: -(log p(N) + log p(E)) / 2; cell 2: -log p(SE)
    logp_n, logp_other = np.log(np.e / (np.e + 7)), np.log(1 / (np.e + 7))
    want = -(logp_n + (logp_n + logp_other) / 2 + logp_other) / 3
    assert got["loss"] == pytest.approx(want, rel=1e-5)


def test_shipped_field_prior_export_matches_its_checkpoint() -> None:
    import hashlib

    from imipath.model.dense.fieldnet import FieldNetPrior
    from imipath.model.dense.fieldnet_onnx import FieldOnnxPrior
    from imipath.model.registry import find_model
    from imipath.prior import resolve

    ckpt = find_model("plus", "field", suffixes=(".safetensors",))
    exported = resolve("plus", kind="field")
    assert isinstance(exported, FieldOnnxPrior) and resolve("default", kind="field") is exported
    rng = np.random.default_rng(3)
    features = field_features(rng.random((30, 27)) < 0.3, rng.random((30, 27)) < 0.5, (4, 5))
    want = FieldNetPrior.load(ckpt).field(features)
    got = exported.field(features)
    assert got.shape == (30, 27, 8)
    np.testing.assert_allclose(got, want, atol=2e-6)
    np.testing.assert_allclose(got.sum(axis=-1), 1.0, rtol=1e-5)
    record = json.loads(ckpt.with_suffix(".json").read_text())
    assert record["sha256"] == hashlib.sha256(ckpt.read_bytes()).hexdigest()
