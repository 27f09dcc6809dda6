"""The pieces of the compiled search core (imipath.search.astar) against oracles written here: the
heap against a sort by (f, -g, insertion), the padding against numpy's, the prior-term hook and
its ``accumulate`` rule against scipy's Dijkstra on the term-shifted move costs, and a border
exit and explored counts worked by hand."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from oracle import OFFSETS, oracle_distances
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from imipath.grid.core import diagonal_need
from imipath.search.astar import (
    EXHAUSTED,
    FOUND,
    NEEDS_TERM,
    RUN_FIELDS,
    _pop,
    _push,
    astar,
    best_first,
    pad_grid,
    search_core,
    start_search,
    trace,
)

SQRT2 = math.sqrt(2.0)


def test_the_heap_pops_by_lower_f_then_higher_g_then_earlier_insertion() -> None:
    rng = np.random.default_rng(7)
    entries = [
        (float(rng.integers(0, 4)), float(rng.integers(0, 3)), float(i), float(100 + i))
        for i in range(40)
    ]
    heap = np.empty((len(entries), 4), dtype=np.float64)
    for size, (f, g, counter, node) in enumerate(entries):
        _push(heap, size, f, g, counter, int(node))
    popped = [_pop(heap, size) for size in range(len(entries), 0, -1)]
    expected = [int(e[3]) for e in sorted(entries, key=lambda e: (e[0], -e[1], e[2]))]
    assert popped == expected


def test_padding_adds_a_blocked_border() -> None:
    grid = np.random.default_rng(1).random((3, 5)) < 0.4
    padded = pad_grid(grid)
    assert padded.dtype == np.bool_
    np.testing.assert_array_equal(padded, np.pad(grid, 1, constant_values=True).ravel())


def test_trace_walks_the_parent_moves_back() -> None:
    wp = 6  # a 4x4 map padded
    cells = [(0, 0), (0, 1), (1, 2), (2, 2), (3, 1)]
    parent = np.zeros(36, dtype=np.int8)
    for a, b in zip(cells[:-1], cells[1:], strict=True):
        parent[(b[0] + 1) * wp + b[1] + 1] = OFFSETS.index((b[0] - a[0], b[1] - a[1]))
    parent[1 * wp + 1] = 127  # the start's own entry is never read
    path = trace(parent, wp, 1 * wp + 1, 4 * wp + 2)
    assert path.tolist() == [list(c) for c in cells]
    assert trace(parent, wp, 7, 7).tolist() == [[0, 0]]


def test_explored_counts_by_hand() -> None:
    # open 3x3, corner to corner: the start and the centre are expanded, the goal is popped
    result = astar(np.zeros((3, 3), dtype=bool), (0, 0), (2, 2))
    assert result.path == ((0, 0), (1, 1), (2, 2)) and result.explored == 2
    assert result.length == pytest.approx(2 * SQRT2)
    # zero heuristic: every cell nearer than the goal, and the goal's tie that came first
    result = astar(np.zeros((1, 4), dtype=bool), (0, 0), (0, 3), heuristic="zero")
    assert result.explored == 3 and result.length == 3.0
    result = astar(np.zeros((1, 4), dtype=bool), (0, 0), (0, 3), heuristic="manhattan")
    assert result.explored == 3 and result.length == 3.0
    # weighted octile on an open 2x5 map runs straight along its row
    result = astar(np.zeros((2, 5), dtype=bool), (0, 0), (0, 4), weight=2.0)
    assert result.path == tuple((0, c) for c in range(5)) and result.explored == 4


@pytest.mark.parametrize("seed", range(6))
def test_search_core_matches_the_oracle_on_small_maps(seed: int) -> None:
    rng = np.random.default_rng(seed)
    grid = rng.random((6, 7)) < 0.3
    free = np.argwhere(~grid)
    for corner_cutting in (False, True):
        start = tuple(int(v) for v in free[0])
        best = oracle_distances(grid, start, corner_cutting=corner_cutting)
        for goal_arr in free[1::5]:
            goal = (int(goal_arr[0]), int(goal_arr[1]))
            for heuristic in ("octile", "zero"):
                result = astar(
                    grid, start, goal, heuristic=heuristic, corner_cutting=corner_cutting
                )
                assert result.found == math.isfinite(best[goal])
                if result.found:
                    assert result.length == pytest.approx(best[goal], abs=1e-9)
                    assert result.path[0] == start and result.path[-1] == goal


def _ints(
    grid: np.ndarray, goal: tuple[int, int] | None, *, kind: int, border_exit: int, hook: int
) -> np.ndarray:
    h, w = grid.shape
    wp = w + 2
    target = -1 if goal is None else (goal[0] + 1) * wp + goal[1] + 1
    gr, gc = (0, 0) if goal is None else (goal[0] + 1, goal[1] + 1)
    return np.array([wp, h, w, target, gr, gc, kind, 1, border_exit, hook, 0, 0, 0], np.int64)


def _run_hook(
    grid: np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int] | None,
    move_term: np.ndarray,
    *,
    accumulate: float,
    kind: int = 2,
    border_exit: int = 0,
) -> tuple[int, np.ndarray, np.ndarray, int]:
    """Run best_first with the hook, answering every stop with ``move_term``."""
    ints = _ints(grid, goal, kind=kind, border_exit=border_exit, hook=1)
    floats = np.array([1.0, accumulate])
    blocked = pad_grid(grid)
    g = np.full(blocked.shape[0], np.inf)
    parent = np.zeros(blocked.shape[0], dtype=np.int8)
    wp = grid.shape[1] + 2
    state, heap, run = start_search(blocked, (start[0] + 1) * wp + start[1] + 1, ints, floats, g)
    assert run.shape == (RUN_FIELDS,) and list(run[:3]) == [1, 1, 0]
    kids = np.empty((8, 3), dtype=np.float64)
    terms = np.zeros((1, 8), dtype=np.float64)
    ready = np.zeros(1, dtype=np.bool_)
    stops = 0
    while True:
        heap, status = best_first(state, g, parent, heap, run, kids, terms, ready, ints, floats)
        if status != NEEDS_TERM:
            return status, g, run, stops
        stops += 1
        assert 0 < run[4] <= 8
        terms[0] = move_term


def _shifted_dijkstra(grid: np.ndarray, start: tuple[int, int], add: np.ndarray) -> np.ndarray:
    """scipy's Dijkstra with move k costing its length + add[k] (no corner cutting)."""
    h, w = grid.shape
    rows, cols, cost = [], [], []
    for r in range(h):
        for c in range(w):
            if grid[r, c]:
                continue
            for k, (dr, dc) in enumerate(OFFSETS):
                rr, cc = r + dr, c + dc
                if not (0 <= rr < h and 0 <= cc < w) or grid[rr, cc]:
                    continue
                if dr and dc and (grid[r + dr, c] or grid[r, c + dc]):
                    continue
                rows.append(r * w + c)
                cols.append(rr * w + cc)
                cost.append((SQRT2 if dr and dc else 1.0) + add[k])
    graph = coo_matrix((cost, (rows, cols)), shape=(h * w, h * w)).tocsr()
    return dijkstra(graph, indices=start[0] * w + start[1]).reshape(h, w)


