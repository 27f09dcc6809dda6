"""The space-time A* oracle is optimal: equal cost to a brute-force layered search on small scenes.

The brute force is independent of the A* code: it sweeps every time layer ``t = 0..T`` and keeps
the cheapest cost of every cell at that time (no heap, no heuristic), stepping only through
collision-free steps (:func:`imipath.grid.scene.collision`); the goal is absorbing.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from imipath.grid.core import move_allowed
from imipath.grid.moves import MOVE_COST, MOVES
from imipath.grid.scene import Obstacle, Scene, collision, random_walk
from imipath.planners.dynamic.episode import SpaceTimeOracle
from imipath.search.spacetime import DEFAULT_WAIT_COST, timed_length

WAIT = DEFAULT_WAIT_COST


def brute_force(scene: Scene, horizon: int) -> float:
    """Cheapest length + WAIT * waits of a collision-free timed path arriving by ``horizon``."""
    h, w = scene.shape
    cost = np.full((h, w), math.inf)
    cost[scene.start] = 0.0
    best = math.inf
    for t in range(horizon):
        nxt = np.full((h, w), math.inf)
        for r, c in zip(*np.nonzero(np.isfinite(cost)), strict=True):
            a = (int(r), int(c))
            if a == scene.goal:
                best = min(best, cost[a])
                continue
            steps = [(a, WAIT)] + [
                ((a[0] + int(MOVES[k, 0]), a[1] + int(MOVES[k, 1])), float(MOVE_COST[k]))
                for k in range(8)
                if move_allowed(scene.grid, a, k, corner_cutting=scene.corner_cutting)
            ]
            for b, step in steps:
                if collision(scene, t, a, b) is None:
                    nxt[b] = min(nxt[b], cost[a] + step)
        cost = nxt
    return float(min(best, cost[scene.goal]))


def random_scene(seed: int) -> Scene:
    rng = np.random.default_rng(seed)
    side = int(rng.integers(4, 7))
    while True:
        grid = rng.random((side, side)) < 0.2
        free = np.argwhere(~grid)
        if len(free) < 4:
            continue
        picks = rng.choice(len(free), size=2 + int(rng.integers(1, 3)), replace=False)
        cells = [(int(free[i][0]), int(free[i][1])) for i in picks]
        start, goal, obstacle_starts = cells[0], cells[1], cells[2:]
        obstacles = [random_walk(grid, o, 20, seed + i) for i, o in enumerate(obstacle_starts)]
        if rng.random() < 0.5:  # a bounce patrol along a random walk's cells
            obstacles[0] = Obstacle(obstacles[0].cells, "bounce")
        return Scene(grid=grid, start=start, goal=goal, obstacles=tuple(obstacles))


@pytest.mark.parametrize("seed", range(40))
def test_oracle_is_optimal_against_brute_force(seed: int) -> None:
    scene = random_scene(seed)
    horizon = 3 * scene.grid.size
    want = brute_force(scene, horizon)
    res = SpaceTimeOracle(max_steps=horizon).plan_scene(scene)
    if math.isinf(want):
        assert not res.solved
        return
    assert res.solved
    assert res.info["cost"] == pytest.approx(want)
    assert res.info["cost"] == pytest.approx(timed_length(res.path) + WAIT * res.info["waits"])
    for t, (a, b) in enumerate(zip(res.path[:-1], res.path[1:], strict=True)):
        assert collision(scene, t, a, b) is None


def test_oracle_waits_when_waiting_is_cheapest() -> None:
    """A one-cell-wide corridor crossed by a patrol: the oracle must wait for it to pass."""
    grid = np.ones((5, 5), dtype=bool)
    grid[2, :] = False  # the agent's corridor, row 2
    grid[:, 2] = False  # the patrol's corridor, column 2
    patrol = Obstacle(((0, 2), (1, 2), (2, 2), (3, 2), (4, 2)), "once")
    scene = Scene(grid=grid, start=(2, 0), goal=(2, 4), obstacles=(patrol,))
    res = SpaceTimeOracle().plan_scene(scene)
    assert res.solved and res.info["waits"] >= 1 and res.length == 4.0
    assert res.info["cost"] == pytest.approx(brute_force(scene, 30))
