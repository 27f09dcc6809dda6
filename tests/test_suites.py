"""Benchmark suites: stored files vs a fresh build (golden), solvability, data suites."""

from __future__ import annotations

import shutil
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from imipath.errors import ConfigError, MapFormatError
from imipath.evaluation.builders import (
    build_generated_instance,
    build_generated_suite,
    load_suite,
)
from imipath.evaluation.suites import (
    EVAL_SEED_TAG,
    GENERATED_FAMILIES,
    SUITES,
    Suite,
    SuiteInstance,
    SuiteSpec,
    list_suites,
    read_stored_suite,
    suite_checksum,
    suite_spec,
    write_stored_suite,
)
from imipath.grid.moves import octile

STORED = [n for n, s in ((n, suite_spec(n)) for n in SUITES) if s.kind == "generated"]
DATA = [
    n for n, s in ((n, suite_spec(n)) for n in SUITES) if s.needs_data and n != "movingai_long"
]  # fmt: skip


def _check_solvable(suite: Suite, min_distance: float) -> None:
    for inst in suite.instances:
        assert not inst.grid[inst.start] and not inst.grid[inst.goal], inst.index
        # Without corner cutting a diagonal move needs both orthogonal cells free, so the
        # components are the 4-connected ones (ndimage's default structure).
        labels, _ = ndimage.label(~inst.grid)
        assert labels[inst.start] == labels[inst.goal] > 0, inst.index
        assert inst.start != inst.goal
        assert octile(inst.start, inst.goal) >= min_distance - 1e-9, inst.index


def test_catalogue_names_every_scale() -> None:
    names = list_suites()
    for n in ("fov", "small", "medium", "medium_large", "large", "x64", "x128"):
        assert n in names and not suite_spec(n).needs_data
    for n in ("movingai32", "movingai64", "movingai256", "movingai_long", "mp_test", "authors10"):
        assert n in names and suite_spec(n).needs_data
    assert len({s.index for s in (suite_spec(n) for n in SUITES)}) == len(SUITES)  # distinct seeds


def test_unknown_suite_says_which_need_data() -> None:
    with pytest.raises(ConfigError, match=r"shared/data.*movingai32"):
        load_suite("nope")


def test_data_suite_without_folder_is_a_config_error(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="data folder"):
        load_suite("mp_test", data_dir=tmp_path / "absent")


@pytest.mark.parametrize("name", STORED)
def test_stored_suite_matches_fresh_build(name: str) -> None:
    stored = load_suite(name)
    fresh = build_generated_suite(suite_spec(name))
    assert stored.checksum == fresh.checksum == suite_checksum(stored.instances)
    assert stored.version == suite_spec(name).version
    assert len(stored) == 100
    for a, b in zip(stored.instances, fresh.instances, strict=True):
        assert np.array_equal(a.grid, b.grid)
        assert (a.start, a.goal, a.seed, a.family) == (b.start, b.goal, b.seed, b.family)
    assert stored.params["seed"] == [EVAL_SEED_TAG, suite_spec(name).index]


@pytest.mark.parametrize("name", STORED)
def test_stored_suite_instances_are_solvable_and_mixed(name: str) -> None:
    suite = load_suite(name)
    spec = suite_spec(name)
    assert {inst.grid.shape for inst in suite.instances} == {(spec.size, spec.size)}
    _check_solvable(suite, spec.min_distance)
    assert Counter(inst.family for inst in suite.instances) == dict.fromkeys(GENERATED_FAMILIES, 10)
    assert len({inst.seed for inst in suite.instances}) == 100
    assert [inst.index for inst in suite.instances] == list(range(100))


def test_instance_does_not_depend_on_suite_size() -> None:
    spec = suite_spec("medium")
    alone = build_generated_instance(spec, 37)
    whole = load_suite("medium").instances[37]
    assert np.array_equal(alone.grid, whole.grid)
    assert (alone.start, alone.goal, alone.seed) == (whole.start, whole.goal, whole.seed)


def test_head_keeps_identity() -> None:
    suite = load_suite("small")
    head = suite.head(5)
    assert len(head) == 5 and head.limit == 5
    assert head.checksum == suite.checksum and head.name == suite.name
    assert head.instances == suite.instances[:5]
    with pytest.raises(ConfigError):
        suite.head(0)


