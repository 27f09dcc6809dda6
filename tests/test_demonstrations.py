"""Expert demonstrations -> samples: observations, labels, optimal-move masks, seeds, splits."""

from __future__ import annotations

import numpy as np
import pytest

from imipath.data.demonstrations import (
    TARGETS,
    cost_to_go,
    demonstration_samples,
    optimal_move_masks,
    pack_masks,
    replay,
    targets,
    trajectory_moves,
    unpack_masks,
)
from imipath.data.experts import AStarExpert, available_experts, make_expert
from imipath.data.generate import (
    SPLITS,
    TRAIN_SEED_TAG,
    GenerateConfig,
    build_shard,
    decode_map_id,
    draw_instance,
    map_id,
    map_seed,
)
from imipath.errors import ConfigError, PathError
from imipath.grid.formats import parse_ascii
from imipath.grid.generators import FAMILIES
from imipath.grid.moves import MOVE_COST, MOVES
from imipath.grid.paths import path_length
from imipath.grid.sampling import generate_instance
from imipath.observe.encode import CH_GOAL, CH_HISTORY, CH_OBSTACLE, CH_START, ObservationEncoder
from imipath.observe.window import crop_window
from imipath.search.dijkstra import optimal_moves

ENC = ObservationEncoder()
ROOM = parse_ascii(
    """
............
....####....
.......#....
.......#....
..#....#....
..#.........
............
"""
)


def _instances(n_per_family: int = 2, seed: int = 7) -> list:
    rng = np.random.default_rng(seed)
    out = []
    for family in FAMILIES:
        for _ in range(n_per_family):
            side = int(rng.integers(11, 36))
            out.append(generate_instance(family, side, rng=rng, min_distance=side / 3))
    return out


def _expert_path(inst) -> list:
    path = AStarExpert().trajectory(inst.grid, inst.start, inst.goal, rng=np.random.default_rng())
    assert path is not None
    return path


def test_samples_shapes_dtypes_and_labels_replay_the_trajectory() -> None:
    path = AStarExpert().trajectory(ROOM, (6, 0), (0, 11), rng=np.random.default_rng(0))
    assert path is not None and path[0] == (6, 0) and path[-1] == (0, 11)
    s = demonstration_samples(ROOM, path, encoder=ENC)
    n = len(path) - 1
    assert s.obs.shape == (n, 4, 11, 11) and s.obs.dtype == np.float32
    assert s.moves.shape == (n,) and s.moves.dtype == np.uint8
    assert s.masks.shape == (n,) and s.masks.dtype == np.uint8
    assert s.steps.tolist() == list(range(n))
    np.testing.assert_array_equal(replay(path[0], s.moves), np.array(path))
    assert path_length(path) == pytest.approx(MOVE_COST[s.moves].sum())
    cut = demonstration_samples(ROOM, path, encoder=ENC, limit=3)
    assert len(cut) == 3
    np.testing.assert_array_equal(cut.obs, s.obs[:3])


