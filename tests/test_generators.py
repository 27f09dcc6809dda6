"""Tests of the procedural map families (imipath.grid.generators)."""

from __future__ import annotations

import hashlib
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from imipath.errors import ConfigError
from imipath.grid.generators import (
    DATASET_FAMILIES,
    FAMILIES,
    alternating_gaps,
    family_params,
    generate_map,
    shifting_gaps,
)
from imipath.grid.sampling import connected_components

REPO = Path(__file__).resolve().parents[1]

# sha256 of np.packbits(generate_map(family, size, rng=np.random.default_rng(0))).
# Regenerate only on a deliberate change of a generator, after looking at the new maps.
MAP_GOLDEN: dict[tuple[str, int], str] = {
    ("alternating_gaps", 11): "2104131c63120918ed8f0603c1ef00a3f4903f162c3111135dc36b19bb49c7f4",
    ("alternating_gaps", 30): "48584e8c8d2e0b336ec19265d8f3b400443767ac3da7883e6ea96b4742663748",
    ("alternating_gaps", 64): "293f3929ca62a621e2dfe6cbfc82b6cda985d0755f803475b214faa7938a128f",
    ("shifting_gaps", 11): "be02c9ebae2589fade2dadb22cea199e1fa54a37686eea1a8d4131e520cd6e8e",
    ("shifting_gaps", 30): "49a6237dd9c634fb1fa34eb153aae37cfe3ba319aedf1498db40758e25fc2fff",
    ("shifting_gaps", 64): "1c8539fe993aa126ecde9d0db7331e5dd6ba0c552403721eca7ccba493fa4712",
    ("single_bugtrap", 11): "da36ad6cfc87ec0e6aa640186e935e7ac0d22d6fed45919811f5607fea1c5ed8",
    ("single_bugtrap", 30): "69b46abe1bfe7f0d40e5a2d19e3c16498fa31306b0301030f177dbdaaf207f64",
    ("single_bugtrap", 64): "93e726ffe52e14942b4f654a31f03bdc5640355a6dae7b44b72b96025a9a354e",
    ("multiple_bugtraps", 11): "4bd932378fab53f6fe28f131ddc0019fe7ce400fe649e7330e440fbbf50d9a3b",
    ("multiple_bugtraps", 30): "934f79369829380b4b3bd17f74a23e58ecd46b9f487667e10626bb7ac2ade1db",
    ("multiple_bugtraps", 64): "165786159bcfd4108c2a48a8c2c8d264010ef13943ff83aac527c0e949316a3f",
    ("forest", 11): "85ba3041af7b2edb46e9f9344e7216978660782b90647a1eb06033e761cfb0e5",
    ("forest", 30): "dc134afbb64589c5871be0a42757f4534e8a91e4dce7eab5aa0d598740770aff",
    ("forest", 64): "53e666fe5503277da6f84aded80291663b588445f6d4fc8689bbc9fe32c56046",
    ("bugtrap_forest", 11): "4582abe9bd773d60e3c27b08567d5dd7075b4b240aea1b533c324db8674e0905",
    ("bugtrap_forest", 30): "30c4644fbda66de3a585e87571ae6d1d66e9591139cc48228bea05df258c5c9d",
    ("bugtrap_forest", 64): "771b242031e0b52f3dd629b14e7e074669d6f0b43b47b5afd4f379d449b7c031",
    ("gaps_and_forest", 11): "0c0f18fad1e436f33639a6c5e790fefd22e746b0526d33c8680b75ad671f9c57",
    ("gaps_and_forest", 30): "ea96cd52bef571bcfb46a3e27a76b6b360ae3777130833869d1ca1b90d4fe71a",
    ("gaps_and_forest", 64): "3c72948f8fa779669ab797f400e81f8e28d79cd5c3e1b4ccd848e5bc9bb9f020",
    ("mazes", 11): "b3d1fa19d6a43b7680f3d4223208e8a8bec6cd6cda67d3c76f33c329217c2393",
    ("mazes", 30): "3fe07821227627b9cd39d13be93cb2a26ce9bd50059421717653eed9b90a2d4a",
    ("mazes", 64): "fb295a6df42170da9b45d052a0438d2485283119b94741724b00af4effdfcb2c",
    ("random_obstacles", 11): "4c6b6bae460ffd7034791df061e6d33da6487a3deaad65051ccd1cf73e7dc89a",
    ("random_obstacles", 30): "59f603b2e148e599cbbdb849256114238b86a0779c7bac5b04c47d9c52da912e",
    ("random_obstacles", 64): "f8f94769216d32ad7ff07eba9b21fe97ff21aa841bf3d7050f4094113f50c1fa",
    ("rooms", 11): "362e873304ca302b6ee260f49ba52c075fbbc4e3ad0d06427ee9cdd0af51a180",
    ("rooms", 30): "85751230b0a5d043725164d692db26c7c12a3da082306bef56d2b7b71f99dd19",
    ("rooms", 64): "12cfdb2523fdc8639f440dde4002e76d1ff15de638f61ca402a6079b018c7e60",
}