def test_damaged_file_fails_checksum(tmp_path: Path) -> None:
    suite = load_suite("fov")
    write_stored_suite(suite, tmp_path)
    assert read_stored_suite("fov", tmp_path).checksum == suite.checksum
    data = dict(np.load(tmp_path / "fov.npz"))
    data["grids"] = data["grids"].copy()
    data["grids"][3, 0] ^= 0xFF
    np.savez_compressed(tmp_path / "fov.npz", **data)
    with pytest.raises(MapFormatError, match="checksum"):
        read_stored_suite("fov", tmp_path)
    shutil.rmtree(tmp_path)
    with pytest.raises(MapFormatError, match="build_suites"):
        read_stored_suite("fov", tmp_path)


@pytest.mark.parametrize("name", DATA)
def test_data_suites_build_deterministically(name: str, shared_data: Path) -> None:
    suite = load_suite(name, data_dir=shared_data)
    again = load_suite(name, data_dir=shared_data)
    assert len(suite) == 100 and suite.checksum == again.checksum
    _check_solvable(suite, suite_spec(name).min_distance)
    families = Counter(inst.family for inst in suite.instances)
    if name.startswith("movingai"):
        size = suite_spec(name).size
        # spread over maps; the 256 city suite has only Boston (Berlin is the training city)
        assert len(families) >= 2 or set(families) == {"Boston_2_256"}
        assert max(families.values()) - min(families.values()) <= 1
        assert all(max(inst.grid.shape) == size for inst in suite.instances)
        assert all(inst.optimal is not None and inst.optimal > 0 for inst in suite.instances)
    elif name.startswith("paper_"):  # family = the map group (tests/test_paper_data.py)
        assert len(families) == 17 and max(families.values()) - min(families.values()) <= 1
    else:
        assert len(families) == 100  # 100 distinct maps
    if name == "mp_test":
        fams = Counter(f.split("/")[0] for f in families)
        assert len(fams) == 8 and max(fams.values()) - min(fams.values()) <= 1


def test_long_queries_are_the_top_rows_of_every_large_map(shared_data: Path) -> None:
    from imipath.grid.scenarios import read_scen
    from imipath.planners.astar import AStarGlobal

    suite = load_suite("movingai_long", data_dir=shared_data)
    assert suite.checksum == load_suite("movingai_long", data_dir=shared_data).checksum
    families = Counter(inst.family for inst in suite.instances)
    assert families == {"AR0011SR": 20, "Boston_2_256": 20, "maze512-32-9": 20}  # no Berlin
    _check_solvable(suite, 0.0)
    for name in families:
        rows = [
            sc.optimal
            for sc in read_scen(next((shared_data / "movingai").glob(f"{name}*.scen")))
            if not sc.is_unreachable and sc.start != sc.goal
        ]
        picked = sorted((i.optimal for i in suite.instances if i.family == name), reverse=True)
        assert picked == sorted(rows, reverse=True)[:20]  # the 20 longest rows of the map
    first = suite.instances[2]  # one maze512 row: its optimum is A*_Global's length
    assert first.family == "maze512-32-9" and first.optimal is not None
    length = AStarGlobal().plan(first.grid, first.start, first.goal).length
    assert length == pytest.approx(first.optimal, rel=1e-5)


def toy_suite(spec: SuiteSpec, data_dir: object) -> Suite:
    """A custom suite's builder: two queries on one empty map (registered by the test below)."""
    del data_dir
    grid = np.zeros((spec.size, spec.size), dtype=bool)
    grid.setflags(write=False)
    instances = tuple(
        SuiteInstance(index=i, grid=grid, start=(0, 0), goal=(i + 3, 5), seed=i, family="empty")
        for i in range(2)
    )
    return Suite(name=spec.name, version=spec.version, checksum=suite_checksum(instances),
                 instances=instances)  # fmt: skip


def test_a_registered_custom_suite_loads_and_benches(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    from functools import partial

    from imipath.evaluation.builders import load_suite
    from imipath.evaluation.runner import run_bench

    monkeypatch.setattr(SUITES, "_entries", dict(SUITES._entries))  # undone after the test
    fields = {"index": 99, "kind": "custom", "size": 8, "min_distance": 0.0}
    SUITES.register(
        "toy", partial(SuiteSpec, name="toy", builder="test_suites:toy_suite", **fields)
    )
    assert "toy" in list_suites() and not suite_spec("toy").needs_data
    suite = load_suite("toy")
    assert len(suite) == 2 and suite.instances[1].goal == (4, 5)
    summary = run_bench("toy", ["astar_global"], out_dir=tmp_path / "b")
    assert summary.rows[0].sr_pct == 100.0
