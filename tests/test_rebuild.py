"""Training that rebuilds: every trainer, run twice from scratch on one tiny configuration, writes
the same weights, bit for bit (their ``weights_sha256``; headers hold wall times and differ).

What makes it so: each trainer seeds torch and numpy from its config, fixes torch's thread count,
and draws its batches from seeded generators; torch's CPU kernels are deterministic at a fixed
thread count. docs/training.md gives, for every shipped model, the command that rebuilt it.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

torch = pytest.importorskip("torch")

from safetensors.torch import load_file  # noqa: E402

from imipath.model.stapnet.checkpoint import weights_sha256  # noqa: E402


def _twice(tmp_path: Path, train_once: Callable[[Path], Path]) -> tuple[str, str]:
    """The weights' sha256 of two fresh runs, into ``tmp_path/a`` and ``tmp_path/b``."""
    hashes = []
    for name in ("a", "b"):
        model = train_once(tmp_path / name)
        hashes.append(weights_sha256(load_file(str(model))))
    return hashes[0], hashes[1]


def test_stapnet_training_rebuilds_bit_for_bit(tmp_path: Path) -> None:
    from imipath.data.generate import GenerateConfig, generate_dataset
    from imipath.training import TrainConfig, train

    data = tmp_path / "data"
    generate_dataset(data, GenerateConfig(samples=200, sizes=(11, 14), shard_size=100))
    config = TrainConfig(
        epochs=2, batch_size=32, val_rollouts=0, num_threads=1, patience=0, augment=True
    ).replace(model_overrides={"dropout": 0.1})

    def once(run: Path) -> Path:
        return train(data, run, config).model_path

    a, b = _twice(tmp_path, once)
    assert a == b


def test_fieldnet_training_rebuilds_bit_for_bit(tmp_path: Path) -> None:
    from test_fieldnet import _samples

    from imipath.model.dense.fieldnet import FieldNetConfig
    from imipath.training.fieldnet import FieldTrainConfig, train_fieldnet

    train_set, val = _samples(6, 0), _samples(2, 1)
    config = FieldTrainConfig(epochs=2, batch_size=4, num_threads=1)
    small = FieldNetConfig(width=8, dilations=(1, 2, 1))

    def once(run: Path) -> Path:
        return train_fieldnet(train_set, val, run, config, small, log=lambda _: None)

    a, b = _twice(tmp_path, once)
    assert a == b


def test_occnet_training_rebuilds_bit_for_bit(tmp_path: Path) -> None:
    from test_occupancy_model import tiny_samples

    from imipath.training.occupancy import STATE_FILE, OccTrainConfig, train_occnet

    samples = tiny_samples()
    config = OccTrainConfig(epochs=2, batch_size=2, width=8)

    def once(run: Path) -> Path:
        train_occnet(samples, samples, run, config, record={}, log=lambda _: None)
        return run / STATE_FILE

    a, b = _twice(tmp_path, once)
    assert a == b


def test_transpath_training_rebuilds_bit_for_bit(tmp_path: Path) -> None:
    from imipath.data.transpath import TransPathDataConfig, generate
    from imipath.model.transpath.network import TransPathConfig
    from imipath.training.transpath import TransPathTrainConfig, train

    data = tmp_path / "data"
    generate(TransPathDataConfig(train=8, val=4, seed=3), data, progress=False)
    small = TransPathConfig(kind="cf", channels=(4, 8, 8), dim=16, depth=1)
    config = TransPathTrainConfig(steps=3, batch=4, val_every=3, warmup=1)

    def once(run: Path) -> Path:
        out = train(data, run, small, config, out=run / "cf.safetensors", progress=False)
        assert out is not None
        return out

    a, b = _twice(tmp_path, once)
    assert a == b


def test_dynamic_training_rebuilds_bit_for_bit(tmp_path: Path) -> None:
    from imipath.data.dynamic import SceneConfig, collect
    from imipath.training.dynamic import DynamicTrainConfig, train_dynamic

    demos = collect(
        tmp_path / "d.npz",
        scenes=6,
        seed=3,
        config=SceneConfig(size=12, families=("random_obstacles",), obstacles=(2, 4)),
        crossings=2,
    )

    def once(run: Path) -> Path:
        return train_dynamic(demos, run, DynamicTrainConfig(epochs=2, batch_size=32))

    a, b = _twice(tmp_path, once)
    assert a == b


def test_the_training_page_lists_every_shipped_model_with_its_command_and_hash() -> None:
    import json
    import re

    from imipath.model.registry import pretrained_folder

    page = (Path(__file__).resolve().parents[1] / "docs" / "training.md").read_text()
    listed = {
        name: (command, digest)
        for name, command, digest in re.findall(
            r"^\| `([\w/]+)` \| `([^`]+)` \| `(\w+)` \|", page, re.M
        )
    }
    folder = pretrained_folder()
    shipped = sorted(folder.glob("**/*.safetensors"))
    assert sorted(listed) == sorted(str(p.relative_to(folder).with_suffix("")) for p in shipped)
    for path in shipped:
        command, digest = listed[str(path.relative_to(folder).with_suffix(""))]
        assert command == json.loads(path.with_suffix(".json").read_text())["command"]
        assert weights_sha256(load_file(str(path))).startswith(digest) and len(digest) == 16


def test_the_inputs_hash_tells_apart_every_change_a_rebuild_could_meet() -> None:
    import numpy as np

    from imipath.training.record import arrays_sha256, inputs_record

    a = np.arange(12, dtype=np.float16).reshape(3, 4)
    m = np.zeros((3, 4), dtype=np.uint8)
    base = arrays_sha256({"features": a, "masks": m})
    assert base == arrays_sha256({"masks": m.copy(), "features": a.copy()})  # order, copies
    assert base == arrays_sha256({"features": np.asfortranarray(a), "masks": m})  # layout
    changed = a.copy()
    changed[2, 3] += 1
    others = [
        {"features": changed, "masks": m},  # one value
        {"features": a.astype(np.float32), "masks": m},  # dtype
        {"features": a.reshape(4, 3), "masks": m},  # shape, same bytes
        {"feature": a, "masks": m},  # name
        {"features": a},  # an array left out
    ]
    assert base not in {arrays_sha256(o) for o in others}
    record = inputs_record({"train": {"features": a, "masks": m}})
    assert record["data_sha256"] == {"train": base}
    assert record["versions"]["torch"] == torch.__version__
    assert record["versions"]["torch_cpu"] == torch.backends.cpu.get_cpu_capability()
