"""The content check of every suite against every training source (docs/data.md).

Whole maps: no benchmark map equals a map that training can draw. Windows: no paper-suite grid of
side 20 or more is a window of a training map; the 11x11 and 15x15 suites keep the windows that
recur naturally and list them in ``params["seen"]``. Seconds per suite (hashing).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from imipath.data.holdout import content_split, keys_of, map_key
from imipath.data.sources import (
    DATASET_GROUPS,
    HELDOUT_GROUPS,
    TRAINING_GROUPS,
    content_keys,
    dataset_maps,
    train_windows,
    training_maps,
)
from imipath.evaluation.builders import HOLDOUT_MIN_SIDE, load_suite
from imipath.evaluation.leakage import is_heldout, suite_leakage
from imipath.evaluation.suites import list_suites, suite_spec

STATIC_SUITES = [n for n in list_suites() if suite_spec(n).kind not in ("custom", "dynamic")]
PAPER_SUITES = [n for n in STATIC_SUITES if suite_spec(n).kind == "paper"]


def test_no_kept_map_equals_a_map_of_a_later_split(shared_data: Path) -> None:
    root = str(shared_data)
    test, val = content_keys(root, "test"), content_keys(root, "val")
    train_kept = keys_of(m.grid for m in training_maps(root))
    maps = dataset_maps(root, "val")
    val_kept = keys_of(maps.get(g, i).grid for g in DATASET_GROUPS for i in range(maps.count(g)))
    assert not train_kept & (val | test)
    assert not val_kept & test
    assert len(train_kept) > 5000 and len(val_kept) > 700


def test_the_held_out_groups_never_train(shared_data: Path) -> None:
    assert set(TRAINING_GROUPS) | set(HELDOUT_GROUPS) == set(DATASET_GROUPS)
    assert not set(TRAINING_GROUPS) & set(HELDOUT_GROUPS)
    names = {m.name.split("/")[1] for m in training_maps(str(shared_data))[::97]}
    assert not names & {"alternating_gaps", "shifting_gaps", "single_bugtrap"}


@pytest.mark.parametrize("name", STATIC_SUITES)
def test_no_suite_map_equals_a_training_map(name: str, shared_data: Path) -> None:
    rows = suite_leakage(name, shared_data)
    assert sum(r.instances for r in rows) == 100
    assert [r.family for r in rows if r.equal_map] == []


@pytest.mark.parametrize("name", PAPER_SUITES)
def test_paper_suites_hold_no_training_window_from_side_20(name: str, shared_data: Path) -> None:
    suite = load_suite(name, data_dir=shared_data)
    side = suite_spec(name).size
    index = train_windows(str(shared_data), side)
    seen = [inst.index for inst in suite.instances if inst.grid in index]
    assert seen == suite.params["seen"]
    if side >= HOLDOUT_MIN_SIDE:
        assert seen == []
    else:  # small windows recur naturally; reported, never hidden
        print(f"{name}: {len(seen)} of 100 grids are windows of training maps")
        assert len(seen) < 100


def test_generated_suite_maps_are_test_maps(shared_data: Path) -> None:
    for name in (n for n in STATIC_SUITES if suite_spec(n).kind == "generated"):
        for inst in load_suite(name).instances:
            assert is_heldout(inst.family) or content_split(map_key(inst.grid)) == "test"


def test_a_leaked_grid_is_caught(shared_data: Path) -> None:
    """The check can fail: every window cut from a training map is found."""
    maps = training_maps(str(shared_data))
    index = train_windows(str(shared_data), 20)
    for k in (10, 2000, len(maps) - 1):
        window = np.ascontiguousarray(maps[k].grid[5:25, 7:27])
        assert window in index


def test_scene_suites_share_no_map_shape_with_the_dynamic_training_scenes() -> None:
    """The shipped ``dynamic`` model trained on square scenes of one side; a scene suite's map of
    another shape cannot equal one of them."""
    from imipath.files import read_json
    from imipath.model.shipped import pretrained_folder

    trained = read_json(pretrained_folder() / "dynamic.json")["data"]["size"]
    for name in (n for n in list_suites() if suite_spec(n).kind == "dynamic"):
        shapes = {inst.grid.shape for inst in load_suite(name).instances}
        assert (trained, trained) not in shapes, name