@pytest.mark.parametrize("kind", [0, 2])
@pytest.mark.parametrize("accumulate", [0.0, 0.5])
def test_accumulated_terms_are_path_costs(accumulate: float, kind: int) -> None:
    """With the octile heuristic (towards the padded corner: no target) or none, every cell
    ends closed at its cheapest cost, the terms being non-negative."""
    grid = np.random.default_rng(3).random((5, 6)) < 0.25
    grid[0, 0] = False
    term = np.array([0.0, 3.0, 0.25, 3.0, 0.0, 3.0, 0.5, 3.0])  # diagonals dear
    status, g, run, stops = _run_hook(grid, (0, 0), None, term, accumulate=accumulate, kind=kind)
    assert status == EXHAUSTED and stops > 0
    expected = _shifted_dijkstra(grid, (0, 0), term + accumulate)
    expected[0, 0] = 0.0
    np.testing.assert_allclose(g.reshape(7, 8)[1:-1, 1:-1], expected)


def test_a_zero_term_hook_search_is_the_plain_search() -> None:
    grid = np.random.default_rng(4).random((6, 6)) < 0.3
    grid[0, 0] = grid[5, 5] = False
    status, g, run, stops = _run_hook(
        grid, (0, 0), (5, 5), np.zeros(8), accumulate=math.nan, kind=0
    )
    blocked = pad_grid(grid)
    g_plain = np.full(blocked.shape[0], np.inf)
    parent = np.zeros(blocked.shape[0], dtype=np.int8)
    need = diagonal_need(corner_cutting=False)  # the MovingAI rule, as _ints gives the hook
    found, explored = search_core(blocked, 8, 9, 6 * 8 + 6, 0, 1.0, need, g_plain, parent)
    assert (status == FOUND) == found
    assert run[2] == explored and stops > 0
    np.testing.assert_array_equal(g, g_plain)


