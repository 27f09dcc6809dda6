"""ImiPath_A*_Local and ImiPath_A*_Global (spec §7): prior-guided A* under the view and global."""

from __future__ import annotations

import pickle
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pytest
from oracle import solvable_instance

from imipath.errors import ConfigError
from imipath.grid.core import Cell
from imipath.grid.paths import check_path
from imipath.observe.encode import ObservationEncoder
from imipath.observe.window import Knowledge
from imipath.planners import make_planner
from imipath.planners.engine.online import LocalContext, LocalDecision, run_episode
from imipath.planners.engine.result import Status
from imipath.planners.imipath_astar import (
    ImiPathAStarGlobal,
    ImiPathAStarLocal,
    ImiPathAStarLocalPlanner,
)
from imipath.prior import PriorCache
from imipath.prior.fusion import FUSIONS, fusion_term
from imipath.search.dijkstra import distance_field, optimal_moves


@dataclass(frozen=True, kw_only=True)
class _RecordingEncoder(ObservationEncoder):
    """The real encoder, remembering the map cell behind every observation it builds."""

    cells: dict[bytes, Cell] = field(default_factory=dict, compare=False, repr=False)

    def encode(self, window: np.ndarray, position: Cell, *args: Any, **kw: Any) -> np.ndarray:
        obs = super().encode(window, position, *args, **kw)
        self.cells[obs.tobytes()] = (int(position[0]), int(position[1]))
        return obs


class _OraclePrior:
    """A fake prior that puts ~all mass on one optimal move toward ``target`` on ``grid``.

    ``grid``/``target``/``offset`` may be swapped between calls (the local test points them at
    the current window and ``g_local``). Cells the field cannot rank get a uniform row.
    """

    def __init__(self, grid: np.ndarray, target: Cell, fov: int = 11) -> None:
        self.encoder = _RecordingEncoder(fov=fov)
        self.offset: Cell = (0, 0)
        self.aim(grid, target)
        self.calls = 0

    def aim(self, grid: np.ndarray, target: Cell, offset: Cell = (0, 0)) -> None:
        self.grid, self.offset = grid, offset
        self.field = distance_field(grid, target)

    def probs(self, obs: np.ndarray) -> np.ndarray:
        self.calls += 1
        out = np.full((obs.shape[0], 8), 1.0 / 8, dtype=np.float32)
        for b in range(obs.shape[0]):
            r, c = self.encoder.cells[obs[b].tobytes()]
            cell = (r - self.offset[0], c - self.offset[1])
            if not (0 <= cell[0] < self.grid.shape[0] and 0 <= cell[1] < self.grid.shape[1]):
                continue
            if self.grid[cell] or not np.isfinite(self.field[cell]):
                continue
            best = np.flatnonzero(optimal_moves(self.grid, self.field, cell))
            if len(best):
                out[b] = 1e-5 / 7
                out[b, best[0]] = 1.0 - 1e-5
        return out


class _LocalOracle(ImiPathAStarLocalPlanner):
    """Points the oracle at the current window and ``g_local`` before each search."""

    def decide(self, ctx: LocalContext) -> LocalDecision:
        assert isinstance(self.prior, _OraclePrior)
        self.prior.aim(ctx.window, ctx.to_window(ctx.g_local), ctx.origin)
        self.cache = self._new_cache()  # the oracle's answers depend on the aim
        return super().decide(ctx)


# --- equivalence with the classical planners ----------------------------------------------------


