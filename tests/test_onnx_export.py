"""Every shipped checkpoint has a current ONNX export that gives the same phi without torch."""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import numpy as np
import onnx
import pytest
import torch

from imipath.errors import CheckpointError, QueryError
from imipath.model import CheckpointMeta, build_model, load_model, named_config, save_model
from imipath.model.onnx import SOURCE_KEY, SOURCE_SHA256_KEY
from imipath.model.registry import pretrained_folder, pretrained_names
from imipath.model.stapnet.export import export_checkpoint
from imipath.model.stapnet.onnx import OnnxPrior
from imipath.model.stapnet.prior import NetworkPrior
from imipath.observe.encode import encoding_spec
from imipath.prior import resolve

SHIPPED = sorted(pretrained_folder().glob("*.safetensors"))


def _observations(fov: int, n: int = 256, seed: int = 0) -> np.ndarray:
    """Random ``(n, 4, fov, fov)`` inputs: binary masks (what the encoder writes) and noise."""
    rng = np.random.default_rng(seed)
    obs = (rng.random((n, 4, fov, fov)) < 0.3).astype(np.float32)
    obs[n // 2 :] = rng.random((n - n // 2, 4, fov, fov), dtype=np.float32)
    return obs


def _props(path: Path) -> dict[str, str]:
    return {p.key: p.value for p in onnx.load(str(path)).metadata_props}


def test_every_shipped_checkpoint_is_exported() -> None:
    assert SHIPPED, "no shipped checkpoints"
    assert [p.stem for p in SHIPPED] == pretrained_names()
    for ckpt in SHIPPED:
        assert ckpt.with_suffix(".onnx").is_file(), f"run scripts/export_onnx.py for {ckpt.name}"


@pytest.mark.parametrize("ckpt", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_export_records_the_checkpoint_it_came_from(ckpt: Path) -> None:
    path = ckpt.with_suffix(".onnx")
    model = onnx.load(str(path))  # protobuf only, no pickle; weights inside, no external data
    onnx.checker.check_model(model)
    assert not any(t.data_location == onnx.TensorProto.EXTERNAL for t in model.graph.initializer)
    props = _props(path)
    assert props[SOURCE_KEY] == ckpt.name
    assert props[SOURCE_SHA256_KEY] == hashlib.sha256(ckpt.read_bytes()).hexdigest()
    _, meta = load_model(ckpt)
    assert json.loads(props["imipath"])["weights_sha256"] == meta.weights_sha256
    record = ckpt.with_suffix(".json")
    if record.is_file():
        assert json.loads(record.read_text())["sha256"] == props[SOURCE_SHA256_KEY]


@pytest.mark.parametrize("ckpt", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_export_gives_the_same_probabilities(ckpt: Path) -> None:
    exported = OnnxPrior.load(ckpt.with_suffix(".onnx"))
    reference = NetworkPrior.load(ckpt, backend="torch")
    assert exported.encoder == reference.encoder
    assert exported.meta == reference.meta
    obs = _observations(exported.encoder.fov)
    phi, want = exported.probs(obs), reference.probs(obs)
    assert phi.shape == (len(obs), 8) and phi.dtype == np.float32
    np.testing.assert_allclose(phi, want, atol=2e-6)
    assert (phi.argmax(axis=1) == want.argmax(axis=1)).mean() > 0.99


def test_shipped_names_resolve_to_the_export() -> None:
    for name in pretrained_names():
        prior = resolve(name)
        assert isinstance(prior, OnnxPrior)
        assert Path(prior.source) == pretrained_folder() / f"{name}.onnx"


def test_export_round_trip_and_checks(tmp_path: Path) -> None:
    torch.manual_seed(1)
    model = build_model("stapnet", named_config("default", fov=7, num_actions=9))
    ckpt = tmp_path / "m.safetensors"
    save_model(ckpt, model, CheckpointMeta(encoding=encoding_spec(fov=7)))
    out = export_checkpoint(ckpt)
    assert out == tmp_path / "m.onnx"
    prior = resolve(str(out))
    obs = _observations(7, n=16)
    np.testing.assert_allclose(
        prior.probs(obs), NetworkPrior.load(ckpt, backend="torch").probs(obs), atol=2e-6
    )
    np.testing.assert_allclose(prior.probs(obs).sum(axis=1), 1.0, rtol=1e-5)  # STOP dropped
    assert prior.probs(obs[:0]).shape == (0, 8)
    with pytest.raises(QueryError, match="shape"):
        prior.probs(np.zeros((2, 4, 11, 11), dtype=np.float32))
    # The checkpoint changes after the export: the stale export is refused.
    save_model(ckpt, build_model("stapnet", named_config("default", fov=7)), prior.meta)
    with pytest.raises(CheckpointError, match="export it again"):
        OnnxPrior.load(out)
    # Moved away from its checkpoint, the export still loads (its own metadata is checked).
    alone = tmp_path / "alone"
    alone.mkdir()
    shutil.copy(out, alone / out.name)
    assert OnnxPrior.load(alone / out.name).encoder.fov == 7


def test_foreign_and_broken_files_are_checkpoint_errors(tmp_path: Path) -> None:
    shipped = pretrained_folder() / "default.onnx"
    bare = onnx.load(str(shipped))
    del bare.metadata_props[:]
    foreign = tmp_path / "foreign.onnx"
    foreign.write_bytes(bare.SerializeToString())
    with pytest.raises(CheckpointError, match="not an imipath export"):
        OnnxPrior.load(foreign)
    broken = tmp_path / "broken.onnx"
    broken.write_bytes(shipped.read_bytes()[:1000])
    with pytest.raises(CheckpointError, match="not a readable ONNX model"):
        OnnxPrior.load(broken)
    with pytest.raises(CheckpointError, match="not found"):
        OnnxPrior.load(tmp_path / "missing.onnx")
