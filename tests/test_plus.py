"""ImiPath+: the field prior's features and labels, and the plus planners against their
prior-free twins and the path checker; none needs torch (FieldNet: ``test_fieldnet.py``)."""

from __future__ import annotations

import numpy as np
import pytest

from imipath.grid.paths import check_path
from imipath.planners.engine.result import PlanResult
from imipath.prior.field import field_features, optimal_move_masks
from imipath.search.dijkstra import distance_field, optimal_moves


def _random_map(rng: np.random.Generator, shape: tuple[int, int] = (17, 23)) -> np.ndarray:
    return rng.random(shape) < 0.3


@pytest.mark.parametrize("corner_cutting", [False, True])
def test_optimal_move_masks_match_the_dijkstra_oracle(corner_cutting: bool) -> None:
    rng = np.random.default_rng(0)
    for _ in range(10):
        grid = _random_map(rng)
        free = np.argwhere(~grid)
        goal = (int(free[0][0]), int(free[0][1]))
        masks = optimal_move_masks(grid, goal, corner_cutting=corner_cutting)
        field = distance_field(grid, goal, corner_cutting=corner_cutting)
        for r, c in free.tolist():
            want = optimal_moves(grid, field, (r, c), corner_cutting=corner_cutting)
            assert np.array_equal(masks[r, c], want)
        assert not masks[grid].any()


def test_features_read_the_seen_map_only() -> None:
    rng = np.random.default_rng(1)
    grid = _random_map(rng)
    other = grid.copy()
    known = np.zeros(grid.shape, dtype=bool)
    known[:8, :8] = True
    other[~known] = ~grid[~known]  # change every cell the agent has not seen
    goal = (0, 0)
    grid[goal] = other[goal] = False
    a = field_features(grid & known, known, goal)
    b = field_features(other & known, known, goal)
    assert np.array_equal(a, b)
    assert a.shape == (5, *grid.shape) and a[0].all() and a[4][goal] == 1


def test_cost_to_go_channel_treats_unknown_cells_as_free() -> None:
    """Channel 3 by hand on a 2x4 map, goal (0, 0), H + W = 6: the agent has seen the
    left two columns (a wall at (1, 0)); the unknown right half is free in the optimistic
    cost-to-go, so (1, 3) is two straight steps and one diagonal away."""
    known = np.zeros((2, 4), dtype=bool)
    known[:, :2] = True
    blocked = np.zeros((2, 4), dtype=bool)
    blocked[1, 0] = True
    f = field_features(blocked, known, (0, 0))
    s2 = np.sqrt(2.0)
    # (1, 1) cannot cut the corner of the wall at (1, 0): N then W
    want = np.array([[0.0, 1.0, 2.0, 3.0], [0.0, 2.0, 1.0 + s2, 2.0 + s2]]) / 6.0
    np.testing.assert_allclose(f[3], want, rtol=1e-6)
    assert np.array_equal(f[2], ~known) and np.array_equal(f[1], blocked)


def test_seen_maps_are_unions_of_windows() -> None:
    from imipath.data.fields import seen_maps

    grid = np.zeros((20, 20), dtype=bool)
    seen = seen_maps(grid, [(0, 0), (0, 1), (10, 10)], 11)
    assert seen[0][:6, :6].all() and seen[0].sum() == 36
    assert seen[1].sum() == 42
    assert seen[2][5:16, 5:16].all() and seen[2][:6, :7].all()


def test_packed_masks_round_trip() -> None:
    from imipath.data.fields import pack_masks, unpack_masks

    rng = np.random.default_rng(2)
    masks = rng.random((3, 4, 8)) < 0.4
    assert np.array_equal(unpack_masks(pack_masks(masks)), masks)


@pytest.fixture(scope="module")
def instances() -> list[tuple[np.ndarray, tuple[int, int], tuple[int, int]]]:
    from imipath.grid.sampling import generate_instance

    out = []
    for i, family in enumerate(("rooms", "mazes", "single_bugtrap", "forest")):
        inst = generate_instance(family, 20, rng=np.random.default_rng(i), min_distance=7)
        out.append((inst.grid, inst.start, inst.goal))
    return out


