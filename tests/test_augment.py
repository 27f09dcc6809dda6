"""D4 augmentation: group structure, move remaps, and equivariance of observations and masks."""

from __future__ import annotations

import numpy as np
import pytest

from imipath.data.augment import (
    D4_SIZE,
    augment,
    augment_batch,
    inverse,
    move_permutation,
    transform_array,
    transform_cell,
    transform_masks,
    transform_moves,
    transform_shape,
)
from imipath.data.demonstrations import demonstration_samples, pack_masks, unpack_masks
from imipath.data.experts import AStarExpert
from imipath.errors import ConfigError
from imipath.grid.generators import FAMILIES
from imipath.grid.moves import MOVES
from imipath.grid.sampling import generate_instance
from imipath.observe.encode import ObservationEncoder, project_offset

ELEMENTS = list(range(D4_SIZE))


@pytest.mark.parametrize("g", ELEMENTS)
def test_cells_follow_arrays(g: int) -> None:
    a = np.arange(7 * 4).reshape(7, 4)
    t = transform_array(a, g)
    assert t.shape == transform_shape(a.shape, g)
    for r in range(7):
        for c in range(4):
            assert t[transform_cell((r, c), a.shape, g)] == a[r, c]
    back = transform_array(t, inverse(g))
    np.testing.assert_array_equal(back, a)


def test_group_has_eight_distinct_elements_and_acts_on_leading_axes() -> None:
    a = np.random.default_rng(0).random((2, 3, 5, 5))
    images = {transform_array(a, g).tobytes() for g in ELEMENTS}
    assert len(images) == D4_SIZE
    np.testing.assert_array_equal(transform_array(a, 1)[1, 2], np.rot90(a[1, 2]))
    with pytest.raises(ConfigError):
        transform_array(a, 8)


def test_move_permutations() -> None:
    perms = [move_permutation(g) for g in ELEMENTS]
    assert perms[0].tolist() == list(range(8))
    assert perms[1][0] == 6  # a quarter turn counter-clockwise takes N to W
    assert perms[4][2] == 6 and perms[4][0] == 0  # the left-right mirror swaps E and W, keeps N
    assert len({p.tobytes() for p in perms}) == D4_SIZE
    for g, perm in enumerate(perms):
        assert sorted(perm.tolist()) == list(range(8))
        for k in range(8):
            r, c = transform_cell((1 + MOVES[k, 0], 1 + MOVES[k, 1]), (3, 3), g)
            assert (r - 1, c - 1) == tuple(MOVES[perm[k]])
        assert transform_moves(transform_moves(np.arange(8), g), inverse(g)).tolist() == list(
            range(8)
        )


@pytest.mark.parametrize("g", ELEMENTS)
def test_masks_remap_bit_by_bit(g: int) -> None:
    flags = np.random.default_rng(g).random((40, 8)) < 0.5
    masks = pack_masks(flags)
    out = unpack_masks(transform_masks(masks, g))
    perm = move_permutation(g)
    np.testing.assert_array_equal(out[:, perm], flags)


@pytest.mark.parametrize("projection", ["polar", "clamp"])
def test_cue_projection_commutes_with_every_symmetry(projection: str) -> None:
    fov, reach = 11, 60
    side = 2 * reach + 1
    broken = []
    for g in ELEMENTS:
        for dr in range(-reach, reach + 1):
            for dc in range(-reach, reach + 1):
                tr, tc = transform_cell((reach + dr, reach + dc), (side, side), g)
                seen = project_offset(tr - reach, tc - reach, fov, projection)
                expect = transform_cell(project_offset(dr, dc, fov, projection), (fov, fov), g)
                if seen != expect:
                    broken.append((g, dr, dc))
    assert broken == []


def _instances():
    rng = np.random.default_rng(5)
    out = []
    for i, family in enumerate(FAMILIES):
        shape = (int(rng.integers(11, 30)), int(rng.integers(11, 30))) if i % 2 else 24
        out.append(generate_instance(family, shape, rng=rng, min_distance=8))
    return out


@pytest.mark.parametrize("corner_cutting", [False, True])
@pytest.mark.parametrize("projection", ["polar", "clamp"])
def test_reencoding_the_transformed_map_equals_the_transformed_samples(
    projection: str, corner_cutting: bool
) -> None:
    enc = ObservationEncoder(projection=projection)
    expert = AStarExpert(corner_cutting=corner_cutting)
    for inst in _instances():
        path = expert.trajectory(inst.grid, inst.start, inst.goal, rng=np.random.default_rng())
        assert path is not None
        base = demonstration_samples(inst.grid, path, encoder=enc, corner_cutting=corner_cutting)
        for g in ELEMENTS[1:]:
            grid_t = transform_array(inst.grid, g)
            path_t = [transform_cell(p, inst.grid.shape, g) for p in path]
            moved = demonstration_samples(
                grid_t, path_t, encoder=enc, corner_cutting=corner_cutting
            )
            obs, moves, masks = augment(base.obs, base.moves, base.masks, g)
            np.testing.assert_array_equal(moved.obs, obs)
            np.testing.assert_array_equal(moved.moves, moves)
            np.testing.assert_array_equal(moved.masks, masks)


def test_augment_batch_applies_the_drawn_element_per_sample() -> None:
    rng = np.random.default_rng(1)
    obs = rng.random((64, 4, 11, 11)).astype(np.float32)
    moves = rng.integers(8, size=64).astype(np.uint8)
    masks = rng.integers(256, size=64).astype(np.uint8)
    out_obs, out_moves, out_masks, elements = augment_batch(obs, moves, masks, rng=rng)
    assert len(set(elements.tolist())) == D4_SIZE
    for i in range(64):
        o, m, k = augment(obs[i], moves[i : i + 1], masks[i : i + 1], int(elements[i]))
        np.testing.assert_array_equal(out_obs[i], o)
        assert out_moves[i] == m[0] and out_masks[i] == k[0]
    assert out_moves.dtype == np.uint8 and out_obs.dtype == np.float32