def _digest(grid: np.ndarray) -> str:
    return hashlib.sha256(np.packbits(grid).tobytes()).hexdigest()


def _ascii(grid: np.ndarray) -> str:
    return "\n".join("".join("#" if v else "." for v in row) for row in grid)


@pytest.mark.parametrize(("family", "size"), sorted(MAP_GOLDEN))
def test_golden_maps(family: str, size: int) -> None:
    grid = generate_map(family, size, rng=np.random.default_rng(0))
    assert grid.shape == (size, size)
    assert _digest(grid) == MAP_GOLDEN[family, size], f"{family} {size}:\n{_ascii(grid)}"


def test_golden_table_covers_every_family() -> None:
    assert {f for f, _ in MAP_GOLDEN} == set(FAMILIES)
    assert {s for _, s in MAP_GOLDEN} == {11, 30, 64}


def test_registry_names() -> None:
    assert len(FAMILIES) == 10
    assert DATASET_FAMILIES == (
        "alternating_gaps",
        "shifting_gaps",
        "single_bugtrap",
        "multiple_bugtraps",
        "forest",
        "bugtrap_forest",
        "gaps_and_forest",
        "mazes",
    )
    assert {"random_obstacles", "rooms"} <= set(FAMILIES)


@pytest.mark.parametrize("family", list(FAMILIES))
@pytest.mark.parametrize("size", [11, 17, (11, 23), (40, 13), 128])
def test_contract(family: str, size: int | tuple[int, int]) -> None:
    grid = generate_map(family, size, rng=np.random.default_rng(3))
    hw = (size, size) if isinstance(size, int) else size
    assert grid.shape == hw
    assert grid.dtype == np.bool_
    assert grid.flags.c_contiguous
    assert 0 < grid.sum() < grid.size
    direct = FAMILIES[family](size, rng=np.random.default_rng(3))
    np.testing.assert_array_equal(direct, grid)


@pytest.mark.parametrize("family", list(FAMILIES))
def test_determinism_and_seed_sensitivity(family: str) -> None:
    a = generate_map(family, 30, rng=np.random.default_rng(11))
    b = generate_map(family, 30, rng=np.random.default_rng(11))
    np.testing.assert_array_equal(a, b)
    digests = {_digest(generate_map(family, 30, rng=np.random.default_rng(s))) for s in range(6)}
    assert len(digests) >= 5, f"{family}: seeds 0..5 gave only {len(digests)} distinct maps"


def test_no_global_random_state() -> None:
    before = np.random.get_state()[1].copy()  # noqa: NPY002 - the legacy global state
    for family in FAMILIES:
        generate_map(family, 20, rng=np.random.default_rng(0))
    np.testing.assert_array_equal(np.random.get_state()[1], before)  # noqa: NPY002


# Blocked fraction (mean over 20 maps) per family; the dataset's own values at 201x201 are
# gaps 0.18, single bugtrap 0.06, multiple 0.08, forest 0.16, bugtrap forest 0.15,
# gaps and forest 0.37, mazes 0.08.
DENSITY = {
    "alternating_gaps": (0.13, 0.22),
    "shifting_gaps": (0.13, 0.22),
    "single_bugtrap": (0.03, 0.12),
    "multiple_bugtraps": (0.05, 0.22),
    "forest": (0.10, 0.25),
    "bugtrap_forest": (0.08, 0.22),
    "gaps_and_forest": (0.28, 0.45),
    "mazes": (0.04, 0.25),
    "random_obstacles": (0.17, 0.23),
    "rooms": (0.02, 0.20),
}


