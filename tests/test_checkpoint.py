"""Checkpoints: round trips, and a clear CheckpointError for every kind of bad file."""

from __future__ import annotations

import json
import pickle
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch
from safetensors import safe_open
from safetensors.torch import load_file, save_file

from imipath.errors import CheckpointError
from imipath.grid.moves import MOVES_VERSION
from imipath.model import (
    ARCH_NAMES,
    CheckpointMeta,
    PolicyNet,
    build_model,
    load_model,
    named_config,
    save_model,
)
from imipath.model.stapnet.checkpoint import META_KEY, weights_sha256
from imipath.observe.encode import CHANNELS, OBS_VERSION, encoding_spec

FOV = 11


def _obs(n: int = 5) -> torch.Tensor:
    gen = torch.Generator().manual_seed(7)
    return torch.rand(n, 4, FOV, FOV, generator=gen)


def _save(path: Path, arch: str = "stapnet", **cfg: Any) -> torch.nn.Module:
    torch.manual_seed(1)
    model = build_model(arch, named_config("default", **cfg))
    meta = CheckpointMeta(
        encoding=encoding_spec(fov=FOV),
        training={"lr": 1e-3, "epochs": 3, "seed": 0},
        metrics={"val_accuracy": 0.5},
    )
    save_model(path, model, meta)
    return model


def _edit_metadata(path: Path, edit: Any) -> None:
    """Rewrite the imipath metadata of a checkpoint through ``edit(dict)``, keeping the weights."""
    tensors = load_file(path)
    with safe_open(path, "pt") as fh:
        meta = json.loads(fh.metadata()[META_KEY])
    edit(meta)
    save_file(tensors, path, metadata={META_KEY: json.dumps(meta)})


@pytest.fixture
def ckpt(tmp_path: Path) -> Path:
    path = tmp_path / "model.safetensors"
    _save(path)
    return path


@pytest.mark.parametrize("arch", ARCH_NAMES)
def test_round_trip_identical_outputs(tmp_path: Path, arch: str) -> None:
    path = tmp_path / f"{arch}.safetensors"
    model = _save(path, arch, num_actions=9).eval()
    loaded, meta = load_model(path)
    with torch.no_grad():
        assert torch.equal(model(_obs()), loaded(_obs()))
    assert type(loaded) is type(model)
    assert not loaded.training
    assert meta.arch == arch
    assert meta.config == model.config
    assert meta.actions[-1] == "STOP" and len(meta.actions) == 9
    assert meta.encoding["channels"] == list(CHANNELS)
    assert meta.training["lr"] == 1e-3
    assert meta.metrics == {"val_accuracy": 0.5}
    assert meta.weights_sha256 == weights_sha256(model.state_dict())
    assert meta.package_version


def test_no_temp_files_left_and_policy_net_loads(ckpt: Path) -> None:
    assert [p.name for p in ckpt.parent.iterdir()] == [ckpt.name]
    net = PolicyNet.from_checkpoint(ckpt)
    assert net.encoding is not None and net.encoding["fov"] == FOV
    phi = net.predict_proba(_obs(3).numpy())
    np.testing.assert_allclose(phi.sum(axis=1), 1.0, atol=1e-5)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(CheckpointError, match="not found"):
        load_model(tmp_path / "nope.safetensors")


@pytest.mark.parametrize("keep", [0, 5, 40, 0.5, -1])
def test_truncated_file(ckpt: Path, keep: float) -> None:
    data = ckpt.read_bytes()
    n = int(len(data) * keep) if isinstance(keep, float) else keep % len(data)
    ckpt.write_bytes(data[:n])
    with pytest.raises(CheckpointError, match="truncated|corrupt"):
        load_model(ckpt)


def test_flipped_weight_bytes_fail_the_checksum(ckpt: Path) -> None:
    data = bytearray(ckpt.read_bytes())
    for offset in (len(data) - 3, len(data) - 1000):
        data[offset] ^= 0xFF
    ckpt.write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match="checksum mismatch"):
        load_model(ckpt)


def test_flipped_header_bytes(ckpt: Path) -> None:
    data = bytearray(ckpt.read_bytes())
    data[8] ^= 0xFF  # the opening brace of the JSON header
    ckpt.write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match="corrupt"):
        load_model(ckpt)


def test_not_a_checkpoint(tmp_path: Path) -> None:
    plain = tmp_path / "plain.safetensors"
    save_file({"w": torch.zeros(2)}, plain)
    with pytest.raises(CheckpointError, match="not an imipath checkpoint"):
        load_model(plain)
    pickled = tmp_path / "model.pt"
    pickled.write_bytes(pickle.dumps({"w": [1.0, 2.0]}))
    with pytest.raises(CheckpointError):
        load_model(pickled)


def _set_encoding(key: str, value: Any) -> Any:
    return lambda meta: meta["encoding"].__setitem__(key, value)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (_set_encoding("channels", ["M_O", "M_S", "M_G", "M_T"]), "channels"),
        (_set_encoding("channels", ["M_S", "M_O", "M_G"]), "channels"),
        (_set_encoding("moves_version", MOVES_VERSION + 1), "move order version"),
        (_set_encoding("obs_version", OBS_VERSION + 1), "observation version"),
        (_set_encoding("fov", 15), "fov"),
        (
            lambda m: m.__setitem__("actions", ["N", "E", "S", "W", "NE", "SE", "SW", "NW"]),
            "action order",
        ),
        (lambda m: m.__setitem__("arch", "resnet"), "unknown architecture"),
        (lambda m: m["model_config"].__setitem__("d_model", 48), "shape"),
        (lambda m: m["model_config"].__setitem__("layers", 2), "missing"),
        (lambda m: m["model_config"].__setitem__("heads", 5), "invalid model config"),
        (lambda m: m.__setitem__("weights_sha256", "0" * 64), "checksum"),
        (lambda m: m.__setitem__("format_version", 99), "format"),
    ],
)
def test_edited_metadata(ckpt: Path, edit: Any, message: str) -> None:
    _edit_metadata(ckpt, edit)
    with pytest.raises(CheckpointError, match=message):
        load_model(ckpt)


def test_save_checks_encoding_and_keeps_old_file(ckpt: Path) -> None:
    before = ckpt.read_bytes()
    model = build_model("stapnet")
    bad = CheckpointMeta(encoding=encoding_spec(fov=15))
    with pytest.raises(CheckpointError, match="fov"):
        save_model(ckpt, model, bad)
    unserialisable = CheckpointMeta(encoding=encoding_spec(), training={"path": Path("x")})
    with pytest.raises(CheckpointError, match="JSON"):
        save_model(ckpt, model, unserialisable)
    assert ckpt.read_bytes() == before
    with pytest.raises(CheckpointError, match="build_model"):
        save_model(ckpt, torch.nn.Linear(2, 2), CheckpointMeta(encoding=encoding_spec()))