def test_a_paper_rule_term_shifts_the_order_but_not_the_cost() -> None:
    # open 3x3 from a corner, no target: with the paper's rule g stays the true cost...
    grid = np.zeros((3, 3), dtype=bool)
    term = np.array([0.0, 10.0, 0.0, 10.0, 0.0, 10.0, 0.0, 10.0])
    status, g, run, _ = _run_hook(grid, (0, 0), None, term, accumulate=math.nan)
    assert status == EXHAUSTED
    np.testing.assert_allclose(
        g.reshape(5, 5)[1:-1, 1:-1], oracle_distances(grid, (0, 0), corner_cutting=False)
    )
    # ...while with the term as a cost the diagonals are never worth it
    _, g_acc, _, _ = _run_hook(grid, (0, 0), None, term, accumulate=0.0)
    assert g_acc.reshape(5, 5)[3, 3] == 4.0


def test_the_border_exit_stops_at_the_first_border_cell_popped() -> None:
    # zero heuristic from the centre of an open 5x5: the start, 4 straight and 4 diagonal
    # neighbours are expanded; then (0, 2), the first cell at cost 2 inserted, is popped
    grid = np.zeros((5, 5), dtype=bool)
    status, g, run, _ = _run_hook(
        grid, (2, 2), None, np.zeros(8), accumulate=math.nan, border_exit=1
    )
    assert status == FOUND
    assert run[2] == 9 and run[3] == 1 * 7 + 3 and g[run[3]] == 2.0
    # on a 5x7 map (wp 9): from (2, 5) the first border cell popped is (2, 6), a column's,
    # after the start and (1, 5); from (3, 2) it is (4, 2), the last row's, after 3 cells
    wide = np.zeros((5, 7), dtype=bool)
    status, _, run, _ = _run_hook(
        wide, (2, 5), None, np.zeros(8), accumulate=math.nan, border_exit=1
    )
    assert status == FOUND and run[2] == 2 and run[3] == 3 * 9 + 7
    status, _, run, _ = _run_hook(
        wide, (3, 2), None, np.zeros(8), accumulate=math.nan, border_exit=1
    )
    assert status == FOUND and run[2] == 3 and run[3] == 5 * 9 + 3
    # without the exit, the whole map is searched
    status, _, run, _ = _run_hook(grid, (2, 2), None, np.zeros(8), accumulate=math.nan)
    assert status == EXHAUSTED and run[2] == 25 and run[0] == 0


CORRIDOR = np.array(
    [[ch == "#" for ch in row] for row in ["#########", "#.......#", "#######.#", "#.......#"]]
)


@pytest.mark.parametrize(
    ("start", "goal"),
    [
        ((0, 0), (0, 1)),  # both blocked
        ((4, 1), (4, 2)),  # one row below the map
        ((1, 9), (3, 9)),  # one column right of it
        ((1.5, 1), (3.5, 1)),
        ((1, 1.5), (3, 1.5)),
        ([1, 1, 1], [3, 1]),
        ((1, 1, 1), (3, 1)),
        (None, None),
        ("ab", "cd"),
        ([0, 0], [0, 1]),
    ],
)
def test_the_query_fast_path_refuses_what_the_full_check_refuses(
    start: object, goal: object
) -> None:
    from imipath.errors import QueryError

    with pytest.raises(QueryError):
        astar(CORRIDOR, start, goal)  # type: ignore[arg-type]


