"""Shards, manifest, reader, resume, parallel generation and the generate subcommand."""

from __future__ import annotations

import json
import pickle
from pathlib import Path

import numpy as np
import pytest

from imipath.cli.main import main
from imipath.data.dataset import open_dataset
from imipath.data.demonstrations import demonstration_samples, unpack_masks
from imipath.data.experts import available_experts, make_expert
from imipath.data.generate import (
    PLAN_FILE,
    GenerateConfig,
    decode_map_id,
    draw_instance,
    generate_dataset,
    instance_of_map,
)
from imipath.data.shards import (
    MANIFEST,
    ShardArrays,
    ShardRecord,
    check_manifest,
    manifest_header,
    pack_observations,
    read_json,
    read_shard,
    record_name,
    shard_layout,
    shard_name,
    store_shard,
    unpack_observations,
    write_shard,
)
from imipath.errors import ConfigError, DatasetError
from imipath.files import file_sha256
from imipath.grid.moves import MOVES_VERSION
from imipath.observe.encode import OBS_VERSION, encoding_spec

CFG = GenerateConfig(samples=900, shard_size=200, val_fraction=0.2, sizes=(11, 24))


@pytest.fixture(scope="module")
def dataset_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("ds")
    generate_dataset(root, CFG)
    return root


def _fresh(root: Path) -> Path:
    """A copy of the module dataset, to damage."""
    import shutil

    dest = root.parent / (root.name + "_copy")
    shutil.rmtree(dest, ignore_errors=True)
    shutil.copytree(root, dest)
    return dest


def test_pack_round_trip_is_exact_for_binary_channels() -> None:
    rng = np.random.default_rng(0)
    obs = (rng.random((30, 4, 11, 11)) < 0.3).astype(np.float32)
    obs[:, 3] = rng.random((30, 11, 11)) * 3
    bits, history = pack_observations(obs)
    assert bits.shape == (30, 46) and bits.dtype == np.uint8 and history.dtype == np.float16
    back = unpack_observations(bits, history, 11)
    np.testing.assert_array_equal(back[:, :3], obs[:, :3])
    np.testing.assert_array_equal(back[:, 3], obs[:, 3].astype(np.float16).astype(np.float32))
    obs[0, 0, 0, 0] = 0.5
    with pytest.raises(DatasetError):
        pack_observations(obs)


def test_shard_file_round_trip(tmp_path: Path) -> None:
    rng = np.random.default_rng(1)
    n, m = 13, 2
    arrays = ShardArrays(
        bits=rng.integers(0, 256, (n, 46), dtype=np.uint8),
        history=rng.random((n, 11, 11)).astype(np.float16),
        moves=rng.integers(0, 8, n).astype(np.uint8),
        masks=rng.integers(0, 256, n).astype(np.uint8),
        steps=np.arange(n, dtype=np.int32),
        map_ids=np.repeat([5, 9], [6, 7]).astype(np.int64),
        maps=rng.integers(0, 50, (m, 9)),
    )
    rec = write_shard(tmp_path / "x.shard", arrays, fov=11, split="train", index=0, fingerprint="f")
    assert rec.samples == n and rec.maps == m and rec.bytes == shard_layout(n, m, 11)[1]
    assert (tmp_path / "x.shard").stat().st_size == rec.bytes
    back = read_shard(tmp_path / "x.shard", fov=11)
    for name in ("bits", "history", "moves", "masks", "steps", "map_ids", "maps"):
        np.testing.assert_array_equal(getattr(back, name), getattr(arrays, name))
    assert isinstance(back.history, np.memmap)
    with pytest.raises(DatasetError, match="9x9"):
        read_shard(tmp_path / "x.shard", fov=9)
    info = store_shard(
        tmp_path, arrays, fov=11, split="val", index=3, fingerprint="f", stats={"maps": m}
    )
    assert (shard_name("val", 3), record_name("val", 3)) == ("val-00003.shard", "val-00003.json")
    assert read_json(tmp_path / "val-00003.json") == info and info["stats"] == {"maps": m}
    stored = ShardRecord.from_dict(info["record"])
    assert stored.file == "val-00003.shard" and (stored.split, stored.index) == ("val", 3)
    assert stored.sha256 == file_sha256(tmp_path / "val-00003.shard") == rec.sha256


def test_manifest_header_is_what_the_reader_checks() -> None:
    head = manifest_header()
    assert head["moves_version"] == MOVES_VERSION and len(head["moves"]) == 8
    check_manifest({**head, "encoding": encoding_spec(11, 0.9, "polar")})
    with pytest.raises(DatasetError, match="regenerate"):
        check_manifest({**head, "format": head["format"] + 1, "encoding": {}})