@pytest.mark.parametrize("inst", _instances(1, seed=3), ids=lambda i: i.family)
def test_observation_is_what_the_online_agent_sees(inst) -> None:
    path = _expert_path(inst)
    s = demonstration_samples(inst.grid, path, encoder=ENC)
    for k in (0, len(path) // 2, len(path) - 2):
        cell = path[k]
        expect = ENC.encode(
            crop_window(inst.grid, cell, 11), cell, inst.start, inst.goal, path[: k + 1]
        )
        np.testing.assert_array_equal(s.obs[k], expect)
        obs = s.obs[k]
        np.testing.assert_array_equal(obs[CH_OBSTACLE], crop_window(inst.grid, cell, 11))
        assert obs[CH_START].sum() == 1 and obs[CH_GOAL].sum() == 1
        assert obs[CH_HISTORY, 5, 5] == 1.0  # the current cell, weight gamma**0, no revisits
        if k > 0:
            dr, dc = path[k - 1][0] - cell[0], path[k - 1][1] - cell[1]
            assert obs[CH_HISTORY, 5 + dr, 5 + dc] == pytest.approx(0.9)
        seen = [
            0.9 ** (k - i)
            for i, p in enumerate(path[: k + 1])
            if max(abs(p[0] - cell[0]), abs(p[1] - cell[1])) <= 5
        ]
        assert obs[CH_HISTORY].sum() == pytest.approx(sum(seen), rel=1e-5)


def test_masks_match_the_dijkstra_oracle_and_contain_the_astar_move() -> None:
    for corner_cutting in (False, True):
        for inst in _instances(2, seed=11):
            expert = AStarExpert(corner_cutting=corner_cutting)
            path = expert.trajectory(inst.grid, inst.start, inst.goal, rng=np.random.default_rng())
            assert path is not None
            field = cost_to_go(inst.grid, inst.goal, corner_cutting=corner_cutting)
            s = demonstration_samples(
                inst.grid, path, encoder=ENC, field=field, corner_cutting=corner_cutting
            )
            flags = unpack_masks(s.masks)
            assert flags[np.arange(len(s)), s.moves].all(), "an A* step is not optimal"
            for k, cell in enumerate(path[:-1]):
                oracle = optimal_moves(inst.grid, field, cell, corner_cutting=corner_cutting)
                np.testing.assert_array_equal(flags[k], oracle)


def test_masks_on_a_hand_checked_map() -> None:
    grid = parse_ascii(
        """
...
.#.
...
"""
    )
    field = cost_to_go(grid, (2, 2))
    cells = np.array([[0, 0], [0, 1], [2, 2], [1, 0]])
    flags = unpack_masks(optimal_move_masks(grid, field, cells))
    # From (0, 0) both E and S lead round the block at equal cost; the diagonals are blocked.
    assert np.flatnonzero(flags[0]).tolist() == [2, 4]
    assert np.flatnonzero(flags[1]).tolist() == [2]  # SE would cut the blocked corner
    assert not flags[2].any()  # the goal
    assert np.flatnonzero(flags[3]).tolist() == [4]


def test_targets_onehot_and_soft() -> None:
    moves = np.array([2, 4, 0], dtype=np.uint8)
    masks = pack_masks(
        np.array([[0, 0, 1, 0, 1, 0, 0, 0], [0] * 8, [1, 1, 1, 0, 0, 0, 0, 1]], bool)
    )
    soft = targets(moves, masks, "soft")
    np.testing.assert_allclose(soft.sum(axis=1), 1.0)
    np.testing.assert_allclose(soft[0], [0, 0, 0.5, 0, 0.5, 0, 0, 0])
    np.testing.assert_allclose(soft[1], np.eye(8)[4])  # empty mask: one-hot fallback
    np.testing.assert_allclose(soft[2, [0, 1, 2, 7]], 0.25)
    np.testing.assert_array_equal(
        targets(moves, masks, "onehot"), np.eye(8, dtype=np.float32)[moves]
    )
    assert TARGETS == ("onehot", "soft")
    with pytest.raises(ConfigError):
        targets(moves, masks, "uniform")


def test_mask_bits_round_trip() -> None:
    flags = np.random.default_rng(0).random((50, 8)) < 0.4
    np.testing.assert_array_equal(unpack_masks(pack_masks(flags)), flags)
    assert pack_masks(np.eye(8, dtype=bool)).tolist() == [1 << k for k in range(8)]


def test_trajectory_moves_rejects_jumps_and_stays() -> None:
    assert trajectory_moves([(0, 0), (0, 1), (1, 2)]).tolist() == [2, 3]
    np.testing.assert_array_equal(
        MOVES[trajectory_moves([(3, 3), (2, 3), (2, 2)])], [[-1, 0], [0, -1]]
    )
    with pytest.raises(PathError):
        trajectory_moves([(0, 0), (0, 2)])
    with pytest.raises(PathError):
        trajectory_moves([(0, 0), (0, 0)])


def test_expert_registry() -> None:
    assert "astar" in available_experts()
    assert make_expert("astar").name == "astar"
    with pytest.raises(
        ConfigError, match="unknown expert 'pfaco_missing'; choose one of: as, astar, pfaco"
    ):
        make_expert("pfaco_missing")
    with pytest.raises(ConfigError, match="expert 'astar' has no option budget"):
        make_expert("astar@budget=light")


def test_seed_rule_avoids_evaluation_seeds_and_separates_splits() -> None:
    from imipath.evaluation.suites import EVAL_SEED_TAG

    cfg = GenerateConfig(samples=100)
    seeds = {
        (split, s, j): map_seed(cfg, split, s, j)
        for split in SPLITS
        for s in range(3)
        for j in range(5)
    }
    assert all(seq.entropy[0] == TRAIN_SEED_TAG != EVAL_SEED_TAG for seq in seeds.values())
    states = {tuple(seq.generate_state(4)) for seq in seeds.values()}
    assert len(states) == len(seeds)  # every map has its own stream
    for key in [(0, 0, 0), (2, 3, 17), (1, 1048575, 16777215)]:
        assert decode_map_id(map_id(*key)) == key


def test_instances_are_reproducible_and_mix_families_and_sizes() -> None:
    cfg = GenerateConfig(samples=100, sizes=(12, 30))
    a, _ = draw_instance(cfg, "train", 2, 5)
    b, _ = draw_instance(cfg, "train", 2, 5)
    np.testing.assert_array_equal(a.grid, b.grid)
    assert (a.start, a.goal) == (b.start, b.goal)
    drawn = [draw_instance(cfg, "train", 0, j)[0] for j in range(20)]
    assert [d.family for d in drawn[: len(cfg.families)]] == list(cfg.families)
    sides = {d.shape[0] for d in drawn}
    assert len(sides) > 5 and min(sides) >= 12 and max(sides) <= 30


def test_shard_is_deterministic_and_splits_share_no_map() -> None:
    cfg = GenerateConfig(samples=1200, shard_size=500, val_fraction=0.25, sizes=(20, 30))
    a, stats = build_shard(cfg, "train", 0)
    b, _ = build_shard(cfg, "train", 0)
    for name in ("bits", "history", "moves", "masks", "steps", "map_ids", "maps"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert len(a) == 500 and stats["expert_optimal"] == 500
    assert sum(stats["samples_per_family"].values()) == 500
    val, _ = build_shard(cfg, "val", 0)
    assert len(val) == cfg.split_samples()["val"] == 300
    assert {decode_map_id(m)[0] for m in val.map_ids} == {1}
    assert not set(val.map_ids.tolist()) & set(a.map_ids.tolist())
    train_grids = {
        draw_instance(cfg, "train", 0, decode_map_id(m)[2])[0].grid.tobytes() for m in a.maps[:, 0]
    }
    val_grids = {
        draw_instance(cfg, "val", 0, decode_map_id(m)[2])[0].grid.tobytes() for m in val.maps[:, 0]
    }
    assert not train_grids & val_grids