@pytest.mark.parametrize("family", list(FAMILIES))
@pytest.mark.parametrize("size", [11, 30, 64])
def test_density_in_range(family: str, size: int) -> None:
    rng = np.random.default_rng(5)
    mean = np.mean([generate_map(family, size, rng=rng).mean() for _ in range(20)])
    low, high = DENSITY[family]
    assert low <= mean <= high, f"{family} at {size}: density {mean:.3f} not in [{low}, {high}]"


@pytest.mark.parametrize("family", DATASET_FAMILIES)
def test_density_close_to_the_dataset(shared_data: Path, family: str) -> None:
    """Our 32x32 maps block about as much as the dataset's 32x32 versions (mpd32)."""
    path = shared_data / "mpd32" / f"{family}_032_moore_c8.npz"
    if not path.is_file():
        pytest.skip(f"missing {path}")
    with np.load(path) as data:
        real = 1.0 - float(data["arr_0"][:200].mean())  # 1 = free there
    rng = np.random.default_rng(8)
    ours = float(np.mean([generate_map(family, 32, rng=rng).mean() for _ in range(100)]))
    assert abs(ours - real) < 0.05, f"{family}: ours {ours:.3f}, dataset {real:.3f}"


@pytest.mark.parametrize("family", ["alternating_gaps", "shifting_gaps", "mazes", "rooms"])
@pytest.mark.parametrize("size", [11, 16, 30, 57, (21, 45)])
def test_always_connected_families(family: str, size: int | tuple[int, int]) -> None:
    for seed in range(8):
        grid = generate_map(family, size, rng=np.random.default_rng(seed))
        labels = connected_components(grid)
        assert labels.max() == 0, f"{family} {size} seed {seed} is split:\n{_ascii(grid)}"


@pytest.mark.parametrize(
    "params",
    [{"cells": 2}, {"cells": (5, 3)}, {"cells": 15, "opening": (1.0, 1.0)}, {"wall": 3}],
)
def test_maze_parameters_keep_one_component(params: dict[str, object]) -> None:
    for seed in range(5):
        grid = generate_map("mazes", 31, rng=np.random.default_rng(seed), **params)
        assert connected_components(grid).max() == 0


def test_classic_maze_has_one_cell_corridors() -> None:
    grid = generate_map("mazes", 31, rng=np.random.default_rng(0), cells=16, opening=(1, 1))
    # a perfect maze on 16x16 cells: lattice of free cells at even rows and cols
    assert not grid[::2, ::2].any()
    assert grid[1::2, 1::2].all()
    free = int((~grid).sum())
    edges = int((~grid[::2, 1::2]).sum() + (~grid[1::2, ::2]).sum())
    assert edges == 16 * 16 - 1  # a spanning tree of the 256 cells
    assert free == 256 + edges


@pytest.mark.parametrize("params", [{}, {"room_size": 3}, {"wall": 2, "door": 1}])
def test_rooms_reachable_with_parameters(params: dict[str, object]) -> None:
    for seed in range(5):
        for size in (11, 24, 50):
            grid = generate_map("rooms", size, rng=np.random.default_rng(seed), **params)
            assert connected_components(grid).max() == 0, _ascii(grid)