def test_the_wrapper_checks_its_options_and_grid() -> None:
    from imipath.errors import ConfigError, MapError
    from imipath.search.astar import astar_core

    with pytest.raises(MapError):
        astar(np.zeros((0, 3), dtype=bool), (0, 0), (0, 0))
    with pytest.raises(ConfigError) as err:
        astar(CORRIDOR, (1, 1), (3, 1), heuristic="euclid")
    assert str(err.value) == "unknown heuristic 'euclid'; choose one of: manhattan, octile, zero"
    with pytest.raises(ConfigError) as err:
        astar(CORRIDOR, (1, 1), (3, 1), weight=-0.5)
    assert str(err.value) == "weight must be a finite number >= 0, got -0.5"
    for weight in (0.0, 0.5):  # a weight below 1, down to 0, is accepted
        assert astar(CORRIDOR, (1, 1), (3, 1), weight=weight).length == 14.0
    assert astar(np.zeros((1, 1), dtype=bool), (0, 0), (0, 0)).path == ((0, 0),)
    walled = CORRIDOR.copy()
    walled[2, 7] = True
    found, path, length, explored = astar_core(walled, 1, 1, 3, 1, 0, 1.0, False)
    assert not found and length == math.inf and explored == 7
    assert path.shape == (0, 2) and path.dtype == np.int64


def _reference_astar(
    grid: np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    heuristic: str,
    weight: float,
    corner_cutting: bool,
    rows: np.ndarray | None = None,
    accumulate: float | None = None,
) -> tuple[bool, tuple[tuple[int, int], ...], float, int]:
    """A* written out with heapq: entries ordered by (f, -g, insertion), the corner rule of
    tests/oracle.py, ``explored`` = cells expanded before the goal is popped. With ``rows``
    ``(H, W, 8)``, move ``k`` out of cell ``m`` adds ``rows[m][k]`` to the child's ``f`` (the
    paper's rule), or with ``accumulate`` ``rows[m][k] + accumulate`` to its path cost."""
    import heapq

    h, w = grid.shape

    def blocked(r: int, c: int) -> bool:
        return not (0 <= r < h and 0 <= c < w) or bool(grid[r, c])

    def heur(cell: tuple[int, int]) -> float:
        if heuristic == "zero":
            return 0.0
        dr, dc = abs(cell[0] - goal[0]), abs(cell[1] - goal[1])
        if heuristic == "manhattan":
            return weight * (dr + dc)
        return weight * (max(dr, dc) + (math.sqrt(2.0) - 1.0) * min(dr, dc))

    g = {start: 0.0}
    parent: dict[tuple[int, int], tuple[int, int]] = {}
    closed: set[tuple[int, int]] = set()
    heap = [(heur(start), -0.0, 0, start)]
    counter, explored = 1, 0
    while heap:
        _, _, _, node = heapq.heappop(heap)
        if node in closed:
            continue
        closed.add(node)
        if node == goal:
            path = [node]
            while path[-1] != start:
                path.append(parent[path[-1]])
            return True, tuple(reversed(path)), g[goal], explored
        explored += 1
        for k, (dr, dc) in enumerate(OFFSETS):
            nb = (node[0] + dr, node[1] + dc)
            if blocked(*nb) or nb in closed:
                continue
            if dr and dc:
                sides = blocked(node[0] + dr, node[1]) + blocked(node[0], node[1] + dc)
                if sides >= (2 if corner_cutting else 1):
                    continue
            g_new = g[node] + (SQRT2 if dr and dc else 1.0)
            if g_new >= g.get(nb, math.inf):
                continue
            term = 0.0 if rows is None else float(rows[node][k])
            if accumulate is not None:
                g_new += term + accumulate
                if g_new >= g.get(nb, math.inf):
                    continue
                f_new = g_new + heur(nb)
            else:
                f_new = g_new + heur(nb) + term
            g[nb], parent[nb] = g_new, node
            heapq.heappush(heap, (f_new, -g_new, counter, nb))
            counter += 1
    return False, (), math.inf, explored