def test_uniform_plus_is_its_prior_free_twin(instances: list) -> None:
    """With a uniform field every relative term is 0: the plus rule's searches are plain A*,
    and with the paper's local goal the planner is A*_Local itself."""
    from imipath.planners.engine.registry import make_planner

    pairs = [
        (
            "imipath_astar_local_plus@prior=moves@model=uniform",
            "imipath_astar_local@model=uniform@local_goal=exit@rho=1@recovery_prior=true",
        ),
        ("imipath_astar_local_plus@prior=moves@model=uniform@local_goal=paper", "astar_local"),
    ]
    for plus_spec, twin_spec in pairs:
        plus, twin = make_planner(plus_spec), make_planner(twin_spec)
        for grid, start, goal in instances:
            a, b = plus.plan(grid, start, goal), twin.plan(grid, start, goal)
            assert a.path == b.path, (plus_spec, twin_spec)


def test_shipped_plus_planner_walks_legal_paths(instances: list) -> None:
    from imipath.planners.engine.registry import make_planner

    plus = make_planner("imipath_astar_local_plus@prior=moves")
    for grid, start, goal in instances:
        result = plus.plan(grid, start, goal)
        assert result.solved
        check_path(grid, result.path, start, goal)
        assert 1 <= result.info["prior"]["network_calls"] <= result.steps + 1


def test_uniform_pfaco_plus_is_pfaco(instances: list) -> None:
    """A uniform field leaves PFACO's colony as it is (Hybrid v2 with phi = 1/8), and the
    recovery's search with a zero term is an optimal A* on the seen map."""
    from imipath.planners.engine.registry import make_planner

    plus, pfaco = make_planner("imipath_pfaco_plus@model=uniform"), make_planner("pfaco")
    for grid, start, goal in instances:
        a = plus.plan(grid, start, goal, rng=np.random.default_rng(0))
        b = pfaco.plan(grid, start, goal, rng=np.random.default_rng(0))
        assert a.path == b.path and a.status == b.status


def test_shipped_pfaco_plus_walks_legal_paths(instances: list) -> None:
    from imipath.planners.engine.registry import make_planner

    plus = make_planner("imipath_pfaco_plus")
    for grid, start, goal in instances:
        result = plus.plan(grid, start, goal, rng=np.random.default_rng(1))
        assert result.solved
        check_path(grid, result.path, start, goal)


def test_relative_term_is_zero_at_the_favourite_and_for_a_uniform_prior() -> None:
    from imipath.planners.imipath_plus import relative_term

    term = relative_term(0.5, 1e-3)
    phi = np.array([[0.5, 0.3, 0.2, 0, 0, 0, 0, 0], [1 / 8] * 8])
    rows = term(phi)
    assert rows[0, 0] == 0.0 and (rows >= 0).all() and np.allclose(rows[1], 0.0)
    assert rows[0, 1] == pytest.approx(-0.5 * np.log(0.301 / 0.501))


def test_seen_field_refreshes_on_a_new_obstacle_only() -> None:
    from imipath.observe.window import Knowledge
    from imipath.planners.imipath_plus import SeenField
    from imipath.prior.field import UniformFieldPrior

    free, wall = np.zeros((3, 3), dtype=bool), np.zeros((3, 3), dtype=bool)
    wall[0, 2] = True
    for refresh, calls in (("obstacle", [1, 1, 1, 2]), ("seen", [1, 1, 2, 3])):
        field = SeenField(UniformFieldPrior(), (8, 8), (7, 7), refresh)
        knowledge = Knowledge((8, 8), 3)
        got = []
        for window, center in ((free, (1, 1)), (free, (1, 1)), (free, (1, 2)), (wall, (1, 3))):
            knowledge.observe(window, center)
            field.observe(knowledge)  # the same window again: nothing new
            got.append(field.calls)
        assert got == calls, refresh
        assert knowledge.seen[:3, :5].all() and knowledge.seen_blocked[0, 4]


