"""Tests of connected components, query sampling and instances (imipath.grid.sampling)."""

from __future__ import annotations

import dataclasses
import hashlib
from collections import deque

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from imipath.errors import ConfigError, QueryError
from imipath.grid.core import Cell, move_allowed
from imipath.grid.generators import FAMILIES
from imipath.grid.moves import MOVES, NUM_MOVES, octile
from imipath.grid.sampling import (
    Instance,
    connected_components,
    generate_instance,
    instance_rngs,
    sample_query,
)

# (sha256 of np.packbits(grid), start, goal) of generate_instance(family, size,
# rng=np.random.default_rng(0)). Regenerate only on a deliberate change, after looking at them.
INSTANCE_GOLDEN: dict[tuple[str, int], tuple[str, Cell, Cell]] = {
    ("alternating_gaps", 11): (
        "2104131c63120918ed8f0603c1ef00a3f4903f162c3111135dc36b19bb49c7f4",
        (5, 3),
        (2, 9),
    ),
    ("alternating_gaps", 30): (
        "48584e8c8d2e0b336ec19265d8f3b400443767ac3da7883e6ea96b4742663748",
        (14, 29),
        (7, 24),
    ),
    ("alternating_gaps", 64): (
        "293f3929ca62a621e2dfe6cbfc82b6cda985d0755f803475b214faa7938a128f",
        (31, 62),
        (16, 33),
    ),
    ("shifting_gaps", 11): (
        "be02c9ebae2589fade2dadb22cea199e1fa54a37686eea1a8d4131e520cd6e8e",
        (5, 9),
        (3, 0),
    ),
    ("shifting_gaps", 30): (
        "49a6237dd9c634fb1fa34eb153aae37cfe3ba319aedf1498db40758e25fc2fff",
        (15, 23),
        (8, 6),
    ),
    ("shifting_gaps", 64): (
        "1c8539fe993aa126ecde9d0db7331e5dd6ba0c552403721eca7ccba493fa4712",
        (33, 25),
        (17, 47),
    ),
    ("single_bugtrap", 11): (
        "da36ad6cfc87ec0e6aa640186e935e7ac0d22d6fed45919811f5607fea1c5ed8",
        (0, 5),
        (2, 6),
    ),
    ("single_bugtrap", 30): (
        "69b46abe1bfe7f0d40e5a2d19e3c16498fa31306b0301030f177dbdaaf207f64",
        (0, 13),
        (6, 3),
    ),
    ("single_bugtrap", 64): (
        "93e726ffe52e14942b4f654a31f03bdc5640355a6dae7b44b72b96025a9a354e",
        (0, 63),
        (12, 45),
    ),
    ("multiple_bugtraps", 11): (
        "4bd932378fab53f6fe28f131ddc0019fe7ce400fe649e7330e440fbbf50d9a3b",
        (0, 2),
        (3, 6),
    ),
    ("multiple_bugtraps", 30): (
        "934f79369829380b4b3bd17f74a23e58ecd46b9f487667e10626bb7ac2ade1db",
        (0, 18),
        (16, 1),
    ),
    ("multiple_bugtraps", 64): (
        "165786159bcfd4108c2a48a8c2c8d264010ef13943ff83aac527c0e949316a3f",
        (1, 19),
        (34, 7),
    ),
    ("forest", 11): (
        "85ba3041af7b2edb46e9f9344e7216978660782b90647a1eb06033e761cfb0e5",
        (9, 2),
        (10, 9),
    ),
    ("forest", 30): (
        "dc134afbb64589c5871be0a42757f4534e8a91e4dce7eab5aa0d598740770aff",
        (29, 11),
        (11, 19),
    ),
    ("forest", 64): (
        "53e666fe5503277da6f84aded80291663b588445f6d4fc8689bbc9fe32c56046",
        (42, 31),
        (63, 51),
    ),
    ("bugtrap_forest", 11): (
        "4582abe9bd773d60e3c27b08567d5dd7075b4b240aea1b533c324db8674e0905",
        (0, 5),
        (1, 4),
    ),
    ("bugtrap_forest", 30): (
        "30c4644fbda66de3a585e87571ae6d1d66e9591139cc48228bea05df258c5c9d",
        (0, 14),
        (8, 21),
    ),
    ("bugtrap_forest", 64): (
        "771b242031e0b52f3dd629b14e7e074669d6f0b43b47b5afd4f379d449b7c031",
        (0, 60),
        (34, 40),
    ),
    ("gaps_and_forest", 11): (
        "0c0f18fad1e436f33639a6c5e790fefd22e746b0526d33c8680b75ad671f9c57",
        (3, 6),
        (8, 10),
    ),
    ("gaps_and_forest", 30): (
        "ea96cd52bef571bcfb46a3e27a76b6b360ae3777130833869d1ca1b90d4fe71a",
        (28, 11),
        (19, 0),
    ),
    ("gaps_and_forest", 64): (
        "3c72948f8fa779669ab797f400e81f8e28d79cd5c3e1b4ccd848e5bc9bb9f020",
        (18, 56),
        (48, 1),
    ),
    ("mazes", 11): (
        "b3d1fa19d6a43b7680f3d4223208e8a8bec6cd6cda67d3c76f33c329217c2393",
        (5, 8),
        (3, 9),
    ),
    ("mazes", 30): (
        "3fe07821227627b9cd39d13be93cb2a26ce9bd50059421717653eed9b90a2d4a",
        (15, 23),
        (10, 22),
    ),
    ("mazes", 64): (
        "fb295a6df42170da9b45d052a0438d2485283119b94741724b00af4effdfcb2c",
        (0, 10),
        (40, 45),
    ),
    ("random_obstacles", 11): (
        "4c6b6bae460ffd7034791df061e6d33da6487a3deaad65051ccd1cf73e7dc89a",
        (2, 6),
        (4, 7),
    ),
    ("random_obstacles", 30): (
        "59f603b2e148e599cbbdb849256114238b86a0779c7bac5b04c47d9c52da912e",
        (6, 29),
        (28, 12),
    ),
    ("random_obstacles", 64): (
        "f8f94769216d32ad7ff07eba9b21fe97ff21aa841bf3d7050f4094113f50c1fa",
        (52, 38),
        (11, 21),
    ),
    ("rooms", 11): (
        "362e873304ca302b6ee260f49ba52c075fbbc4e3ad0d06427ee9cdd0af51a180",
        (3, 10),
        (9, 6),
    ),
    ("rooms", 30): (
        "85751230b0a5d043725164d692db26c7c12a3da082306bef56d2b7b71f99dd19",
        (10, 21),
        (20, 7),
    ),
    ("rooms", 64): (
        "12cfdb2523fdc8639f440dde4002e76d1ff15de638f61ca402a6079b018c7e60",
        (23, 42),
        (43, 40),
    ),
}


