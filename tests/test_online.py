"""The online loop: statuses, the local goal rule, budgets, collisions."""

from __future__ import annotations

import numpy as np
import pytest
from oracle import ascii_map

from imipath.errors import ConfigError, QueryError
from imipath.grid.moves import move_index
from imipath.grid.paths import check_path
from imipath.observe.window import crop_window
from imipath.planners.engine.online import (
    LocalContext,
    LocalDecision,
    local_goal,
    run_episode,
    window_reachable,
)
from imipath.planners.engine.result import Status


class Greedy:
    """Steps to the free neighbour closest (octile) to g_local; records what it was shown."""

    def __init__(self) -> None:
        self.contexts: list[LocalContext] = []
        self.resets = 0

    def reset(self, shape, start, goal, *, rng) -> None:  # type: ignore[no-untyped-def]
        self.resets += 1

    def decide(self, ctx: LocalContext) -> LocalDecision:
        self.contexts.append(ctx)
        c = ctx.center
        best, best_d = None, float("inf")
        gr, gc = ctx.to_window(ctx.g_local)
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                cell = (c[0] + dr, c[1] + dc)
                if (dr, dc) == (0, 0) or ctx.window[cell] or not ctx.reachable[cell]:
                    continue
                if dr and dc and (ctx.window[c[0] + dr, c[1]] or ctx.window[c[0], c[1] + dc]):
                    continue
                d = max(abs(cell[0] - gr), abs(cell[1] - gc)) + 0.01 * (abs(dr) + abs(dc))
                if d < best_d:
                    best, best_d = (dr, dc), d
        if best is None or ctx.g_local == ctx.position:
            return LocalDecision(move=None, explored=1)
        return LocalDecision(move=move_index(*best), explored=2)


class Fixed:
    """Always returns the same move."""

    def __init__(self, move: int | None) -> None:
        self.move = move

    def reset(self, shape, start, goal, *, rng) -> None:  # type: ignore[no-untyped-def]
        pass

    def decide(self, ctx: LocalContext) -> LocalDecision:
        return LocalDecision(move=self.move, explored=3)


def test_solved_on_an_empty_map_records_the_trajectory() -> None:
    grid = np.zeros((20, 20), dtype=bool)
    local = Greedy()
    res = run_episode(grid, (0, 0), (19, 12), local, name="greedy", fov=5)
    assert res.status is Status.SOLVED
    check_path(grid, res.path, (0, 0), (19, 12))
    assert res.steps == len(res.path) - 1 == res.replans == 19
    assert res.explored == 2 * res.replans
    assert res.length == pytest.approx(12 * np.sqrt(2) + 7)
    assert res.planner == "greedy" and res.info["fov"] == 5 and res.info["memory"] == "none"
    assert local.resets == 1
    for t, ctx in enumerate(local.contexts):
        assert ctx.step == t and ctx.trajectory == res.path[: t + 1]
        assert ctx.position == res.path[t]
        np.testing.assert_array_equal(ctx.window, crop_window(grid, ctx.position, 5))
        assert ctx.origin == (ctx.position[0] - 2, ctx.position[1] - 2)


def test_start_equal_goal_is_solved_without_a_decision() -> None:
    grid = np.zeros((5, 5), dtype=bool)
    local = Greedy()
    res = run_episode(grid, (2, 2), (2, 2), local, name="greedy")
    assert res.status is Status.SOLVED and res.path == ((2, 2),) and res.replans == 0
    assert res.length == 0.0


def test_enclosed_start_is_no_path() -> None:
    grid = ascii_map(
        """
        .......
        .###...
        .#.#...
        .###...
        .......
        """
    )
    res = run_episode(grid, (2, 2), (4, 6), Greedy(), name="greedy", fov=5)
    assert res.status is Status.NO_PATH
    assert res.path == ((2, 2),) and res.replans == 1


def test_max_steps_with_a_tiny_budget() -> None:
    grid = np.zeros((20, 20), dtype=bool)
    res = run_episode(grid, (0, 0), (19, 19), Greedy(), name="greedy", max_steps=4)
    assert res.status is Status.MAX_STEPS
    assert res.steps == 4 and res.path[-1] == (4, 4)
    assert res.info["max_steps"] == 4
    res0 = run_episode(grid, (0, 0), (19, 19), Greedy(), name="greedy", max_steps=0)
    assert res0.status is Status.MAX_STEPS and res0.path == ((0, 0),)


def test_default_budget_is_h_times_w() -> None:
    grid = np.zeros((4, 6), dtype=bool)
    res = run_episode(grid, (0, 0), (3, 5), Fixed(move_index(0, 1)), name="f", fov=3)
    assert res.info["max_steps"] == 24