def _gap_rows(grid: np.ndarray) -> list[float]:
    """Mean row of the gap in each full-height wall (left to right)."""
    cols = np.flatnonzero(grid.sum(axis=0) > grid.shape[0] // 2)
    walls = np.split(cols, np.flatnonzero(np.diff(cols) > 1) + 1)
    return [float(np.flatnonzero(~grid[:, w[0]]).mean()) for w in walls]


def test_alternating_gaps_alternate() -> None:
    for seed in range(10):
        grid = alternating_gaps(60, rng=np.random.default_rng(seed), n_walls=4)
        upper = [r < 30 for r in _gap_rows(grid)]
        assert len(upper) == 4
        assert all(a != b for a, b in zip(upper, upper[1:], strict=False)), _ascii(grid)


def test_single_wall_gap_bands() -> None:
    """As in the dataset: one gap per map, in the outer thirds (alternating) or anywhere."""
    alt, shift = [], []
    for seed in range(60):
        alt += _gap_rows(alternating_gaps(100, rng=np.random.default_rng(seed)))
        shift += _gap_rows(shifting_gaps(100, rng=np.random.default_rng(seed)))
    assert len(alt) == len(shift) == 60
    assert not any(40 < r < 60 for r in alt)
    assert any(40 < r < 60 for r in shift)


def test_shifting_gaps_shift_monotonically() -> None:
    """The gap moves one way only, in steps of (nearly) equal size, and it does move."""
    moved = 0
    for seed in range(10):
        rows = _gap_rows(shifting_gaps(80, rng=np.random.default_rng(seed), n_walls=5))
        assert len(rows) == 5
        steps = np.diff(rows)
        assert (steps >= 0).all() or (steps <= 0).all(), rows
        assert steps.max() - steps.min() <= 1, rows
        moved += abs(rows[-1] - rows[0]) >= 4
    assert moved >= 5


def test_forest_tree_shapes_differ() -> None:
    square = generate_map("forest", 64, rng=np.random.default_rng(2), tree_shape="square")
    circle = generate_map("forest", 64, rng=np.random.default_rng(2), tree_shape="circle")
    assert circle.sum() < square.sum()
    assert not (circle & ~square).any()  # a disc fits in its square


def test_random_obstacles_density_parameter() -> None:
    rng = np.random.default_rng(0)
    assert not generate_map("random_obstacles", 50, rng=rng, density=0.0).any()
    dense = generate_map("random_obstacles", 100, rng=rng, density=0.6)
    assert 0.57 < dense.mean() < 0.63


@pytest.mark.parametrize(
    ("call", "needle"),
    [
        (lambda rng: generate_map("swamp", 20, rng=rng), "mazes"),
        (lambda rng: generate_map("forest", 10, rng=rng), ">= 11"),
        (lambda rng: generate_map("forest", (11, 5), rng=rng), ">= 11"),
        (lambda rng: generate_map("forest", "big", rng=rng), "int or a pair"),
        (lambda rng: generate_map("forest", True, rng=rng), "int or a pair"),
        (lambda rng: generate_map("forest", 20.0, rng=rng), "int or a pair"),
        (lambda rng: generate_map("forest", 20, rng=rng, density=0.1), "allowed: n_trees"),
        (lambda rng: generate_map("forest", 20, rng=rng, tree_shape="hex"), "square"),
        (lambda rng: generate_map("forest", 20, rng=rng, n_trees=-1), "n_trees"),
        (lambda rng: generate_map("random_obstacles", 20, rng=rng, density=1.0), "[0, 1)"),
        (lambda rng: generate_map("alternating_gaps", 20, rng=rng, n_walls=0), "n_walls"),
        (lambda rng: generate_map("shifting_gaps", 20, rng=rng, gap=20), "gap"),
        (lambda rng: generate_map("mazes", 20, rng=rng, cells=1), "cells"),
        (lambda rng: generate_map("mazes", 20, rng=rng, cells=(3, 3, 3)), "pair"),
        (lambda rng: generate_map("mazes", 20, rng=rng, opening=(0.0, 1.0)), "0 < low"),
        (lambda rng: generate_map("rooms", 20, rng=rng, extra_doors=2.0), "extra_doors"),
        (lambda rng: generate_map("single_bugtrap", 20, rng=rng, thickness=1.5), "thickness"),
        (lambda rng: generate_map("forest", 20, rng=0), "Generator"),
    ],
)
def test_bad_inputs_raise_config_error(call, needle: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ConfigError) as info:
        call(np.random.default_rng(0))
    assert needle in str(info.value)


def test_family_params_lists_keywords() -> None:
    assert family_params("random_obstacles") == ("density",)
    assert "cells" in family_params("mazes")
    with pytest.raises(ConfigError):
        family_params("nope")


def test_generators_do_not_import_matplotlib() -> None:
    code = (
        "import sys, imipath.grid.generators, imipath.grid.sampling; "
        "sys.exit('matplotlib' in sys.modules)"
    )
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


def test_families_sheet_script(tmp_path: Path) -> None:
    out = tmp_path / "sheet.png"
    script = REPO / "scripts" / "families_sheet.py"
    cmd = [sys.executable, str(script), str(out), "--sizes", "11", "--per-family", "1"]
    subprocess.run(cmd, check=True, timeout=120)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert list(tmp_path.iterdir()) == [out]  # no temporary file left behind