def _reachable(grid: np.ndarray, start: Cell, *, corner_cutting: bool) -> set[Cell]:
    """Cells reachable from ``start`` by a plain BFS over the move rules of grid.core."""
    seen = {start}
    queue = deque([start])
    while queue:
        cell = queue.popleft()
        for k in range(NUM_MOVES):
            if move_allowed(grid, cell, k, corner_cutting=corner_cutting):
                nxt = (cell[0] + int(MOVES[k, 0]), cell[1] + int(MOVES[k, 1]))
                if nxt not in seen:
                    seen.add(nxt)
                    queue.append(nxt)
    return seen


def _bfs_labels(grid: np.ndarray, *, corner_cutting: bool) -> np.ndarray:
    labels = np.full(grid.shape, -1, dtype=np.int64)
    count = 0
    for r in range(grid.shape[0]):
        for c in range(grid.shape[1]):
            if not grid[r, c] and labels[r, c] < 0:
                for cell in _reachable(grid, (r, c), corner_cutting=corner_cutting):
                    labels[cell] = count
                count += 1
    return labels


def _digest(grid: np.ndarray) -> str:
    return hashlib.sha256(np.packbits(grid).tobytes()).hexdigest()


@pytest.mark.parametrize(("family", "size"), sorted(INSTANCE_GOLDEN))
def test_golden_instances(family: str, size: int) -> None:
    inst = generate_instance(family, size, rng=np.random.default_rng(0))
    digest, start, goal = INSTANCE_GOLDEN[family, size]
    assert (_digest(inst.grid), inst.start, inst.goal) == (digest, start, goal)


def test_golden_table_covers_every_family() -> None:
    assert {f for f, _ in INSTANCE_GOLDEN} == set(FAMILIES)
    assert {s for _, s in INSTANCE_GOLDEN} == {11, 30, 64}


