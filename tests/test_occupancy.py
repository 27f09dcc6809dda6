"""The occupancy rule of ImiPath+: expected-cost search, its ends, and the planner."""

from __future__ import annotations

import numpy as np
import pytest
from oracle import ascii_map, solvable_instance

from imipath.errors import ConfigError
from imipath.grid.paths import check_path
from imipath.planners import Status, make_planner
from imipath.planners.imipath_plus import ImiPathAStarLocalPlus
from imipath.planners.occupancy import OccupancyLocalPlanner
from imipath.prior.occupancy import FreespaceOccupancy, NoisyOracleOccupancy, OracleOccupancy
from imipath.search.astar import astar
from imipath.search.expected_cost import RISK_CAP, cell_costs, expected_astar, risk

TWIN = "imipath_astar_local_plus@prior=occupancy@model=uniform"


def test_risk_functions() -> None:
    p = np.array([0.0, 0.5, 0.9, 1.0])
    assert risk(p, "odds").tolist()[:3] == pytest.approx([0.0, 1.0, 9.0])
    assert risk(p, "log")[1] == pytest.approx(np.log(2.0))
    assert np.isinf(risk(p, "odds")[3]) and np.isinf(risk(p, "log")[3])
    assert risk(np.array([1 - 1e-12]), "odds")[0] == RISK_CAP
    with pytest.raises(ConfigError, match="risk"):
        risk(p, "square")


def test_cell_costs_follow_the_seen_map() -> None:
    known = np.array([[True, True, False, False]])
    blocked = np.array([[False, True, True, False]])  # blocked is read only where known
    c = cell_costs(known, blocked, np.array([[0.3, 0.3, 0.5, 1.0]]), lam=2.0, tie=0.0)
    assert c[0, 0] == 1.0 and np.isinf(c[0, 1])
    assert c[0, 2] == pytest.approx(3.0) and np.isinf(c[0, 3])


def test_expected_cost_avoids_a_likely_wall() -> None:
    # unknown middle row: the direct route crosses cells of p = 0.9, the detour cells of p = 0
    known = np.zeros((5, 5), dtype=bool)
    known[0] = known[4] = True
    p = np.zeros((5, 5))
    p[1:4, 1:4] = 0.9
    path, _, _ = expected_astar(cell_costs(known, known & False, p), (0, 2), (4, 2))
    assert not any(1 <= r <= 3 and 1 <= c <= 3 for r, c in path)  # around the risky block
    free, _, _ = expected_astar(cell_costs(known, known & False, None), (0, 2), (4, 2))
    assert len(free) == 5  # p = 0: straight through


@pytest.mark.parametrize("seed", range(6))
def test_search_ends_freespace_and_oracle(seed: int) -> None:
    grid, start, goal = solvable_instance(np.random.default_rng(seed), (20, 20), 0.3, 30)
    known = np.random.default_rng(50 + seed).random(grid.shape) < 0.4
    known[start] = known[goal] = True
    belief = grid & known
    _, cost0, _ = expected_astar(cell_costs(known, grid, None, tie=0.0), start, goal)
    assert cost0 == pytest.approx(astar(belief, start, goal).length)
    oracle = cell_costs(known, grid, grid.astype(float), tie=0.0)
    path, cost1, _ = expected_astar(oracle, start, goal)
    assert cost1 == pytest.approx(astar(grid, start, goal).length)
    check_path(grid, path, start, goal)


@pytest.mark.parametrize("seed", range(8))
def test_oracle_prior_walks_the_full_map_optimum(seed: int) -> None:
    grid, start, goal = solvable_instance(np.random.default_rng(seed), (24, 24), 0.3, 40)
    result = ImiPathAStarLocalPlus(prior="occupancy", model=OracleOccupancy(grid)).plan(
        grid, start, goal
    )
    assert result.status == Status.SOLVED
    check_path(grid, result.path, start, goal)
    assert result.length == pytest.approx(
        make_planner("astar_global").plan(grid, start, goal).length
    )