def test_move_into_a_wall_is_a_collision() -> None:
    grid = ascii_map(
        """
        ....
        .#..
        ....
        """
    )
    res = run_episode(grid, (1, 0), (2, 3), Fixed(move_index(0, 1)), name="f", fov=3)
    assert res.status is Status.COLLISION
    assert res.path == ((1, 0),)
    # off the map, and an index that is not a move
    res = run_episode(grid, (1, 0), (2, 3), Fixed(move_index(0, -1)), name="f", fov=3)
    assert res.status is Status.COLLISION
    res = run_episode(grid, (1, 0), (2, 3), Fixed(9), name="f", fov=3)
    assert res.status is Status.COLLISION


def test_corner_cut_is_a_collision_unless_allowed() -> None:
    grid = ascii_map(
        """
        #..
        ...
        """
    )
    ne = move_index(-1, 1)
    res = run_episode(grid, (1, 0), (0, 1), Fixed(ne), name="f", fov=3)
    assert res.status is Status.COLLISION
    res = run_episode(grid, (1, 0), (0, 1), Fixed(ne), name="f", fov=3, corner_cutting=True)
    assert res.status is Status.SOLVED and res.path == ((1, 0), (0, 1))


def test_bad_arguments() -> None:
    grid = np.zeros((5, 5), dtype=bool)
    with pytest.raises(ConfigError):
        run_episode(grid, (0, 0), (4, 4), Greedy(), name="g", fov=4)
    with pytest.raises(ConfigError):
        run_episode(grid, (0, 0), (4, 4), Greedy(), name="g", memory="full")
    with pytest.raises(ConfigError):
        run_episode(grid, (0, 0), (4, 4), Greedy(), name="g", max_steps=-1)
    with pytest.raises(QueryError):
        run_episode(grid, (0, 0), (5, 4), Greedy(), name="g")


# --- the local goal rule ---------------------------------------------------------------------


def test_local_goal_is_the_goal_when_visible() -> None:
    grid = np.zeros((30, 30), dtype=bool)
    win = crop_window(grid, (10, 10), 11)
    assert local_goal(win, (10, 10), (13, 8)) == (13, 8)
    assert local_goal(win, (10, 10), (15, 15)) == (15, 15)


def test_local_goal_is_the_polar_projection_when_far() -> None:
    grid = np.zeros((40, 40), dtype=bool)
    win = crop_window(grid, (10, 10), 11)
    # offset (+15, +3) projects to window (10, 6), i.e. map (15, 11)
    assert local_goal(win, (10, 10), (25, 13)) == (15, 11)
    # offset (0, +9) -> window (5, 10) -> map (10, 15)
    assert local_goal(win, (10, 10), (10, 19)) == (10, 15)


def test_blocked_projection_falls_back_to_the_nearest_reachable_cell() -> None:
    grid = np.zeros((30, 30), dtype=bool)
    grid[10, 15] = True  # P'_g for a goal due east at (10, 19), seen from (10, 10)
    win = crop_window(grid, (10, 10), 11)
    # (9, 15) and (11, 15) tie on octile to P'_g; (9, 15) and (11, 15) also tie to the goal
    # (10, 19): row-major order picks (9, 15).
    assert local_goal(win, (10, 10), (10, 19)) == (9, 15)
    # a goal slightly south breaks the tie toward (11, 15)
    assert local_goal(win, (10, 10), (11, 29)) == (11, 15)


def test_unreachable_projection_falls_back_inside_the_window() -> None:
    grid = ascii_map(
        """
        ...........
        ...........
        ...........
        ...........
        ........###
        ........#..
        ........###
        ...........
        ...........
        ...........
        ...........
        """
    )
    win = crop_window(grid, (5, 5), 11)
    reach = window_reachable(win)
    assert not reach[5, 9] and not reach[5, 10] and reach[5, 7]
    # goal far east: P'_g = (5, 10) is free but walled in. (3, 10) and (7, 10) are the closest
    # reachable cells (octile 2; (5, 7) has 3), tie again on the distance to the goal, and
    # row-major order picks (3, 10).
    assert local_goal(win, (5, 5), (5, 30)) == (3, 10)


def test_enclosed_agent_gets_its_own_cell() -> None:
    grid = ascii_map(
        """
        ###
        #.#
        ###
        """
    )
    win = crop_window(grid, (1, 1), 5)
    assert window_reachable(win).sum() == 1
    assert local_goal(win, (1, 1), (1, 1)) == (1, 1)