@settings(max_examples=200, deadline=None)
@given(
    grid=st.integers(1, 9).flatmap(
        lambda h: st.integers(1, 9).flatmap(lambda w: arrays(np.bool_, (h, w)))
    ),
    corner_cutting=st.booleans(),
)
def test_components_match_bfs(grid: np.ndarray, corner_cutting: bool) -> None:
    labels = connected_components(grid, corner_cutting=corner_cutting)
    expected = _bfs_labels(grid, corner_cutting=corner_cutting)
    assert labels.dtype == np.int32
    assert labels.shape == grid.shape
    # numbering in row-major order of each component's first cell, as the BFS does
    np.testing.assert_array_equal(labels, expected)


def test_components_diagonal_touch_is_not_a_connection() -> None:
    grid = np.array([[0, 1], [1, 0]], dtype=bool)
    for rule in (False, True):
        np.testing.assert_array_equal(
            connected_components(grid, corner_cutting=rule), [[0, -1], [-1, 1]]
        )
    grid = np.array([[0, 0], [1, 0]], dtype=bool)
    assert connected_components(grid).max() == 0


def test_components_fast_on_large_maps() -> None:
    grid = np.random.default_rng(0).random((512, 512)) < 0.3
    labels = connected_components(grid)
    assert (labels[grid] == -1).all()
    assert (labels[~grid] >= 0).all()


@pytest.mark.parametrize("seed", range(20))
@pytest.mark.parametrize("corner_cutting", [False, True])
def test_sample_query_valid(seed: int, corner_cutting: bool) -> None:
    rng = np.random.default_rng(seed)
    grid = rng.random((15, 19)) < 0.35
    grid[0, 0] = grid[0, 1] = False  # at least one connected pair
    start, goal = sample_query(grid, rng=rng, min_distance=4.0, corner_cutting=corner_cutting)
    assert start != goal
    assert not grid[start] and not grid[goal]
    assert octile(start, goal) >= 4.0
    assert goal in _reachable(grid, start, corner_cutting=corner_cutting)


def test_sample_query_min_distance_respected_and_far_pairs_found() -> None:
    grid = np.zeros((20, 20), dtype=bool)
    rng = np.random.default_rng(0)
    longest = octile((0, 0), (19, 19))
    for _ in range(20):
        start, goal = sample_query(grid, rng=rng, min_distance=longest - 1e-6)
        assert {start, goal} in ({(0, 0), (19, 19)}, {(0, 19), (19, 0)})


def test_sample_query_is_deterministic_and_varies_with_seed() -> None:
    grid = np.zeros((30, 30), dtype=bool)
    a = [sample_query(grid, rng=np.random.default_rng(4)) for _ in range(2)]
    assert a[0] == a[1]
    many = {sample_query(grid, rng=np.random.default_rng(s)) for s in range(10)}
    assert len(many) >= 9


def test_sample_query_picks_within_one_component() -> None:
    grid = np.zeros((11, 11), dtype=bool)
    grid[:, 5] = True  # two halves
    for seed in range(30):
        start, goal = sample_query(grid, rng=np.random.default_rng(seed))
        assert (start[1] < 5) == (goal[1] < 5)


@pytest.mark.parametrize(
    ("grid", "kwargs", "needle"),
    [
        (np.ones((5, 5), dtype=bool), {}, "no two connected"),
        ((np.indices((6, 6)).sum(axis=0) % 2).astype(bool), {}, "no two connected"),
        (np.zeros((5, 5), dtype=bool), {"min_distance": 100.0}, "exceeds"),
    ],
)
def test_sample_query_impossible(grid: np.ndarray, kwargs: dict[str, float], needle: str) -> None:
    with pytest.raises(QueryError, match=needle):
        sample_query(grid, rng=np.random.default_rng(0), **kwargs)


def test_sample_query_gives_up_when_components_are_too_small() -> None:
    grid = np.ones((12, 12), dtype=bool)
    grid[0, 0] = grid[0, 1] = grid[11, 11] = False  # one pair 1 apart, one lone cell
    assert sample_query(grid, rng=np.random.default_rng(0)) in (((0, 0), (0, 1)), ((0, 1), (0, 0)))
    with pytest.raises(QueryError, match="no connected start/goal pair"):
        sample_query(grid, rng=np.random.default_rng(0), min_distance=2.0, max_tries=50)