def test_the_twin_is_the_freespace_planner() -> None:
    """``model="uniform"`` is ``p = 0``, the same moves as an explicit freespace prior; it is
    complete and within a few percent of A*_Local on random maps (the suites: docs/occupancy.md)."""
    twin = make_planner(TWIN)
    explicit = ImiPathAStarLocalPlus(prior="occupancy", model=FreespaceOccupancy())
    al = make_planner("astar_local")
    ours, base = [], []
    for seed in range(12):
        grid, start, goal = solvable_instance(np.random.default_rng(seed), (30, 30), 0.25, 60)
        a = twin.plan(grid, start, goal)
        assert a.path == explicit.plan(grid, start, goal).path
        assert a.status == Status.SOLVED
        check_path(grid, a.path, start, goal)
        ours.append(a.length)
        base.append(al.plan(grid, start, goal).length)
    assert 0.9 < sum(ours) / sum(base) < 1.05  # 0.969 on these noise maps


def test_the_prior_changes_the_route() -> None:
    # a wall with a gap on the left, the goal straight below: the oracle goes for the gap at once
    grid = ascii_map(
        """
        ...............
        ...............
        ...............
        ...............
        ...............
        ...............
        ...............
        ..#############
        ...............
        ...............
        ...............
        ...............
        ...............
        .......G.......
        """
    )
    grid[13, 7] = False
    start, goal = (0, 10), (13, 7)
    twin = make_planner(TWIN, fov=3).plan(grid, start, goal)
    oracle = ImiPathAStarLocalPlus(prior="occupancy", model=OracleOccupancy(grid), fov=3)
    seen = oracle.plan(grid, start, goal)
    assert seen.length < twin.length
    assert seen.length == pytest.approx(astar(grid, start, goal).length)


def test_noisy_oracle_is_calibrated_and_spans_its_ends() -> None:
    rng = np.random.default_rng(0)
    grid = rng.random((200, 200)) < 0.3
    exact = NoisyOracleOccupancy(grid, 1.0, 0.3, rng=rng).p
    assert np.array_equal(exact, grid.astype(np.float32))
    flat = NoisyOracleOccupancy(grid, 0.5, 0.3, rng=rng).p
    assert np.allclose(flat, 0.3)
    noisy = NoisyOracleOccupancy(grid, 0.8, 0.3, rng=rng).p
    for level in np.unique(noisy):
        assert grid[noisy == level].mean() == pytest.approx(level, abs=0.02)
    with pytest.raises(ConfigError):
        NoisyOracleOccupancy(grid, 0.4, 0.3, rng=rng)


def test_the_spec_and_the_default_rows() -> None:
    """The occupancy rule is the plus planner's default (chosen on validation maps held out by
    content), without the self-check; the move field is ``@prior=moves``."""
    occ = make_planner("imipath_astar_local_plus")
    assert isinstance(occ, ImiPathAStarLocalPlus)
    assert (occ.prior, occ.lam, occ.risk, occ.recovery) == ("occupancy", 1.0, "odds", "plan")
    assert occ.check is None
    moves = make_planner("imipath_astar_local_plus@prior=moves")
    assert isinstance(moves, ImiPathAStarLocalPlus)
    assert (moves.prior, moves.recovery) == ("moves", "seen")
    grid, start, goal = solvable_instance(np.random.default_rng(3), (20, 20), 0.25, 40)
    explicit = make_planner("imipath_astar_local_plus@prior=occupancy").plan(grid, start, goal)
    assert explicit.path == occ.plan(grid, start, goal).path
    result = occ.plan(grid, start, goal)
    assert result.status == Status.SOLVED
    check_path(grid, result.path, start, goal)
    calls = result.info["prior"]["network_calls"]
    assert 1 <= calls <= result.info["prior"]["searches"] <= result.steps
    with pytest.raises(ConfigError):
        make_planner("imipath_astar_local_plus@prior=occupancy@risk=square")


def test_refresh_cadence() -> None:
    """``refresh=obstacle`` computes the prior again only on newly seen blocked cells,
    ``refresh=seen`` on any newly seen cell: never fewer calls, and on an open map just one."""
    counted: list[int] = []

    class Counting(FreespaceOccupancy):
        def occupancy(self, features: np.ndarray) -> np.ndarray:
            counted.append(1)
            return super().occupancy(features)

    open_map = np.zeros((20, 20), dtype=bool)
    for refresh, most in (("obstacle", 1), ("seen", 20)):
        counted.clear()
        planner = ImiPathAStarLocalPlus(prior="occupancy", model=Counting(), refresh=refresh)
        result = planner.plan(open_map, (0, 0), (19, 19))
        assert result.info["prior"]["network_calls"] == len(counted)
        assert 1 <= len(counted) <= most
    assert len(counted) > 1  # "seen" refreshed as the view moved