def test_manifest_records_config_versions_and_counts(dataset_dir: Path) -> None:
    manifest = json.loads((dataset_dir / MANIFEST).read_text())
    assert manifest["encoding"] == encoding_spec()
    assert (
        manifest["moves_version"] == MOVES_VERSION
        and manifest["encoding"]["obs_version"] == OBS_VERSION
    )
    assert manifest["config"] == CFG.to_dict()
    train, val = manifest["splits"]["train"], manifest["splits"]["val"]
    assert train["samples"] == 720 and val["samples"] == 180 and "test" not in manifest["splits"]
    assert [s["samples"] for s in train["shards"]] == [200, 200, 200, 120]
    assert all(len(s["sha256"]) == 64 for s in train["shards"] + val["shards"])
    assert train["stats"]["expert_optimal"] == 720
    assert sum(train["stats"]["maps_per_family"].values()) == train["maps"]
    assert "0x7ea1" in manifest["seed_rule"]


def test_reader_shapes_dtypes_and_decoded_samples_equal_fresh_encoding(dataset_dir: Path) -> None:
    ds = open_dataset(dataset_dir)
    assert len(ds) == 720
    batch = ds[np.array([0, 719, 250, 250, 3])]
    assert batch.obs.shape == (5, 4, 11, 11) and batch.obs.dtype == np.float32
    assert batch.moves.shape == (5,) and batch.masks.shape == (5, 8) and batch.masks.dtype == bool
    np.testing.assert_array_equal(batch.obs[2], batch.obs[3])
    obs, move, mask = ds[-1]
    np.testing.assert_array_equal(obs, batch.obs[1])
    assert move == batch.moves[1] and (mask == batch.masks[1]).all()
    soft = batch.targets("soft")
    assert (soft[np.arange(5), batch.moves] > 0).all()
    # Rebuild a few demonstrations from their map ids and compare sample by sample.
    enc = CFG.encoder()
    expert = make_expert("astar")
    for ident in np.unique(ds.map_ids)[[0, 7, -1]]:
        inst = instance_of_map(CFG, int(ident))
        path = expert.trajectory(inst.grid, inst.start, inst.goal, rng=np.random.default_rng())
        fresh = demonstration_samples(inst.grid, path, encoder=enc)
        rows = np.flatnonzero(ds.map_ids == ident)
        got = ds.batch(rows)
        k = got.steps
        np.testing.assert_array_equal(got.obs[:, :3], fresh.obs[k, :3])
        np.testing.assert_allclose(got.obs[:, 3], fresh.obs[k, 3], rtol=1e-3, atol=1e-3)
        np.testing.assert_array_equal(got.obs[:, 3], fresh.obs[k, 3].astype(np.float16))
        np.testing.assert_array_equal(got.moves, fresh.moves[k])
        np.testing.assert_array_equal(got.masks, unpack_masks(fresh.masks[k]))
        table = ds.maps[ds.maps[:, 0] == ident][0]
        assert tuple(table[2:8]) == (*inst.shape, *inst.start, *inst.goal)
    assert len(list(ds.iter_batches(256, rng=np.random.default_rng(0)))) == 3
    clone = pickle.loads(pickle.dumps(ds))  # by path: shards are re-mapped, not copied
    assert len(pickle.dumps(ds)) < 1000 and len(clone) == len(ds)
    np.testing.assert_array_equal(clone[np.arange(5)].obs, ds[np.arange(5)].obs)


def test_every_sample_appears_once_and_splits_are_disjoint(dataset_dir: Path) -> None:
    train, val = open_dataset(dataset_dir), open_dataset(dataset_dir, "val")
    for ds in (train, val):
        keys = set(zip(ds.map_ids.tolist(), ds.batch(slice(None)).steps.tolist(), strict=True))
        assert len(keys) == len(ds)
    assert not set(train.map_ids.tolist()) & set(val.map_ids.tolist())
    assert {decode_map_id(m)[0] for m in val.map_ids} == {1}
    with pytest.raises(DatasetError, match="no split 'test'"):
        open_dataset(dataset_dir, "test")