@pytest.mark.parametrize("heuristic", ["octile", "manhattan", "zero"])
def test_astar_expands_exactly_what_a_written_out_astar_expands(heuristic: str) -> None:
    rng = np.random.default_rng(11)
    maps = [rng.random((8, 8)) < 0.25 for _ in range(4)] + [np.zeros((20, 20), dtype=bool)]
    for grid in maps:
        free = [tuple(int(v) for v in cell) for cell in np.argwhere(~grid)]
        pairs = [(free[0], free[-1]), (free[len(free) // 2], free[1]), (free[-1], free[3])]
        for start, goal in pairs:
            for weight in (0.5, 1.0, 2.0):
                for corner_cutting in (False, True):
                    expected = _reference_astar(
                        grid, start, goal, heuristic, weight, corner_cutting
                    )
                    got = astar(
                        grid,
                        start,
                        goal,
                        heuristic=heuristic,
                        weight=weight,
                        corner_cutting=corner_cutting,
                    )
                    case = (start, goal, weight, corner_cutting)
                    assert (got.found, got.path, got.explored) == (
                        expected[0],
                        expected[1],
                        expected[3],
                    ), case
                    assert got.length == pytest.approx(expected[2], abs=1e-12), case


class _BlockRows:
    """A :class:`~imipath.search.prior_astar.CellTerms` over fixed ``(H, W, 8)`` rows, filled
    ``block x block`` cells at a time; counts the fills."""

    def __init__(self, rows: np.ndarray, block: int) -> None:
        self.rows, self.block, self.fills = rows, block, 0
        self.out = np.full_like(rows, np.nan)
        self.ready = np.zeros(rows.shape[:2], dtype=np.bool_)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        return self.out, self.ready

    def fill(self, cell: tuple[int, int]) -> None:
        b = self.block
        r, c = cell[0] // b * b, cell[1] // b * b
        assert not self.ready[cell]  # asked only for what is missing
        self.out[r : r + b, c : c + b] = self.rows[r : r + b, c : c + b]
        self.ready[r : r + b, c : c + b] = True
        self.fills += 1


class _NodeRows:
    """The same rows as a by-node :class:`~imipath.search.prior_astar.PriorTerms` keyed on the
    cell state."""

    def __init__(self, rows: np.ndarray) -> None:
        self.rows = rows

    def get(self, obs: np.ndarray) -> tuple[float, ...]:
        return tuple(self.rows[int(obs[0]), int(obs[1])].tolist())

    def peek(self, obs: np.ndarray) -> bool:
        return True

    def evaluate(self, batch: list[np.ndarray]) -> list[tuple[float, ...]]:
        return [self.get(obs) for obs in batch]


ROW_CASES = list(
    itertools.product(("random", "few", "zero"), ("octile", "manhattan", "zero"), (None, 0.0))
)
"""The rows (random; a few values, so equal costs and equal ``f`` let the ties decide; zero on an
open map, where the insertion order decides), the heuristic, and the term in ``f`` (``None``) or
in the path cost."""


@pytest.mark.parametrize(("seed", "case"), list(enumerate(ROW_CASES * 2)))
def test_the_by_cell_search_reads_the_rows_the_by_node_search_is_given(
    seed: int, case: tuple[str, str, float | None]
) -> None:
    """``cell_astar`` (rows read in the compiled loop, filled a block at a time) makes the same
    search as ``prior_astar`` handed the same rows one node at a time, and both that of an A*
    written out with heapq: same path, same count, on windows at an offset (the second half of
    the cases) and on the whole map."""
    from imipath.search.prior_astar import CellState, cell_astar, prior_astar

    kind, heuristic, accumulate = case
    rng = np.random.default_rng(seed)
    grid = rng.random((27, 31)) < (0.05 if kind == "zero" else 0.25)
    if kind == "random":
        rows = rng.random((27, 31, 8)) * rng.choice([0.2, 2.0])
    else:
        rows = rng.integers(0, 3 if kind == "few" else 1, (27, 31, 8)) * 0.5
    window = seed >= len(ROW_CASES)
    origin = (int(rng.integers(0, 16)), int(rng.integers(0, 20))) if window else (0, 0)
    sub = grid[origin[0] : origin[0] + 11, origin[1] : origin[1] + 11] if window else grid
    free = np.argwhere(~sub)
    start, goal = (tuple(int(v) for v in free[i]) for i in rng.choice(len(free), 2, replace=False))
    opts = {
        "heuristic": heuristic,
        "weight": 1.0,
        "border_exit": window and seed % 3 == 0,
        "accumulate": accumulate,
    }
    by_node = prior_astar(sub, start, goal, state=CellState(origin), cache=_NodeRows(rows), **opts)
    terms = _BlockRows(rows, 5)
    by_cell = cell_astar(sub, start, goal, terms=terms, origin=origin, **opts)
    assert by_cell == by_node
    if not opts["border_exit"]:  # the written-out A* has no border exit
        own = rows[origin[0] : origin[0] + sub.shape[0], origin[1] : origin[1] + sub.shape[1]]
        found, path, _, explored = _reference_astar(
            sub, start, goal, str(opts["heuristic"]), 1.0, False, own, opts["accumulate"]
        )
        assert (by_cell.found, by_cell.path, by_cell.explored) == (found, path, explored)
    assert terms.fills <= min(by_node.explored, 6 * 7)  # it stops per 5x5 block, not per node
