"""The occupancy prior recomputed only where its input changed (:class:`ChangedTiles`)."""

from __future__ import annotations

import numpy as np
import pytest

from imipath.errors import ConfigError
from imipath.prior import resolve
from imipath.prior.field import field_features
from imipath.prior.occupancy import ChangedTiles


def _walk(shape: tuple[int, int], steps: int, seed: int) -> list[np.ndarray]:
    """The features an agent with an 11x11 view builds walking a diagonal of a random map."""
    rng = np.random.default_rng(seed)
    grid = rng.random(shape) < 0.25
    goal = (shape[0] - 3, shape[1] - 5)
    grid[goal] = False
    known = np.zeros(shape, dtype=bool)
    out = []
    for t in range(steps):
        r, c = 5 + 3 * t, 7 + 4 * t
        known[max(r - 5, 0) : r + 6, max(c - 5, 0) : c + 6] = True
        out.append(field_features(grid & known, known, goal))
    return out


@pytest.mark.parametrize("shape", [(150, 170), (70, 33)])
def test_changed_tiles_give_the_whole_maps_p_at_every_step(shape: tuple[int, int]) -> None:
    prior = resolve(None, kind="occupancy")
    assert prior.radius == 23
    tiles = ChangedTiles(prior, prior.radius, tile=32)
    walk = _walk(shape, 8, 0)
    for features in walk:
        last = tiles.occupancy(features)
        np.testing.assert_allclose(last, prior.occupancy(features), rtol=0, atol=1e-5)
    h, w = shape
    assert tiles.calls == 8
    back = tiles.occupancy(walk[-2])  # a step back: only the blocks its changes reach are redone
    redone = np.zeros(shape, dtype=bool)
    for rows, cols in tiles.written:
        redone[rows, cols] = True
    assert (back != last).any() and not ((back != last) & ~redone).any()  # written covers them
    assert not redone.all() or h * w <= 2 * (32 + 2 * 23) ** 2
    assert tiles.cells >= h * w  # the first call covers the map
    if h * w > 2 * (32 + 2 * 23) ** 2:
        assert tiles.cells < 0.6 * tiles.calls * h * w  # later calls only where the view grew


def test_chunks_bound_each_pass_and_keep_the_output() -> None:
    """The first call covers the whole map: cut into passes of at most ``chunk`` blocks a side,
    it gives the one-pass output bit for bit, with no pass over more than its bound."""
    prior = resolve(None, kind="occupancy")
    sizes: list[int] = []

    class Sized:
        radius = prior.radius

        def occupancy(self, features: np.ndarray) -> np.ndarray:
            sizes.append(features.shape[1] * features.shape[2])
            return prior.occupancy(features)

    walk = _walk((150, 170), 3, 2)
    one = ChangedTiles(prior, prior.radius, chunk=100)
    cut = ChangedTiles(Sized(), prior.radius, chunk=2)
    for features in walk:
        np.testing.assert_array_equal(cut.occupancy(features), one.occupancy(features))
    assert cut.passes > one.passes and max(sizes) <= (2 * 32 + 2 * 23) ** 2
    with pytest.raises(ConfigError, match="chunk"):
        ChangedTiles(prior, 23, chunk=0)


def test_a_radius_below_the_networks_misses_changes() -> None:
    """The check above can fail: grown by too little, the kept blocks go stale."""
    prior = resolve(None, kind="occupancy")
    tiles = ChangedTiles(prior, 0, tile=32)
    errors = [
        np.abs(tiles.occupancy(features) - prior.occupancy(features)).max()
        for features in _walk((150, 170), 8, 0)
    ]
    assert max(errors) > 1e-3


def test_unchanged_features_cost_no_pass_and_a_new_shape_starts_afresh() -> None:
    prior = resolve(None, kind="occupancy")
    tiles = ChangedTiles(prior, 23)
    features = _walk((64, 64), 1, 1)[0]
    first = tiles.occupancy(features)
    passes = tiles.passes
    np.testing.assert_array_equal(tiles.occupancy(features), first)
    assert tiles.passes == passes
    other = _walk((40, 50), 1, 1)[0]
    np.testing.assert_allclose(tiles.occupancy(other), prior.occupancy(other), atol=1e-5)
    with pytest.raises(ConfigError, match="radius"):
        ChangedTiles(prior, -1)


@pytest.mark.parametrize("check", [None, 10.0])
def test_the_kept_cost_array_is_the_whole_maps_at_every_step(
    monkeypatch: pytest.MonkeyPatch, check: float | None
) -> None:
    """The occupancy rule brings its cost array up to date only where it can have changed (the
    last window, the blocks the prior redid; everything when the self-check moved the weight):
    at every step it equals the whole-map ``cell_costs`` bit for bit."""
    import imipath.planners.imipath_plus as plus
    from imipath.grid.generators import generate_map
    from imipath.grid.sampling import sample_query
    from imipath.planners.occupancy import OccupancyLocalPlanner
    from imipath.search.expected_cost import cell_costs

    rng = np.random.default_rng(3)
    grid = generate_map("forest", (150, 140), rng=rng)
    start, goal = sample_query(grid, rng=rng, min_distance=60)
    monkeypatch.setattr(plus, "WHOLE_MAP_SIDE", 128)
    planner = plus.ImiPathAStarLocalPlus(prior="occupancy", check=check, max_steps=120)
    local = planner.make_local()
    assert isinstance(local, OccupancyLocalPlanner)
    decide, steps = local.decide, []

    def checked(ctx):  # type: ignore[no-untyped-def]
        out = decide(ctx)
        k = ctx.knowledge
        p = local.p.copy()
        p[k.seen] = k.seen_blocked[k.seen]
        p[goal] = 0.0
        whole = cell_costs(k.seen, k.seen_blocked, p, lam=local.lam * local.trust, kind=local.risk)
        assert np.array_equal(local.cost, whole), len(steps)
        steps.append(local.trust)
        return out

    local.decide = checked  # type: ignore[method-assign]
    planner.run_local(local, grid, start, goal)
    assert len(steps) > 50 and isinstance(local._net, ChangedTiles)
    assert (len(set(steps)) > 1) == (check is not None)  # the weight moved with the check
