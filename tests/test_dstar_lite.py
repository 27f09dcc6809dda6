"""D* Lite under the partial view: optimality with full knowledge, completeness, proofs of no path.

The oracle is Dijkstra (scipy.sparse.csgraph) on a graph built here from the move rules.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from imipath.errors import ConfigError
from imipath.grid.core import Cell, move_allowed
from imipath.grid.moves import MOVE_COST, MOVES, NUM_MOVES
from imipath.grid.paths import check_path, path_length
from imipath.planners import Status, make_planner
from imipath.planners.dstar_lite import DStarLite, DStarLiteSearch

Instance = tuple[np.ndarray, Cell, Cell]


def _parse(text: str) -> np.ndarray:
    return np.array([[ch == "#" for ch in line] for line in text.split()], dtype=bool)


def _distances(grid: np.ndarray, goal: Cell, *, corner_cutting: bool = False) -> np.ndarray:
    """Exact cost-to-goal of every cell, ``(H, W)``, inf = unreachable (Dijkstra)."""
    h, w = grid.shape
    rows, cols, cost = [], [], []
    for r in range(h):
        for c in range(w):
            for k in range(NUM_MOVES):
                if not grid[r, c] and move_allowed(grid, (r, c), k, corner_cutting=corner_cutting):
                    rows.append(r * w + c)
                    cols.append((r + int(MOVES[k, 0])) * w + c + int(MOVES[k, 1]))
                    cost.append(float(MOVE_COST[k]))
    graph = coo_matrix((cost, (rows, cols)), shape=(h * w, h * w)).tocsr()
    # Moves are symmetric, so distances from the goal are distances to it.
    return np.asarray(dijkstra(graph, indices=goal[0] * w + goal[1])).reshape(h, w)


def _random_instance(seed: int, h: int, w: int, density: float) -> Instance | None:
    rng = np.random.default_rng(seed)
    grid = rng.random((h, w)) < density
    free = np.argwhere(~grid)
    if len(free) == 0:
        return None
    a, b = free[rng.integers(len(free))], free[rng.integers(len(free))]
    return grid, (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))


instances = st.builds(
    _random_instance,
    seed=st.integers(0, 2**32 - 1),
    h=st.integers(1, 20),
    w=st.integers(1, 20),
    density=st.floats(0.0, 0.4),
).filter(lambda x: x is not None)

SETTINGS = settings(
    max_examples=80, deadline=None, suppress_health_check=[HealthCheck.filter_too_much]
)


@SETTINGS
@given(instance=instances, corner_cutting=st.booleans())
def test_full_knowledge_gives_the_optimal_length(instance: Instance, corner_cutting: bool) -> None:
    grid, start, goal = instance
    optimal = _distances(grid, goal, corner_cutting=corner_cutting)[start]
    fov = 2 * max(grid.shape) + 1  # the first window shows the whole map
    result = DStarLite(fov=fov, corner_cutting=corner_cutting).plan(grid, start, goal)
    if math.isinf(optimal):
        assert result.status is Status.NO_PATH
        assert result.path == (start,)
        return
    assert result.status is Status.SOLVED
    check_path(grid, result.path, start, goal, corner_cutting=corner_cutting)
    assert result.length == pytest.approx(optimal, abs=1e-9)
    assert result.length == pytest.approx(path_length(result.path), abs=1e-12)
    # Nothing new is ever seen, so only the first decision searches.
    assert result.replans == result.steps
    assert (result.explored > 0) == (start != goal)


def _check_partial_view(grid: np.ndarray, start: Cell, goal: Cell, corner_cutting: bool) -> None:
    optimal = _distances(grid, goal, corner_cutting=corner_cutting)[start]
    result = DStarLite(corner_cutting=corner_cutting).plan(grid, start, goal)
    check_path(grid, result.path, start, corner_cutting=corner_cutting)
    if math.isinf(optimal):
        # The belief is optimistic, so the goal stays "reachable" until the view proves it is not.
        assert result.status is Status.NO_PATH
        assert result.steps < grid.size
        assert result.replans == result.steps + 1  # the last decision found no move
    else:
        assert result.status is Status.SOLVED
        check_path(grid, result.path, start, goal, corner_cutting=corner_cutting)
        assert result.length >= optimal - 1e-9


@SETTINGS
@given(instance=instances, corner_cutting=st.booleans())
def test_partial_view_reaches_reachable_goals(instance: Instance, corner_cutting: bool) -> None:
    _check_partial_view(*instance, corner_cutting)


@pytest.mark.parametrize("seed", range(6))
def test_partial_view_on_30x30_maps(seed: int) -> None:
    instance = _random_instance(seed, 30, 30, 0.2 + 0.03 * seed)
    assert instance is not None
    _check_partial_view(*instance, False)


def test_walled_off_goal_is_no_path() -> None:
    grid = _parse(
        """
        ....................
        ....................
        ....................
        ....................
        .............#####..
        .............#...#..
        .............#...#..
        .............#####..
        """
    )
    result = DStarLite().plan(grid, (0, 0), (5, 15))
    assert result.status is Status.NO_PATH
    assert result.replans == result.steps + 1
    check_path(grid, result.path, (0, 0))
    # The agent only stops once it has seen the whole ring (within 5 cells of it).
    last = result.path[-1]
    assert max(abs(last[0] - 5), abs(last[1] - 15)) <= 5 + 2


def test_corner_rule_changes_the_path() -> None:
    # Corner cutting never changes what is reachable (a legal cut has a free side), only lengths.
    grid = _parse(
        """
        .#.
        ...
        """
    )
    strict = DStarLite(fov=3).plan(grid, (0, 0), (1, 1))
    assert strict.path == ((0, 0), (1, 0), (1, 1))
    cut = DStarLite(fov=3, corner_cutting=True).plan(grid, (0, 0), (1, 1))
    assert cut.path == ((0, 0), (1, 1))
    check_path(grid, cut.path, (0, 0), (1, 1), corner_cutting=True)


def test_a_side_cell_removes_the_diagonal_edge() -> None:
    belief = np.zeros((2, 2), dtype=bool)
    search = DStarLiteSearch(belief, (0, 0), (1, 1))
    search.compute_shortest_path()
    assert search.cost_to_goal((0, 0)) == pytest.approx(math.sqrt(2.0))
    belief[0, 1] = True  # not on the path, but beside its only (diagonal) edge
    assert search.update_belief(belief) == [(0, 1)]
    search.compute_shortest_path()
    assert search.cost_to_goal((0, 0)) == pytest.approx(2.0)
    assert search.path() == ((0, 0), (1, 0), (1, 1))


@SETTINGS
@given(
    seed=st.integers(0, 2**32 - 1),
    size=st.integers(2, 16),
    corner_cutting=st.booleans(),
)
def test_incremental_search_matches_dijkstra(seed: int, size: int, corner_cutting: bool) -> None:
    """Reveal obstacles batch by batch while the agent walks; g stays exact at the agent."""
    rng = np.random.default_rng(seed)
    truth = rng.random((size, size)) < 0.35
    start, goal = (0, 0), (size - 1, size - 1)
    truth[start] = truth[goal] = False
    belief = np.zeros_like(truth)
    search = DStarLiteSearch(belief, start, goal, corner_cutting=corner_cutting)
    search.compute_shortest_path()
    pos = start
    order = rng.permutation(np.argwhere(truth))
    for batch in np.array_split(order, min(len(order), 5)) if len(order) else []:
        belief[batch[:, 0], batch[:, 1]] = True
        search.move_to(pos)
        search.update_belief(belief)
        search.compute_shortest_path()
        exact = _distances(belief, goal, corner_cutting=corner_cutting)
        assert search.cost_to_goal(pos) == pytest.approx(exact[pos], abs=1e-9)
        plan = search.path()
        if math.isinf(exact[pos]):
            assert search.next_move() is None
            break
        check_path(belief, plan, pos, goal, corner_cutting=corner_cutting)
        assert path_length(plan) == pytest.approx(exact[pos], abs=1e-9)
        if len(plan) > 1:
            pos = plan[1]  # walk one step along the current plan


def test_deterministic() -> None:
    instance = _random_instance(3, 30, 30, 0.25)
    assert instance is not None
    planner = DStarLite()
    first = planner.plan(*instance, rng=np.random.default_rng(1))
    second = planner.plan(*instance, rng=np.random.default_rng(2))
    assert first.path == second.path
    assert first.status is second.status
    assert first.explored == second.explored
    assert first.replans == second.replans


def test_options_and_name() -> None:
    planner = DStarLite()
    assert planner.name == "dstar_lite"
    assert planner.memory == "seen"
    assert planner.fov == 11
    assert planner.max_steps is None
    assert planner.corner_cutting is False
    assert make_planner("dstar_lite", fov=7) == DStarLite(fov=7)
    with pytest.raises(ConfigError, match="memory='seen'"):
        DStarLite(memory="none")
    with pytest.raises(ConfigError, match="memory='seen'"):
        make_planner("dstar_lite", memory="none")
    with pytest.raises(ConfigError):
        DStarLite(fov=4)


def test_max_steps_is_a_truncation() -> None:
    grid = np.zeros((10, 10), dtype=bool)
    result = DStarLite(max_steps=3).plan(grid, (0, 0), (9, 9))
    assert result.status is Status.MAX_STEPS
    assert result.steps == 3


def _walk(search: object, truth: np.ndarray, start: Cell, fov: int) -> list[tuple]:
    """Run one partial-view episode with a D* Lite search object; the trace of every step:
    ``(move, expanded, changed cells, g, rhs)``."""
    r = fov // 2
    belief = np.zeros_like(truth)
    pos, trace = start, []
    for _ in range(truth.size):
        rows = slice(max(pos[0] - r, 0), pos[0] + r + 1)
        cols = slice(max(pos[1] - r, 0), pos[1] + r + 1)
        belief[rows, cols] = truth[rows, cols]
        search.move_to(pos)  # type: ignore[attr-defined]
        changed = search.update_belief(belief)  # type: ignore[attr-defined]
        expanded = search.compute_shortest_path()  # type: ignore[attr-defined]
        move = search.next_move()  # type: ignore[attr-defined]
        trace.append((move, expanded, changed, search.g.copy(), search.rhs.copy()))  # type: ignore[attr-defined]
        if move is None or pos == search._cell(search.s_goal):  # type: ignore[attr-defined]
            break
        pos = (pos[0] + int(MOVES[move, 0]), pos[1] + int(MOVES[move, 1]))
    return trace


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    size=st.integers(2, 24),
    density=st.floats(0.0, 0.45),
    fov=st.sampled_from([3, 5, 11]),
    corner_cutting=st.booleans(),
)
def test_compiled_search_matches_the_reference_step_for_step(
    seed: int, size: int, density: float, fov: int, corner_cutting: bool
) -> None:
    """The compiled search and the pure-Python reference make the same moves, expand the same
    number of vertices and hold bit-identical ``g`` and ``rhs`` after every step."""
    from dstar_lite_reference import ReferenceDStarLite

    rng = np.random.default_rng(seed)
    truth = rng.random((size, size)) < density
    start, goal = (0, 0), (size - 1, size - 1)
    truth[start] = truth[goal] = False
    blank = np.zeros_like(truth)
    ours = DStarLiteSearch(blank, start, goal, corner_cutting=corner_cutting)
    ref = ReferenceDStarLite(blank, start, goal, corner_cutting=corner_cutting)
    assert ours.compute_shortest_path() == ref.compute_shortest_path()
    a, b = _walk(ours, truth, start, fov), _walk(ref, truth, start, fov)
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        assert x[:3] == y[:3]
        np.testing.assert_array_equal(x[3], y[3])
        np.testing.assert_array_equal(x[4], y[4])


def test_planner_paths_match_the_reference_on_30x30_maps() -> None:
    """Whole episodes through the planner, against the reference search swapped in."""
    import dstar_lite_reference

    from imipath.planners import dstar_lite as module

    for seed in range(8):
        instance = _random_instance(100 + seed, 30, 30, 0.3)
        assert instance is not None
        ours = DStarLite().plan(*instance)
        saved = module.DStarLiteSearch
        module.DStarLiteSearch = dstar_lite_reference.ReferenceDStarLite  # type: ignore[misc]
        try:
            ref = DStarLite().plan(*instance)
        finally:
            module.DStarLiteSearch = saved  # type: ignore[misc]
        assert (ours.path, ours.status, ours.explored) == (ref.path, ref.status, ref.explored)


def _weighted_distances(grid: np.ndarray, cost: np.ndarray, goal: Cell) -> np.ndarray:
    """Exact cost-to-goal with ``MOVE_COST[k] * cost[v]`` for entering ``v`` (Dijkstra on the
    reversed graph)."""
    h, w = grid.shape
    rows, cols, weights = [], [], []
    for r in range(h):
        for c in range(w):
            for k in range(NUM_MOVES):
                if not grid[r, c] and move_allowed(grid, (r, c), k, corner_cutting=False):
                    v = (r + int(MOVES[k, 0]), c + int(MOVES[k, 1]))
                    rows.append(v[0] * w + v[1])  # reversed edge v -> u
                    cols.append(r * w + c)
                    weights.append(float(MOVE_COST[k]) * float(cost[v]))
    graph = coo_matrix((weights, (rows, cols)), shape=(h * w, h * w)).tocsr()
    return np.asarray(dijkstra(graph, indices=goal[0] * w + goal[1])).reshape(h, w)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), size=st.integers(2, 14))
def test_cell_costs_give_exact_weighted_costs_to_goal(seed: int, size: int) -> None:
    """Dense per-cell costs (>= 1), changed along with the belief, keep ``rhs`` exact."""
    rng = np.random.default_rng(seed)
    truth = rng.random((size, size)) < 0.3
    start, goal = (0, 0), (size - 1, size - 1)
    truth[start] = truth[goal] = False
    cost = 1.0 + 3.0 * rng.random((size, size))
    search = DStarLiteSearch(np.zeros_like(truth), start, goal, cell_cost=cost)
    search.compute_shortest_path()
    exact = _weighted_distances(np.zeros_like(truth), cost, goal)
    assert search.cost_to_goal(start) == pytest.approx(exact[start], rel=1e-12)
    cost2 = np.where(rng.random((size, size)) < 0.5, cost, 1.0 + 5.0 * rng.random((size, size)))
    changed = search.update_belief(truth, cost2)
    assert len(changed) == int(((truth) | (cost2 != cost)).sum())
    search.compute_shortest_path()
    exact = _weighted_distances(truth, cost2, goal)
    assert search.cost_to_goal(start) == pytest.approx(exact[start], rel=1e-12)
    assert search.update_belief(truth) == []  # None keeps the current costs


@pytest.mark.parametrize("bad", [np.zeros((3, 3)), np.full((3, 3), np.nan), np.ones((2, 3))])
def test_bad_cell_costs_are_refused(bad: np.ndarray) -> None:
    with pytest.raises(ConfigError, match="cell_cost"):
        DStarLiteSearch(np.zeros((3, 3), dtype=bool), (0, 0), (2, 2), cell_cost=bad)


def test_tie_goal_takes_the_equal_move_nearest_the_goal() -> None:
    """From (0, 0) to (8, 4) on an empty map S and SE both start a shortest path: move order
    takes SE (index 3, before S at 4); ``tie="goal"`` too, its cell (1, 1) being nearer the goal.
    Toward (8, 0) only S is shortest, whatever the tie-break."""
    empty = np.zeros((9, 9), dtype=bool)
    for tie in ("order", "goal"):
        search = DStarLiteSearch(empty, (0, 0), (8, 4), tie=tie)
        search.compute_shortest_path()
        assert search.next_move() == 3
    search = DStarLiteSearch(empty, (0, 8), (8, 4), tie="order")
    search.compute_shortest_path()
    assert search.next_move() == 4  # S and SW tie; S comes first in move order
    search = DStarLiteSearch(empty, (0, 8), (8, 4), tie="goal")
    search.compute_shortest_path()
    assert search.next_move() == 5  # SW's cell (1, 7) is nearer (8, 4) than S's (1, 8)
    with pytest.raises(ConfigError, match="tie"):
        DStarLiteSearch(empty, (0, 0), (8, 4), tie="euclid")
    with pytest.raises(ConfigError, match="tie"):
        make_planner("dstar_lite@tie=euclid")


@pytest.mark.parametrize(("seed", "size", "density"), [(s, 20, 0.2) for s in range(1, 6)] + [
    (s, 60, 0.1) for s in range(5)
])  # fmt: skip
def test_tie_goal_moves_stay_shortest_and_nearest_the_goal(
    seed: int, size: int, density: float
) -> None:
    """Brute force against Dijkstra: along the whole ``tie="goal"`` path every move keeps a
    shortest path, and no other shortest move's cell is nearer the goal. On the long paths of
    the 60x60 maps equal costs summed in another order differ in the last bits, which the
    tie-break's tolerance must absorb."""
    grid = np.random.default_rng(seed).random((size, size)) < density
    start, goal = (0, 0), (size - 1, 5 * size // 8)  # across the map: many equal paths
    grid[start] = grid[goal] = False
    dist = _weighted_distances(grid, np.ones(grid.shape), goal)
    assert np.isfinite(dist[start])  # the seeds are chosen so that the goal is reachable
    search = DStarLiteSearch(grid, start, goal, tie="goal")
    search.compute_shortest_path()
    path = search.path()
    assert path[-1] == goal
    assert path_length(path) == pytest.approx(dist[start], rel=1e-12)
    for here, there in zip(path, path[1:], strict=False):
        best = []
        for k in range(NUM_MOVES):
            nxt = (here[0] + int(MOVES[k, 0]), here[1] + int(MOVES[k, 1]))
            if move_allowed(grid, here, k) and math.isclose(
                MOVE_COST[k] + dist[nxt], dist[here], rel_tol=1e-9
            ):
                best.append(math.dist(nxt, goal))
        assert math.dist(there, goal) == pytest.approx(min(best))