def test_resume_after_interruption_gives_the_same_dataset(
    tmp_path: Path, dataset_dir: Path
) -> None:
    root = tmp_path / "resumed"
    written: list[str] = []

    def stop_after_two(record) -> None:
        written.append(record.file)
        if len(written) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        generate_dataset(root, CFG, on_shard=stop_after_two)
    assert not (root / MANIFEST).exists()
    first = {name: (root / name).stat().st_mtime_ns for name in written}
    again: list[str] = []
    generate_dataset(root, CFG, on_shard=lambda r: again.append(r.file))
    assert sorted(again + written) == sorted(
        s["file"]
        for sp in json.loads((dataset_dir / MANIFEST).read_text())["splits"].values()
        for s in sp["shards"]
    )
    assert {name: (root / name).stat().st_mtime_ns for name in written} == first
    assert (root / MANIFEST).read_bytes() == (dataset_dir / MANIFEST).read_bytes()
    again.clear()
    generate_dataset(root, CFG, on_shard=lambda r: again.append(r.file))
    assert again == []


def test_parallel_workers_write_the_same_dataset(tmp_path: Path, dataset_dir: Path) -> None:
    seen: list[int] = []
    generate_dataset(tmp_path / "par", CFG, workers=2, progress=seen.append)
    assert sum(seen) == CFG.samples
    assert (tmp_path / "par" / MANIFEST).read_bytes() == (dataset_dir / MANIFEST).read_bytes()


def test_other_config_into_the_same_folder_is_refused(dataset_dir: Path) -> None:
    with pytest.raises(ConfigError, match="another config"):
        generate_dataset(dataset_dir, GenerateConfig(samples=900, shard_size=200, seed=1))
    assert (dataset_dir / PLAN_FILE).is_file()


def test_corrupt_missing_or_foreign_data_raise_dataset_error(dataset_dir: Path) -> None:
    root = _fresh(dataset_dir)
    shard = root / "train-00001.shard"
    data = bytearray(shard.read_bytes())
    data[5000] ^= 0xFF
    shard.write_bytes(bytes(data))
    with pytest.raises(DatasetError, match="checksum"):
        open_dataset(root)
    assert len(open_dataset(root, verify=False)) == 720  # size and header still fine
    shard.write_bytes(bytes(data[:-10]))
    with pytest.raises(DatasetError, match="truncated"):
        open_dataset(root, verify=False)
    # Regenerating rebuilds exactly the damaged shard.
    rebuilt: list[str] = []
    generate_dataset(root, CFG, on_shard=lambda r: rebuilt.append(r.file))
    assert rebuilt == ["train-00001.shard"]
    assert len(open_dataset(root)) == 720
    (root / "val-00000.shard").unlink()
    with pytest.raises(DatasetError, match="missing"):
        open_dataset(root, "val")
    manifest = json.loads((root / MANIFEST).read_text())
    manifest["encoding"]["obs_version"] = OBS_VERSION + 1
    (root / MANIFEST).write_text(json.dumps(manifest))
    with pytest.raises(DatasetError, match="obs_version"):
        open_dataset(root)
    (root / MANIFEST).unlink()
    with pytest.raises(DatasetError, match="missing"):
        open_dataset(root)


def test_generate_cli_end_to_end(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "cli"
    argv = [
        "generate",
        "--out",
        str(out),
        "--samples",
        "150",
        "--shard-size",
        "60",
        "--sizes",
        "11:16",
        "--families",
        "mazes,rooms",
        "--seed",
        "3",
        "--no-progress",
    ]
    assert main(argv) == 0
    assert "train: 142 samples" in capsys.readouterr().out
    ds = open_dataset(out)
    assert len(ds) == 142 and ds.families == ["mazes", "rooms"]
    assert set(ds.maps[:, 1].tolist()) == {0, 1}
    inst, _ = draw_instance(GenerateConfig.from_dict(ds.manifest["config"]), "train", 0, 0)
    assert inst.family == "mazes" and 11 <= inst.shape[0] <= 16
    assert main(argv) == 0  # resumes: nothing left to do
    assert "built 0 samples in 0 shards, reused 4 shards" in capsys.readouterr().out
    assert main(["generate", "--list-experts"]) == 0
    listed = capsys.readouterr().out.split()
    assert listed == available_experts() and "astar" in listed
    assert main(["generate", "--out", str(out), "--samples", "9", "--expert", "pfaco_x"]) == 2
    assert "unknown expert" in capsys.readouterr().err
    assert (
        main(["generate", "--out", str(tmp_path / "b"), "--samples", "9", "--sizes", "40:11"]) == 2
    )
    assert (
        main(["generate", "--out", str(tmp_path / "b"), "--samples", "9", "--families", "x"]) == 2
    )
