"""How imipath.evaluation.provenance reads each model's record and which drawer it asks for which
maps, with the slow drawers (expert runs, space-time searches, dataset files) replaced by
stand-ins that log their calls, so the record's numbers and the dispatch can be checked by hand
(the real rebuild is tests/test_provenance.py, on the external data)."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

import imipath
from imipath.errors import ConfigError, QueryError
from imipath.evaluation import provenance
from imipath.evaluation.provenance import MODELS, model_maps

PACKAGE = Path(imipath.__file__).resolve().parent


def _shipped(relative: str) -> dict[str, Any]:
    for path in PACKAGE.rglob(Path(relative).name):
        if path.as_posix().endswith(relative):
            return json.loads(path.read_text(encoding="utf-8"))
    raise AssertionError(f"no shipped {relative}")


def test_each_model_reads_its_own_record() -> None:
    assert provenance._record("default") == _shipped("pretrained/default.json")
    assert provenance._record("paper_astar") == _shipped("pretrained/paper_astar.json")
    assert provenance._record("dynamic") == _shipped("pretrained/dynamic.json")
    assert provenance._record("plus") == _shipped("plus.json")
    assert provenance._record("occupancy") == _shipped("occupancy/occupancy.json")
    assert "train_occupancy.py" in provenance._record("occupancy")["command"]
    assert provenance._record("transpath") == _shipped("transpath/transpath_cf.json")
    assert "train_plus.py" in provenance._record("plus")["command"]


def test_a_datasets_config_takes_the_data_folder() -> None:
    config = provenance._generate_config("paper_astar", "/somewhere")
    assert config.source == "datasets" and config.data_dir == "/somewhere"
    assert config.families == tuple(
        _shipped("pretrained/paper_astar.json")["data"]["config"]["families"]
    )
    procedural = provenance._generate_config("default", "/somewhere")
    assert procedural.source == "procedural" and procedural.data_dir != "/somewhere"


def test_command_flags() -> None:
    command = "python scripts/train_plus.py --side 24 --episodes 1500 --name 'a b'"
    assert provenance._command_flag(command, "--episodes", 7) == 1500
    assert provenance._command_flag(command, "--side", 32) == 24
    assert provenance._command_flag(command, "--val-episodes", 150) == 150
    assert provenance._command_flag("x --n 3", "--m", 9) == 9


def _record_of(records: dict[str, Any]) -> Any:
    return lambda model: records[model]


def test_plus_maps_follow_the_recorded_command(monkeypatch: pytest.MonkeyPatch) -> None:
    import imipath.data.fields as fields

    calls: list[tuple[Any, ...]] = []

    def training_instance(i: int, side: int, *, seed: int, data_dir: object) -> Any:
        calls.append((i, side, seed, data_dir))
        return None if i == 2 else SimpleNamespace(grid=i)

    monkeypatch.setattr(fields, "training_instance", training_instance)
    records = {"plus": {"command": "x --episodes 4 --side 9"}, "occupancy": {"command": "y"}}
    monkeypatch.setattr(provenance, "_record", _record_of(records))
    assert list(provenance._plus_maps("plus", "/d", 5, "--episodes", 99)) == [0, 1, 3]
    assert calls == [(i, 9, 5, "/d") for i in range(4)]
    calls.clear()
    assert list(provenance._plus_maps("occupancy", "/d", 0, "--episodes", 2)) == [0, 1]
    assert calls == [(0, 32, 0, "/d"), (1, 32, 0, "/d")]  # its own record; --side: PLUS_SIDE
    calls.clear()
    monkeypatch.setattr(provenance, "_record", _record_of({"plus": {"command": "x"}}))
    assert list(provenance._plus_maps("plus", "/d", 1, "--val-episodes", 2)) == [0, 1]
    assert calls == [(0, 32, 1, "/d"), (1, 32, 1, "/d")]  # --side absent: PLUS_SIDE


def test_dataset_sources_walk_every_family_in_order(monkeypatch: pytest.MonkeyPatch) -> None:
    import imipath.data.sources as sources

    asked: list[tuple[str, str]] = []

    class Maps:
        counts = {"g1": 2, "g2": 0, "g3": 1}

        def count(self, group: str) -> int:
            return self.counts[group]

        def get(self, group: str, i: int) -> SimpleNamespace:
            return SimpleNamespace(grid=f"{group}:{i}")

    def dataset_maps(data_dir: str, split: str) -> Maps:
        asked.append((data_dir, split))
        return Maps()

    monkeypatch.setattr(sources, "dataset_maps", dataset_maps)

    def generate_config(model: str, data_dir: object) -> SimpleNamespace:
        asked.append((model, str(data_dir)))
        return SimpleNamespace(families=("g1", "g2", "g3"))

    monkeypatch.setattr(provenance, "_generate_config", generate_config)
    assert list(provenance._dataset_sources("paper_astar", Path("/d"))) == ["g1:0", "g1:1", "g3:0"]
    assert asked == [("/d", "train"), ("paper_astar", "/d")]


def test_first_crops_take_the_recorded_count_and_skip_queryless_maps(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import imipath.data.generate as generate

    config = SimpleNamespace(name="cfg")
    calls: list[tuple[Any, ...]] = []

    def draw_instance(cfg: Any, split: str, shard: int, j: int) -> Any:
        calls.append((cfg, split, shard, j))
        if j in (1, 2):
            raise QueryError("no query")
        return SimpleNamespace(grid=j), None

    monkeypatch.setattr(generate, "draw_instance", draw_instance)
    monkeypatch.setattr(
        provenance,
        "_generate_config",
        lambda m, d: config if (m, d) == ("paper_pfaco", "/d") else None,
    )
    monkeypatch.setattr(
        provenance, "_record", _record_of({"paper_pfaco": {"data": {"maps": {"val": "3"}}}})
    )
    assert list(provenance._first_crops("paper_pfaco", "/d", "val")) == [0, 3, 4]
    assert calls == [(config, "val", 0, j) for j in range(5)]


def test_scenes_come_from_the_recorded_scene_config(monkeypatch: pytest.MonkeyPatch) -> None:
    import imipath.data.dynamic as dynamic

    calls: list[tuple[Any, ...]] = []

    def solvable_scenes(config: Any, seed: int, n: int, *, crossings: int) -> Any:
        calls.append((config, seed, n, crossings))
        return ((SimpleNamespace(grid=k), None) for k in range(n))

    data = {
        "size": 24,
        "families": ["forest", "rooms"],
        "obstacles": [3, 12],
        "min_distance": 0.25,
        "scenes": 5,
        "seed": 1000,
        "crossings": 3,
    }
    monkeypatch.setattr(dynamic, "solvable_scenes", solvable_scenes)
    monkeypatch.setattr(provenance, "_record", _record_of({"dynamic": {"data": data}}))
    assert list(provenance._scenes(None)) == [0, 1, 2, 3, 4]
    assert list(provenance._scenes(2)) == [0, 1]
    assert list(provenance._scenes(9)) == [0, 1, 2, 3, 4]
    expected = dynamic.SceneConfig(
        size=24, families=("forest", "rooms"), obstacles=(3, 12), min_distance=0.25
    )
    assert calls == [(expected, 1000, 5, 3), (expected, 1000, 2, 3), (expected, 1000, 5, 3)]


def test_transpath_samples_follow_the_manifest(monkeypatch: pytest.MonkeyPatch) -> None:
    import imipath.data.transpath as transpath

    seen: list[Any] = []

    def sample_of(config: Any, split: str, i: int) -> Any:
        seen.append(config)
        return f"{split}{i}", None, None, ""

    monkeypatch.setattr(transpath, "sample_of", sample_of)
    manifest = {"train": 3, "val": 2, "seed": 7}
    monkeypatch.setattr(
        provenance, "_record", _record_of({"transpath": {"dataset_manifest": manifest}})
    )
    assert list(provenance._transpath(Path("/d"), "train")) == ["train0", "train1", "train2"]
    assert list(provenance._transpath("/d", "val")) == ["val0", "val1"]
    assert seen[0] == transpath.TransPathDataConfig(train=3, val=2, seed=7, data_dir="/d")


def test_each_model_and_role_asks_its_own_drawer(monkeypatch: pytest.MonkeyPatch) -> None:
    import imipath.data.generate as generate

    def stub(name: str) -> Any:
        return lambda *args: iter([(name, *args)])

    monkeypatch.setattr(provenance, "_dataset_sources", stub("sources"))
    monkeypatch.setattr(provenance, "_first_crops", stub("crops"))
    monkeypatch.setattr(provenance, "_plus_maps", stub("plus"))
    monkeypatch.setattr(provenance, "_scenes", stub("scenes"))
    monkeypatch.setattr(provenance, "_transpath", stub("transpath"))
    monkeypatch.setattr(provenance, "_generate_config", lambda m, d: ("config", m, d))
    monkeypatch.setattr(
        generate,
        "split_instances",
        lambda config, role: iter([SimpleNamespace(grid=("split", config, role))]),
    )
    expected = {
        ("default", "train"): [("split", ("config", "default", "/d"), "train")],
        ("default", "val"): [("split", ("config", "default", "/d"), "val")],
        ("paper_astar", "train"): [("sources", "paper_astar", "/d")],
        ("paper_astar", "val"): [("crops", "paper_astar", "/d", "val")],
        ("paper_pfaco", "train"): [("sources", "paper_pfaco", "/d")],
        ("paper_pfaco", "val"): [("crops", "paper_pfaco", "/d", "val")],
        ("plus", "train"): [("plus", "plus", "/d", 0, "--episodes", 1500)],
        ("plus", "val"): [("plus", "plus", "/d", 1, "--val-episodes", 150)],
        ("occupancy", "train"): [("plus", "occupancy", "/d", 0, "--episodes", 600)],
        ("occupancy", "val"): [],
        ("dynamic", "train"): [("scenes", 4)],
        ("dynamic", "val"): [],
        ("transpath", "train"): [("transpath", "/d", "train")],
        ("transpath", "val"): [("transpath", "/d", "val")],
    }
    for (model, role), maps in expected.items():
        assert model_maps(model, role, "/d", limit=4) == maps, (model, role)
    assert model_maps("dynamic", "train", "/d") == [("scenes", None)]


def test_limits_and_refusals(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(provenance, "_transpath", lambda d, role: iter(np.arange(5)))
    assert model_maps("transpath", "train", "/d") == [0, 1, 2, 3, 4]
    assert model_maps("transpath", "train", "/d", limit=2) == [0, 1]
    assert model_maps("transpath", "train", "/d", limit=0) == []
    with pytest.raises(ConfigError) as err:
        model_maps("nope", "train", "/d")
    assert str(err.value) == f"unknown model 'nope'; choose from {', '.join(MODELS)}"
    assert ", ".join(MODELS) == (
        "default, paper_astar, paper_pfaco, plus, occupancy, dynamic, transpath"
    )
    with pytest.raises(ConfigError) as err:
        model_maps("plus", "test", "/d")
    assert str(err.value) == "role must be 'train' or 'val', got 'test'"