# --- phi tile by tile on large maps -----------------------------------------------------------


def _seen_features(shape: tuple[int, int], seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    blocked, known = rng.random(shape) < 0.25, rng.random(shape) < 0.5
    goal = (shape[0] - 3, shape[1] - 5)
    return field_features(blocked & (np.arange(shape[1]) != goal[1]), known, goal)


def test_the_shipped_field_reaches_exactly_its_stated_radius() -> None:
    from imipath.prior import resolve
    from imipath.prior.field import field_radius

    prior = resolve(None, kind="field")
    radius = field_radius(prior)
    assert radius == 23  # 1 for the stem, 1 + 2 + 4 + 8 + 4 + 2 + 1 for the blocks
    features = _seen_features((61, 67), 0)
    base = prior.field(features)
    changed = features.copy()
    changed[1:3, 30, 33] = 1 - changed[1:3, 30, 33]  # one cell seen blocked <-> unknown
    reach = np.nonzero(np.abs(prior.field(changed) - base).max(axis=2) > 0)
    assert reach[0].min() == 30 - radius and reach[0].max() == 30 + radius
    assert reach[1].min() == 33 - radius and reach[1].max() == 33 + radius


@pytest.mark.parametrize("shape", [(150, 170), (70, 33)])
def test_tiles_give_the_whole_maps_phi(shape: tuple[int, int]) -> None:
    from imipath.prior import resolve
    from imipath.prior.field import TiledField, field_radius

    prior = resolve(None, kind="field")
    features = _seen_features(shape, 1)
    whole = prior.field(features)
    tiles = TiledField(prior, features, int(field_radius(prior) or 0), tile=32)
    rows, cols = np.array([0, 149 % shape[0], 40]), np.array([5, 7, 169 % shape[1]])
    np.testing.assert_allclose(tiles.at(rows, cols), whole[rows, cols], atol=1e-6)
    assert tiles.passes == len({(r // 32, c // 32) for r, c in zip(rows, cols, strict=True)})
    got = tiles.region(slice(0, shape[0]), slice(0, shape[1]))
    np.testing.assert_allclose(got, whole, atol=1e-6)
    assert tiles.passes == tiles.done.size and tiles.done.all()


def test_a_refreshed_field_keeps_exactly_the_tiles_its_changes_cannot_reach() -> None:
    """A field made with the previous one keeps the tiles whose crop did not change and is then
    the fresh field's phi bit for bit, also on a tile that the change reaches from the edge of
    its crop (the network's radius away)."""
    from imipath.prior import resolve
    from imipath.prior.field import TiledField, field_radius

    prior = resolve(None, kind="field")
    radius = int(field_radius(prior) or 0)
    features = _seen_features((150, 170), 1)
    before = TiledField(prior, features, radius)
    before.region(slice(0, 150), slice(0, 170))
    changed = features.copy()
    cell = (70, 95 + radius)  # tile (2, 2) spans columns 64-95: the last column its crop holds
    changed[1:3, cell[0], cell[1]] = 1 - changed[1:3, cell[0], cell[1]]
    after = TiledField(prior, changed, radius, previous=before)
    assert 0 < after.kept < after.done.size - 2 and not after.done[2, 2]
    got = after.region(slice(0, 150), slice(0, 170))
    fresh = TiledField(prior, changed, radius).region(slice(0, 150), slice(0, 170))
    assert after.passes == after.done.size - after.kept
    assert np.array_equal(got, fresh)
    assert not np.array_equal(got[64:96, 64:96], before.phi[64:96, 64:96])  # the change reached


def _whole_and_tiled(monkeypatch: pytest.MonkeyPatch, prior: str) -> tuple[PlanResult, ...]:
    """One 160x160 episode of the plus planner with ``prior``, its prior over the whole map at
    every refresh and as it runs above 128x128; checks the two walk the same path."""
    import imipath.planners.imipath_plus as plus
    from imipath.grid.generators import generate_map
    from imipath.grid.sampling import sample_query

    rng = np.random.default_rng(7)
    grid = generate_map("forest", (160, 160), rng=rng)
    start, goal = sample_query(grid, rng=rng, min_distance=60)
    results = []
    for side in (10**6, 128):
        monkeypatch.setattr(plus, "WHOLE_MAP_SIDE", side)
        results.append(plus.ImiPathAStarLocalPlus(prior=prior).plan(grid, start, goal))
    whole, tiled = results
    assert whole.solved and tiled.path == whole.path and tiled.explored == whole.explored
    check_path(grid, tiled.path, start, goal)
    return whole, tiled


def test_the_occupancy_planner_walks_the_same_path_with_changed_tiles(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The changed tiles and the repaired cost-to-go give the whole-map passes' episode."""
    _whole_and_tiled(monkeypatch, "occupancy")


def test_the_plus_planner_walks_the_same_path_tile_by_tile(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """On a 160x160 map the tiles give the episode that the whole-map passes give, with
    fewer cells put through the network."""
    whole, tiled = _whole_and_tiled(monkeypatch, "moves")
    passes = whole.info["prior"]["network_calls"], tiled.info["prior"]["network_calls"]
    assert passes[1] * (32 + 2 * 23) ** 2 < passes[0] * 160 * 160


def test_field_terms_are_the_relative_term_of_the_field_at_each_cell() -> None:
    """The rows the plus searches read, a tile at a time, are bit for bit the relative term
    of phi at the cell, and follow the field when it is computed again."""
    from imipath.observe.window import Knowledge
    from imipath.planners.imipath_plus import FieldTerms, SeenField, relative_term
    from imipath.prior import resolve

    field = SeenField(resolve(None, kind="field"), (150, 140), (140, 130))
    knowledge = Knowledge((150, 140), 11)
    terms = FieldTerms(lambda: field, relative_term(0.5, 1e-3))
    wall = np.zeros((11, 11), dtype=bool)
    wall[2, :] = True
    knowledge.observe(wall, (65, 65))
    field.observe(knowledge)
    cells = [(0, 0), (61, 65), (149, 139), (95, 31)]
    for r, c in cells:
        want = relative_term(0.5, 1e-3)(field.field.at(np.array([r]), np.array([c])))[0]
        assert terms.at((r, c)).tolist() == want.tolist()
    ready = terms.arrays()[1]
    assert ready.sum() == 3 * 32 * 32 + 22 * 12  # the four tiles read, the last one clipped
    terms_ready_tiles = ready[::32, ::32].copy()
    before = terms.at((61, 65)).copy()
    knowledge.observe(wall, (65, 71))
    assert field.observe(knowledge)  # new cells, some blocked: the field is computed again
    rows, ready = terms.arrays()  # the rows of the tiles the new field kept stay
    kept = field.field.kept_tiles
    assert ready.sum() > 0 and np.array_equal(ready[::32, ::32], kept & terms_ready_tiles)
    cells = np.argwhere(ready)
    phi = field.field.at(cells[:, 0], cells[:, 1])
    assert np.array_equal(rows[ready], relative_term(0.5, 1e-3)(phi))
    assert terms.at((61, 65)).tolist() != before.tolist()


@pytest.mark.parametrize("seed", range(20))
def test_dirty_blocks_are_the_blocks_whose_grown_crop_holds_a_change(seed: int) -> None:
    """:func:`dirty_blocks` against a brute force over every block's crop."""
    from imipath.prior.field import dirty_blocks

    rng = np.random.default_rng(seed)
    h, w = (int(v) for v in rng.integers(1, 90, 2))
    changed = rng.random((h, w)) < rng.choice([0.0, 0.0005, 0.01])
    tile, radius = int(rng.integers(1, 40)), int(rng.integers(0, 30))
    want = np.array(
        [
            [
                changed[
                    max(i * tile - radius, 0) : (i + 1) * tile + radius,
                    max(j * tile - radius, 0) : (j + 1) * tile + radius,
                ].any()
                for j in range(-(-w // tile))
            ]
            for i in range(-(-h // tile))
        ]
    )
    assert np.array_equal(dirty_blocks(changed, tile, radius), want)