@pytest.mark.parametrize("seed", range(4))
def test_uniform_prior_rho_one_reproduces_astar_local_exactly(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(40):
        shape = (int(rng.integers(8, 36)), int(rng.integers(8, 36)))
        grid, start, goal = solvable_instance(rng, shape, float(rng.uniform(0.05, 0.4)))
        opts: dict[str, Any] = {
            "fov": int(rng.choice([5, 7, 11])),
            "corner_cutting": bool(rng.integers(2)),
            "escape": str(rng.choice(["seen", "none", "unvisited"])),
        }
        base = make_planner("astar_local", **opts).plan(grid, start, goal)
        ours = make_planner("imipath_astar_local", model="uniform", rho=1.0, **opts).plan(
            grid, start, goal
        )
        assert ours.status == base.status
        assert ours.path == base.path
        assert ours.explored == base.explored
        assert ours.replans == base.replans


@pytest.mark.parametrize("seed", range(2))
def test_uniform_prior_rho_one_reproduces_astar_global_exactly(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    for _ in range(25):
        shape = (int(rng.integers(5, 40)), int(rng.integers(5, 40)))
        grid, start, goal = solvable_instance(rng, shape, float(rng.uniform(0.0, 0.4)))
        cc = bool(rng.integers(2))
        base = make_planner("astar_global", corner_cutting=cc).plan(grid, start, goal)
        ours = make_planner(
            "imipath_astar_global", model="uniform", rho=1.0, corner_cutting=cc
        ).plan(grid, start, goal)
        assert ours.status == base.status == Status.SOLVED
        assert ours.path == base.path
        assert ours.explored == base.explored


def test_default_rho_changes_the_search() -> None:
    """rho = 0.5 with a uniform prior is a different (less greedy) search: more explored."""
    rng = np.random.default_rng(7)
    total = {0.5: 0, 1.0: 0}
    for _ in range(10):
        grid, start, goal = solvable_instance(rng, (24, 24), 0.2)
        for rho in total:
            r = make_planner("imipath_astar_local", model="uniform", rho=rho).plan(
                grid, start, goal
            )
            total[rho] += r.explored
    assert total[0.5] > total[1.0]


# --- a prior that knows the optimal move cuts the search ----------------------------------------


def test_oracle_prior_cuts_expansions_local() -> None:
    rng = np.random.default_rng(11)
    ours_total = base_total = 0
    for _ in range(12):
        grid, start, goal = solvable_instance(rng, (24, 24), 0.3)
        base = make_planner("astar_local").plan(grid, start, goal)
        prior = _OraclePrior(np.zeros((11, 11), dtype=bool), (5, 5))
        local = _LocalOracle(prior)
        ours = run_episode(grid, start, goal, local, name="oracle")
        if ours.status == Status.SOLVED:
            check_path(grid, ours.path, start, goal)
        ours_total += ours.explored
        base_total += base.explored
    assert ours_total < 0.8 * base_total


def test_oracle_prior_cuts_expansions_global_and_keeps_paths_optimal() -> None:
    """On FoV-scale maps (the paper's table) vs A*_Global; on larger maps vs the uniform prior.

    With ``rho = 0.5`` the heuristic is weak, so on long paths the bounded prior term (at most
    ``mu * log(1/eps)``) cannot keep A*_Global's count; it still cuts the count of the same rule
    without the prior.
    """
    rng = np.random.default_rng(12)
    totals = {"ours": 0, "astar_global": 0, "ours_big": 0, "uniform_big": 0}
    for size, ours_key, base_key in ((11, "ours", "astar_global"), (30, "ours_big", "uniform_big")):
        for _ in range(10):
            grid, start, goal = solvable_instance(rng, (size, size), 0.3)
            if size == 11:
                base = make_planner("astar_global").plan(grid, start, goal)
            else:
                base = ImiPathAStarGlobal(model="uniform").plan(grid, start, goal)
            ours = ImiPathAStarGlobal(model=_OraclePrior(grid, goal)).plan(grid, start, goal)
            assert ours.status == Status.SOLVED
            check_path(grid, ours.path, start, goal)
            assert ours.length == pytest.approx(distance_field(grid, goal)[start])
            totals[ours_key] += ours.explored
            totals[base_key] += base.explored
    assert totals["ours"] < 0.8 * totals["astar_global"]
    assert totals["ours_big"] < 0.7 * totals["uniform_big"]


# --- variants, caching, escape -----------------------------------------------------------------


@pytest.mark.parametrize("fusion", FUSIONS)
def test_fusion_variants_run_and_give_valid_paths(fusion: str) -> None:
    rng = np.random.default_rng(3)
    for _ in range(5):
        grid, start, goal = solvable_instance(rng, (20, 20), 0.2)
        oracle = _OraclePrior(grid, goal)
        r = make_planner("imipath_astar_local", model=oracle, fusion=fusion).plan(grid, start, goal)
        assert r.status in (Status.SOLVED, Status.STALLED, Status.MAX_STEPS)
        check_path(grid, r.path, start, r.path[-1])
        if r.status == Status.SOLVED:
            check_path(grid, r.path, start, goal)
        assert r.info["options"]["fusion"] == fusion
        g = ImiPathAStarGlobal(model=oracle, fusion=fusion).plan(grid, start, goal)
        check_path(grid, g.path, start, goal)


def test_registered_fusion_variants() -> None:
    assert make_planner("imipath_astar_local_f1", model="uniform").fusion == "f1"  # type: ignore[attr-defined]
    assert make_planner("imipath_astar_local_f2", model="uniform").fusion == "f2"  # type: ignore[attr-defined]
    assert make_planner("imipath_astar_global_f1", model="uniform").fusion == "f1"  # type: ignore[attr-defined]
    assert make_planner("imipath_astar_global_f2", model="uniform").fusion == "f2"  # type: ignore[attr-defined]
    assert make_planner("imipath_astar_global", model="uniform").fusion == "f3"  # type: ignore[attr-defined]


def test_fusion_terms() -> None:
    phi = np.array([[0.5, 0.25, 0.25, 0, 0, 0, 0, 0]], dtype=np.float32)
    np.testing.assert_allclose(fusion_term(phi, "f3", 0.5, 1e-6)[0, 0], -0.5 * np.log(0.5 + 1e-6))
    np.testing.assert_allclose(fusion_term(phi, "f3", 0.5, 1e-6)[0, 3], -0.5 * np.log(1e-6))
    np.testing.assert_allclose(fusion_term(phi, "f2", 0.5, 1e-6)[0], 0.5 * (1 - phi[0]))
    np.testing.assert_allclose(fusion_term(phi, "f1", 0.5, 1e-6)[0], phi[0])


def test_cache_hits_across_replans_and_changes_nothing() -> None:
    rng = np.random.default_rng(5)
    grid, start, goal = solvable_instance(rng, (30, 30), 0.15)
    cached = ImiPathAStarLocalPlanner(_OraclePrior(grid, goal))
    plain = ImiPathAStarLocalPlanner(_OraclePrior(grid, goal), cache=False)
    a = run_episode(grid, start, goal, cached, name="a")
    b = run_episode(grid, start, goal, plain, name="b")
    assert (a.path, a.explored, a.status) == (b.path, b.explored, b.status)
    sa, sb = cached.cache.stats(), plain.cache.stats()
    assert sa.lookups == sb.lookups > 0
    assert sa.hits > 0 and sb.hits == 0
    assert sa.network_calls == sa.lookups - sa.hits < sb.network_calls


def test_cache_counts_and_rejects_bad_shapes() -> None:
    class Bad:
        encoder = ObservationEncoder()

        def probs(self, obs: np.ndarray) -> np.ndarray:
            return np.zeros((obs.shape[0], 3), dtype=np.float32)

    obs = np.zeros((4, 11, 11), dtype=np.float32)
    with pytest.raises(ConfigError, match="shape"):
        PriorCache(Bad(), lambda p: p).evaluate([obs])


def test_lookahead_batches_without_changing_the_result() -> None:
    rng = np.random.default_rng(8)
    grid, start, goal = solvable_instance(rng, (24, 24), 0.25)
    one = ImiPathAStarLocalPlanner(_OraclePrior(grid, goal))
    four = ImiPathAStarLocalPlanner(_OraclePrior(grid, goal), lookahead=4)
    a = run_episode(grid, start, goal, one, name="a")
    b = run_episode(grid, start, goal, four, name="b")
    assert (a.path, a.explored) == (b.path, b.explored)
    assert four.cache.stats().evaluated >= four.cache.stats().network_calls


def test_plan_records_prior_counters() -> None:
    grid = np.zeros((20, 20), dtype=bool)
    r = make_planner("imipath_astar_local", model="uniform").plan(grid, (0, 0), (19, 19))
    assert r.status == Status.SOLVED
    assert r.info["prior"]["lookups"] >= r.replans
    assert 0.0 <= r.info["prior"]["hit_rate"] <= 1.0
    pickle.loads(pickle.dumps(make_planner("imipath_astar_local", model="uniform")))


WALL = np.zeros((30, 30), dtype=bool)
WALL[15, 2:28] = True  # wider than the 11x11 view, across the goal direction


def test_prior_escape_leaves_a_wall_the_paper_rule_stalls_at() -> None:
    start, goal = (22, 15), (5, 15)
    paper = make_planner("imipath_astar_local_paper", model="uniform").plan(WALL, start, goal)
    assert paper.status == Status.STALLED  # a path exists: the rule stalled, nothing was proved
    oracle = _OraclePrior(WALL, goal)
    ours = make_planner("imipath_astar_local", model=oracle, escape="prior").plan(WALL, start, goal)
    assert ours.status == Status.SOLVED
    check_path(WALL, ours.path, start, goal)


def test_prior_escape_breaks_a_cycle() -> None:
    """Standing on a cell left before makes the cue stale: the prior then chooses the move."""
    grid = np.zeros((20, 20), dtype=bool)
    start, goal = (10, 2), (10, 17)
    inner = ImiPathAStarLocalPlanner(_OraclePrior(grid, goal), escape="prior")
    modes: list[bool] = []

    class Cycler:
        """Forces E then W (back onto the start), then lets ImiPath_A*_Local decide."""

        def reset(self, shape: Any, s: Cell, g: Cell, *, rng: np.random.Generator) -> None:
            inner.reset(shape, s, g, rng=rng)

        def decide(self, ctx: LocalContext) -> LocalDecision:
            if ctx.step < 2:
                return LocalDecision(move=2 if ctx.step == 0 else 6, explored=0)
            d = inner.decide(ctx)
            modes.append(inner._hit is not None)
            return d

    r = run_episode(grid, start, goal, Cycler(), name="x")
    assert r.status == Status.SOLVED
    assert modes[0]  # back on the start: prior mode
    assert not modes[-1]  # closer than the stale point: searching again


class _FixedPrior:
    """The same phi for every state (a constant favourite move)."""

    def __init__(self, phi: np.ndarray, fov: int = 11) -> None:
        self.encoder = ObservationEncoder(fov=fov)
        self.phi = np.asarray(phi, dtype=np.float32)

    def probs(self, obs: np.ndarray) -> np.ndarray:
        return np.repeat(self.phi[None], len(obs), axis=0)


def test_visit_weight_steers_the_prior_mode_off_visited_cells() -> None:
    """In the prior mode a move into a cell visited twice loses against a fresh cell."""
    grid = np.zeros((15, 15), dtype=bool)
    phi = np.full(8, 0.01, dtype=np.float32)
    phi[2], phi[4] = 0.5, 0.3  # E preferred over S
    here = (7, 7)
    trajectory = ((7, 8), (7, 7), (7, 8), (7, 7))  # E of the agent visited twice
    window = grid[2:13, 2:13]
    ctx = LocalContext(
        position=here,
        start=trajectory[0],
        goal=(7, 14),
        step=3,
        window=window,
        origin=(2, 2),
        knowledge=Knowledge(grid.shape, 11, "none"),
        trajectory=trajectory,
        corner_cutting=False,
    )
    assert ctx.reachable.all() and ctx.g_local == (7, 12)
    ctx.knowledge.observe(window, here)
    moves = {}
    for weight in (0.0, 0.5):
        local = ImiPathAStarLocalPlanner(_FixedPrior(phi), escape="prior", visit_weight=weight)
        local.reset(grid.shape, trajectory[0], (7, 14), rng=np.random.default_rng(0))
        moves[weight] = local.decide(ctx).move
    assert moves[0.0] == 2  # the prior alone: E, back onto the visited cell
    assert moves[0.5] == 4  # 0.5 * 2 visits > the prior's margin -0.5 log(0.3/0.5) = 0.26: S


# --- options ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("rho", -1.0),
        ("mu", float("nan")),
        ("eps", 0.0),
        ("fusion", "f4"),
        ("escape", "jump"),
        ("lookahead", 0),
        ("visit_weight", -0.5),
        ("visit_weight", float("inf")),
        ("model", "no/such/file.safetensors"),
        ("model", 3),
        ("fov", 4),
        ("memory", "all"),
        ("local_goal", "g"),
        ("recovery_prior", 1),
        ("accumulate", "yes"),
    ],
)
def test_bad_options_are_config_errors(option: str, value: object) -> None:
    with pytest.raises(ConfigError, match=option if option != "model" else "model"):
        ImiPathAStarLocal(**{option: value})  # type: ignore[arg-type]


def test_bad_global_options_are_config_errors() -> None:
    with pytest.raises(ConfigError):
        ImiPathAStarGlobal(fusion="x")
    with pytest.raises(ConfigError):
        ImiPathAStarGlobal(corner_cutting="yes")  # type: ignore[arg-type]


def test_prior_for_another_window_is_refused() -> None:
    grid = np.zeros((12, 12), dtype=bool)
    planner = ImiPathAStarLocal(fov=7, model=_OraclePrior(grid, (11, 11), fov=11))
    with pytest.raises(ConfigError, match="fov"):
        planner.plan(grid, (0, 0), (11, 11))


def test_the_paper_rule_says_no_path_only_where_none_exists() -> None:
    start, goal = (22, 15), (5, 15)
    closed = WALL.copy()
    closed[15, :] = True  # the wall now spans the map: the goal is out of reach
    paper = make_planner("imipath_astar_local_paper", model="uniform")
    assert paper.plan(closed, start, goal).status == Status.NO_PATH
    assert paper.plan(WALL, start, goal).status == Status.STALLED
    assert make_planner("astar_global").plan(WALL, start, goal).status == Status.SOLVED
