"""Content keys, content splits and the window index (imipath.data.holdout), against brute force."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.lib.stride_tricks import sliding_window_view

from imipath.data.generate import GenerateConfig, draw_instance, training_families
from imipath.data.holdout import (
    HELDOUT_FAMILIES,
    WindowIndex,
    check_trainable,
    content_split,
    generate_in_split,
    map_key,
    window_hashes,
)
from imipath.errors import ConfigError, QueryError


def _brute_force(maps: list[np.ndarray], grid: np.ndarray) -> bool:
    s = grid.shape[0]
    return any(
        (sliding_window_view(m, (s, s)) == grid).all(axis=(2, 3)).any()
        for m in maps
        if min(m.shape) >= s
    )


def test_map_key_is_the_content_and_the_shape() -> None:
    a = np.zeros((4, 6), dtype=bool)
    assert map_key(a) == map_key(a.copy()) != map_key(np.zeros((6, 4), dtype=bool))
    b = a.copy()
    b[3, 5] = True
    assert map_key(a) != map_key(b)
    with pytest.raises(ConfigError, match="2-D"):
        map_key(np.zeros(5, dtype=bool))


def test_content_split_depends_on_the_content_only() -> None:
    rng = np.random.default_rng(0)
    grids = [rng.random((12, 12)) < 0.3 for _ in range(2000)]
    splits = [content_split(map_key(g)) for g in grids]
    assert splits == [content_split(map_key(g.copy())) for g in grids]
    share = {s: splits.count(s) / len(splits) for s in ("train", "val", "test")}
    assert 0.85 < share["train"] < 0.95 and 0.03 < share["val"] < 0.08
    assert 0.03 < share["test"] < 0.08


@pytest.mark.parametrize("side", [1, 3, 5])
def test_window_index_agrees_with_brute_force(side: int) -> None:
    rng = np.random.default_rng(side)
    maps = [rng.random((9, 13)) < 0.25 for _ in range(15)] + [rng.random((4, 4)) < 0.5]
    index = WindowIndex(maps, side)
    for _ in range(150):  # windows of the maps: always found, at an equal window
        m = int(rng.integers(15))
        r, c = int(rng.integers(9 - side + 1)), int(rng.integers(13 - side + 1))
        grid = maps[m][r : r + side, c : c + side]
        where = index.find(grid)
        assert where is not None
        k, r2, c2 = where
        assert np.array_equal(maps[k][r2 : r2 + side, c2 : c2 + side], grid)
    for _ in range(150):  # random grids: found exactly when brute force finds them
        grid = rng.random((side, side)) < 0.25
        assert (index.find(grid) is not None) == _brute_force(maps, grid)
    assert index.find(np.zeros((side + 1, side + 1), dtype=bool)) is None


def test_rotated_and_reflected_windows_are_found_with_dihedral() -> None:
    """Every one of the 8 transforms of a window of a map is found with ``dihedral=True``; a
    transformed window that equals no window as it stands is found only then."""
    from imipath.data.augment import transform_array

    rng = np.random.default_rng(7)
    maps = [rng.random((12, 15)) < 0.3 for _ in range(6)]
    index = WindowIndex(maps, 5)
    window = maps[4][3:8, 6:11]
    plain_misses = 0
    for g in range(8):
        turned = transform_array(window, g)
        where = index.find(turned, dihedral=True)
        assert where is not None
        k, r, c = where
        found = maps[k][r : r + 5, c : c + 5]
        assert any(np.array_equal(transform_array(found, h), turned) for h in range(8))
        plain_misses += index.find(turned) is None
    assert plain_misses >= 6  # a random 5x5 window rarely equals its own transforms


def test_content_index_holds_maps_and_windows_up_to_d4() -> None:
    from imipath.data.augment import transform_array
    from imipath.data.holdout import ContentIndex, dihedral_key

    rng = np.random.default_rng(8)
    maps = [rng.random((10, 10)) < 0.3 for _ in range(4)] + [rng.random((70, 9)) < 0.3]
    index = ContentIndex(maps)
    assert index.holds(transform_array(maps[1], 5))  # a reflected map
    assert index.holds(transform_array(maps[2][2:8, 1:7], 3))  # a rotated window
    assert index.holds(maps[4].T)  # a non-square map, turned: equal maps are still compared
    assert index.holds(rng.random((6, 6)) < 0.3) is False
    assert index.holds(rng.random((6, 8)) < 0.3) is None  # windows are square only
    key = dihedral_key(maps[0])
    assert all(dihedral_key(transform_array(maps[0], g)) == key for g in range(8))
    assert dihedral_key(maps[1]) != key


def test_window_hashes_of_equal_windows_are_equal() -> None:
    rng = np.random.default_rng(1)
    a = rng.random((1, 20, 20)) < 0.4
    b = np.zeros((1, 30, 30), dtype=bool)
    b[0, 7:27, 3:23] = a[0]
    ha, hb = window_hashes(a, 20), window_hashes(b, 20)
    assert ha[0, 0, 0] == hb[0, 7, 3]
    with pytest.raises(ConfigError, match="window side"):
        window_hashes(a, 21)


@pytest.mark.parametrize("split", ["train", "val", "test"])
def test_generate_in_split_draws_maps_of_the_split(split: str) -> None:
    rng = np.random.default_rng(5)
    for _ in range(5):
        inst = generate_in_split("forest", 15, split, rng=rng, min_distance=5)
        assert content_split(map_key(inst.grid)) == split


def test_held_out_families_are_refused_for_training() -> None:
    assert not set(HELDOUT_FAMILIES) & set(training_families())
    assert GenerateConfig(samples=10).families == training_families()
    with pytest.raises(ConfigError, match="held out of training"):
        check_trainable(["forest", "shifting_gaps"])
    with pytest.raises(ConfigError, match="alternating_gaps: held out"):
        GenerateConfig(samples=10, families=("alternating_gaps",))


def test_procedural_training_maps_are_train_maps_by_content() -> None:
    config = GenerateConfig(samples=100, sizes=(11, 14))
    for split in ("train", "val"):
        for j in range(30):
            inst, _ = draw_instance(config, split, 0, j)
            assert content_split(map_key(inst.grid)) == split


def test_transpath_samples_come_from_training_content() -> None:
    from imipath.data import transpath
    from imipath.data.sources import HELDOUT_GROUPS

    assert training_families() == transpath.FAMILIES
    held_out = set(HELDOUT_FAMILIES) | set(HELDOUT_GROUPS)
    for split in ("train", "val"):
        for i in range(40):
            rng = np.random.default_rng([transpath.DATA_SEED_TAG, 0, i])
            try:
                grid, _, _, source = transpath.draw_sample(rng, split, None)
            except QueryError:  # no query placed on this map: the dataset draws again
                continue
            family, side = source.split("/")
            assert family not in held_out
            n = int(side)
            assert content_split(map_key(grid[:n, :n])) == split