class _Inverted(OracleOccupancy):
    """The true map's complement: confidently wrong at every cell."""

    def occupancy(self, features: np.ndarray) -> np.ndarray:
        return 1.0 - super().occupancy(features)


def test_self_check_scores_what_the_prior_said_before_the_cells_were_seen() -> None:
    """The self-check's sums by hand: the base rate is the Laplace density of the cells seen
    before, and the trust moves from 1 to the Brier skill over it as cells are checked."""
    local = OccupancyLocalPlanner(FreespaceOccupancy(), lam=1.0, risk="odds", check=2.0)
    local.reset((4, 4), (0, 0), (3, 3), rng=np.random.default_rng(0))
    assert local.trust == 1.0  # no evidence yet: full trust
    # seen before: 2 cells, 1 blocked -> base (1 + 1) / (2 + 2)
    local._score(np.array([0.9, 0.2], dtype=np.float32), np.array([True, False]), 2, 1)
    assert local.checked == 2
    assert local.error_prior == pytest.approx(0.1**2 + 0.2**2)
    assert local.error_base == pytest.approx(2 * 0.5**2)
    skill = 1 - (0.01 + 0.04) / 0.5
    assert local.trust == pytest.approx((2 + 2 * skill) / (2 + 2))
    local._score(np.array([1.0, 1.0]), np.array([False, False]), 2, 1)  # two confident misses
    assert local.trust == pytest.approx(2 / (2 + 4))  # worse than the density: skill 0
    assert OccupancyLocalPlanner(FreespaceOccupancy(), lam=1.0, risk="odds").trust == 1.0


@pytest.mark.parametrize("seed", range(4))
def test_self_check_keeps_the_oracle_and_drops_a_wrong_prior(seed: int) -> None:
    """With the self-check, the true map keeps full trust and still walks the
    full map's optimum; a prior that says the opposite of the map at every cell loses its
    weight as the cells come into view (without the self-check it keeps it, and the rule still
    reaches the goal: where the prior's certain walls cut the goal off it plans on the seen map
    alone)."""
    grid, start, goal = solvable_instance(np.random.default_rng(seed), (24, 24), 0.3, 40)
    oracle = make_planner("imipath_astar_local_plus@check=50", model=OracleOccupancy(grid))
    sure = oracle.plan(grid, start, goal)
    assert sure.info["prior"]["trust"] == 1.0
    assert sure.length == pytest.approx(astar(grid, start, goal).length)
    wrong = ImiPathAStarLocalPlus(prior="occupancy", model=_Inverted(grid), check=0)
    result = wrong.plan(grid, start, goal)
    assert result.status == Status.SOLVED
    check_path(grid, result.path, start, goal)
    assert result.info["prior"]["checked"] > 0
    assert result.info["prior"]["trust"] == 0.0
    unchecked = ImiPathAStarLocalPlus(prior="occupancy", model=_Inverted(grid), check=None)
    kept = unchecked.plan(grid, start, goal)
    assert kept.info["prior"]["trust"] == 1.0
    # its p = 1 on every free cell cuts the goal off; the seen map alone still gets there
    assert kept.status == Status.SOLVED
    check_path(grid, kept.path, start, goal)


def test_self_check_spec() -> None:
    plain = make_planner("imipath_astar_local_plus@check=none@lam=0.5")
    assert isinstance(plain, ImiPathAStarLocalPlus) and (plain.check, plain.lam) == (None, 0.5)
    spec = make_planner("imipath_astar_local_plus@prior=occupancy@check=10")
    assert isinstance(spec, ImiPathAStarLocalPlus) and (spec.check, spec.lam) == (10.0, 1.0)
    with pytest.raises(ConfigError):
        make_planner("imipath_astar_local_plus@prior=occupancy@check=-1")
