"""The content check of every suite against every training source (docs/data.md).

Whole maps: no benchmark map equals a map that training can draw. Windows: no paper-suite grid of
side 20 or more is a window of a training map; the 11x11 and 15x15 suites keep the windows that
recur naturally and list them in ``params["seen"]``. Seconds per suite (hashing).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from numpy.lib.stride_tricks import sliding_window_view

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
    assert sum(r.instances for r in rows) == len(load_suite(name, data_dir=shared_data))
    assert [r.family for r in rows if r.equal_map] == []


def _scanned_windows(maps: list[np.ndarray], grids: list[np.ndarray], side: int) -> list[int]:
    """The positions of ``grids`` that equal a ``side x side`` window of ``maps``, by direct
    comparison of every window's cells (no hashing: independent of the index)."""
    packed = np.packbits(np.stack(grids).reshape(len(grids), -1), axis=1)
    targets = np.ascontiguousarray(packed).view(f"V{packed.shape[1]}").ravel()
    found = np.zeros(len(grids), dtype=bool)
    by_shape: dict[tuple[int, ...], list[np.ndarray]] = {}
    for m in maps:
        if min(m.shape) >= side:
            by_shape.setdefault(m.shape, []).append(m)
    for group in by_shape.values():
        for lo in range(0, len(group), 64):
            stack = np.stack(group[lo : lo + 64])
            cells = sliding_window_view(stack, (side, side), axis=(1, 2)).reshape(-1, side * side)
            rows = np.ascontiguousarray(np.packbits(cells, axis=1))
            found |= np.isin(targets, rows.view(f"V{rows.shape[1]}").ravel())
    return np.flatnonzero(found).tolist()


@pytest.mark.parametrize("name", ["paper_fov", "paper_medium"])
def test_seen_windows_agree_with_a_scan_of_every_window(name: str, shared_data: Path) -> None:
    """The windows a suite lists as seen are those a direct scan of every window of every
    training map finds (at 11, where 86 are kept, and at 20, where none may be; a scan takes
    seconds per suite, so the other sides trust the index, checked against brute force in
    ``test_holdout.py``)."""
    suite = load_suite(name, data_dir=shared_data)
    maps = [m.grid for m in training_maps(str(shared_data))]
    grids = [inst.grid for inst in suite.instances]
    scanned = _scanned_windows(maps, grids, suite_spec(name).size)
    assert [suite.instances[i].index for i in scanned] == suite.params["seen"]
    assert (scanned == []) == (suite_spec(name).size >= HOLDOUT_MIN_SIDE)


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


def test_scene_suites_lie_outside_the_dynamic_training_scenes(shared_data: Path) -> None:
    """No scene suite's map lies inside (equal to, or a window of, rotated or reflected) the
    shipped ``dynamic`` model's first training scenes, rebuilt from its record (a space-time
    search per scene: a sample; ``benchmarks/model_leakage.py`` counts more). The same index
    finds a rotated window of one of those scenes."""
    from imipath.data.augment import transform_array
    from imipath.data.holdout import ContentIndex
    from imipath.evaluation.provenance import model_maps

    scenes = model_maps("dynamic", "train", shared_data, limit=8)
    index = ContentIndex(scenes)
    for name in (n for n in list_suites() if suite_spec(n).kind == "dynamic"):
        for inst in load_suite(name).instances:
            assert index.holds(inst.grid) is False, name
    assert index.holds(transform_array(scenes[5][4:15, 9:20], 1))