@pytest.mark.parametrize(
    "kwargs",
    [{"min_distance": -1.0}, {"min_distance": float("nan")}, {"max_tries": 0}],
)
def test_sample_query_bad_config(kwargs: dict[str, float]) -> None:
    with pytest.raises(ConfigError):
        sample_query(np.zeros((5, 5), dtype=bool), rng=np.random.default_rng(0), **kwargs)


@pytest.mark.parametrize("family", list(FAMILIES))
@pytest.mark.parametrize("size", [11, 30])
def test_generated_instances_are_solvable(family: str, size: int) -> None:
    rngs = instance_rngs(2024, 6)
    for i, rng in enumerate(rngs):
        rule = bool(i % 2)
        min_d = size / 3
        inst = generate_instance(family, size, rng=rng, min_distance=min_d, corner_cutting=rule)
        assert inst.family == family
        assert inst.shape == (size, size)
        assert inst.corner_cutting is rule
        assert octile(inst.start, inst.goal) >= min_d
        assert inst.goal in _reachable(inst.grid, inst.start, corner_cutting=rule)


def test_instances_on_large_maps_are_solvable() -> None:
    for family, rng in zip(FAMILIES, instance_rngs(7, len(FAMILIES)), strict=True):
        inst = generate_instance(family, 64, rng=rng, min_distance=30.0)
        assert inst.goal in _reachable(inst.grid, inst.start, corner_cutting=False)


def test_generate_instance_redraws_maps() -> None:
    """Half-blocked 11x11 maps rarely hold a far connected pair: redraws, never a bad query."""
    tries = []
    for rng in instance_rngs(3, 30):
        inst = generate_instance("random_obstacles", 11, rng=rng, min_distance=10.0, density=0.5)
        assert inst.goal in _reachable(inst.grid, inst.start, corner_cutting=False)
        tries.append(inst.map_tries)
    assert max(tries) > 1


def test_generate_instance_errors() -> None:
    rng = np.random.default_rng(0)
    with pytest.raises(QueryError, match="none of 3"):
        generate_instance("forest", 11, rng=rng, min_distance=1000.0, max_map_tries=3)
    with pytest.raises(ConfigError):
        generate_instance("forest", 11, rng=rng, max_map_tries=0)
    with pytest.raises(ConfigError, match="unknown map family"):
        generate_instance("lava", 11, rng=rng)
    with pytest.raises(ConfigError, match="allowed"):
        generate_instance("forest", 11, rng=rng, cells=3)
    with pytest.raises(ConfigError, match=">= 11"):
        generate_instance("forest", 8, rng=rng)


def test_generate_instance_passes_params() -> None:
    inst = generate_instance("random_obstacles", 40, rng=np.random.default_rng(1), density=0.05)
    assert inst.grid.mean() < 0.1
    assert inst.params == {"density": 0.05}


def test_instance_is_frozen_and_validated() -> None:
    inst = generate_instance("mazes", 20, rng=np.random.default_rng(0))
    with pytest.raises(dataclasses.FrozenInstanceError):
        inst.start = (0, 0)  # type: ignore[misc]
    blocked = tuple(int(v) for v in np.argwhere(inst.grid)[0])
    with pytest.raises(QueryError, match="blocked"):
        Instance(grid=inst.grid, start=blocked, goal=inst.goal, family="mazes")
    with pytest.raises(TypeError):
        Instance(inst.grid, inst.start, inst.goal, "mazes")  # type: ignore[misc]


def test_instance_rngs_prefix_stable() -> None:
    short = [g.integers(1 << 30, size=4).tolist() for g in instance_rngs(42, 3)]
    long = [g.integers(1 << 30, size=4).tolist() for g in instance_rngs(42, 10)]
    assert short == long[:3]
    assert len({tuple(x) for x in long}) == 10
    other = [g.integers(1 << 30, size=4).tolist() for g in instance_rngs(43, 3)]
    assert other != short
    assert instance_rngs(0, 0) == []


@pytest.mark.parametrize(("seed", "n"), [(-1, 3), (1, -2), (1.5, 3), (1, True)])
def test_instance_rngs_bad_input(seed: object, n: object) -> None:
    with pytest.raises(ConfigError):
        instance_rngs(seed, n)  # type: ignore[arg-type]
