"""The observation window (imipath.observe.window) against a cell-by-cell brute force written
here: each window cell read from the map by its definition, and the agent's knowledge replayed
from the windows it saw (memory "none": the current window and the trajectory; "seen": every
window), with ``changed`` as the cells whose belief differs from the step before."""

from __future__ import annotations

import numpy as np
import pytest

from imipath.errors import ConfigError
from imipath.observe.window import (
    FOV_MAX,
    Knowledge,
    WindowView,
    agent_window,
    check_choice,
    check_fov,
    crop_window,
    in_window,
    seen_obstacles,
    to_map,
    to_window,
    view_radius,
    window_origin,
)

RNG = np.random.default_rng(36)
GRID = RNG.random((5, 7)) < 0.35


def _brute_window(grid: np.ndarray, center: tuple[int, int], fov: int) -> np.ndarray:
    h, w = grid.shape
    half = fov // 2
    out = np.empty((fov, fov), dtype=bool)
    for i in range(fov):
        for j in range(fov):
            r, c = center[0] - half + i, center[1] - half + j
            out[i, j] = bool(grid[r, c]) if 0 <= r < h and 0 <= c < w else True
    return out


def test_fov_bounds_and_messages() -> None:
    for fov in (3, 5, 11, FOV_MAX):
        assert check_fov(fov) == fov
    got = check_fov(np.int64(7))
    assert got == 7 and type(got) is int
    for bad in (1, 2, 4, FOV_MAX + 1, FOV_MAX + 2, -3, 0):
        with pytest.raises(ConfigError) as err:
            check_fov(bad)
        assert str(err.value) == f"fov must be an odd integer in 3..2047 (e.g. 11), got {bad}"
    for bad_type in (True, 5.0, "5", None):
        with pytest.raises(ConfigError) as err:
            check_fov(bad_type)
        assert str(err.value) == (
            f"fov must be an odd integer in 3..2047 (e.g. 11), got {bad_type!r}"
        )


def test_choice_message_lists_the_names() -> None:
    assert check_choice("mode", "b", ("a", "b")) == "b"
    with pytest.raises(ConfigError) as err:
        check_choice("mode", "c", ("a", "b"))
    assert str(err.value) == "mode must be one of a, b; got 'c'"


def test_radius_origin_and_coordinates() -> None:
    assert [view_radius(f) for f in (3, 5, 11)] == [1, 2, 5]
    with pytest.raises(ConfigError):
        view_radius(4)
    assert window_origin((7, 9), 5) == (5, 7)
    assert window_origin((0, 0), 11) == (-5, -5)
    assert to_window((6, 10), (5, 7)) == (1, 3)
    assert to_map((1, 3), (5, 7)) == (6, 10)
    for center in [(0, 0), (2, 3)]:
        for dr in range(-4, 5):
            for dc in range(-4, 5):
                cell = (center[0] + dr, center[1] + dc)
                assert in_window(center, cell, 5) == (max(abs(dr), abs(dc)) <= 2), (center, cell)


@pytest.mark.parametrize("fov", [3, 5, 7])
def test_crops_agree_with_brute_force_everywhere(fov: int) -> None:
    view = WindowView(GRID, fov)
    h, w = GRID.shape
    for r in range(-fov, h + fov):
        for c in range(-fov, w + fov):
            expected = _brute_window(GRID, (r, c), fov)
            crop = crop_window(GRID, (r, c), fov)
            assert crop.dtype == np.bool_
            np.testing.assert_array_equal(crop, expected)
            if 0 <= r < h and 0 <= c < w:
                np.testing.assert_array_equal(view.crop((r, c)), expected)
            else:
                with pytest.raises(ConfigError, match="outside the"):
                    view.crop((r, c))


def test_a_window_view_of_a_0_1_map_crops_bools() -> None:
    view = WindowView(GRID.astype(np.uint8), 3)
    crop = view.crop((0, 0))
    assert crop.dtype == np.bool_
    np.testing.assert_array_equal(crop, _brute_window(GRID, (0, 0), 3))


def _replay(
    grid: np.ndarray, walk: list[tuple[int, int]], fov: int, memory: str
) -> list[tuple[np.ndarray, np.ndarray]]:
    """(belief, known) after each step, from the definition."""
    h, w = grid.shape
    half = fov // 2
    out = []
    seen = np.zeros((h, w), dtype=bool)
    visited = np.zeros((h, w), dtype=bool)
    for pr, pc in walk:
        visited[pr, pc] = True
        window = np.zeros((h, w), dtype=bool)
        for r in range(h):
            for c in range(w):
                window[r, c] = abs(r - pr) <= half and abs(c - pc) <= half
        seen |= window
        known = seen.copy() if memory == "seen" else window | visited
        belief = grid & (seen if memory == "seen" else window)
        out.append((belief, known))
    return out


@pytest.mark.parametrize("memory", ["none", "seen"])
@pytest.mark.parametrize("fov", [3, 5])
def test_knowledge_replays_the_brute_force(memory: str, fov: int) -> None:
    h, w = GRID.shape
    free = [(r, c) for r in range(h) for c in range(w) if not GRID[r, c]]
    rng = np.random.default_rng(fov)
    walk = [free[int(i)] for i in rng.integers(0, len(free), size=14)]  # jumps, repeats
    walk += [free[0], free[0]]
    kb = Knowledge((h, w), fov, memory)
    assert kb.position is None and kb.changed == []
    assert not kb.known.any() and not kb.belief.any()
    before = np.zeros((h, w), dtype=bool)
    for (pr, pc), (belief, known) in zip(walk, _replay(GRID, walk, fov, memory), strict=True):
        kb.observe(_brute_window(GRID, (pr, pc), fov), (pr, pc))
        assert kb.position == (pr, pc)
        np.testing.assert_array_equal(kb.belief, belief)
        np.testing.assert_array_equal(kb.known, known)
        expected_changed = [(int(r), int(c)) for r, c in np.argwhere(before != belief)]
        assert kb.changed == expected_changed
        for r in range(h):
            for c in range(w):
                np.testing.assert_array_equal(
                    kb.window_at((r, c)), _brute_window(belief, (r, c), fov)
                )
        before = belief


def test_knowledge_refuses_bad_windows_and_positions() -> None:
    kb = Knowledge((4, 6), 3)
    ok = np.zeros((3, 3), dtype=bool)
    for bad in (np.zeros((3, 5), dtype=bool), np.zeros((5, 3), dtype=bool)):
        with pytest.raises(ConfigError) as err:
            kb.observe(bad, (1, 1))
        assert str(err.value) == f"window must have shape (3, 3), got {bad.shape}"
    for pos in [(-1, 0), (0, -1), (4, 0), (0, 6)]:
        with pytest.raises(ConfigError) as err:
            kb.observe(ok, pos)
        assert str(err.value) == f"position {pos} is outside the (4, 6) map"
        with pytest.raises(ConfigError) as err:
            kb.window_at(pos)
        assert str(err.value) == f"window centre {pos} is outside the (4, 6) map"
    kb.observe(ok, (3, 5))  # the last in-map cell is accepted
    assert kb.position == (3, 5) and kb.window_at((0, 0)).shape == (3, 3)
    with pytest.raises(ConfigError):
        Knowledge((4, 6), 3, "all")
    with pytest.raises(ConfigError):
        Knowledge((4, 6), 4)


def test_seen_obstacles_and_the_agent_window_by_hand() -> None:
    positions = [(5, 5), (3, 7), (7, 3), (2, 5), (5, 8), (8, 8)]
    # fov 5 around (5, 5): Chebyshev radius 2
    assert seen_obstacles(positions, (5, 5), 5) == {0: (2, 2), 1: (0, 4), 2: (4, 0)}
    assert seen_obstacles(positions, (5, 5), 3) == {0: (1, 1)}
    assert seen_obstacles(positions, (6, 7), 5) == {0: (1, 0), 4: (1, 3), 5: (4, 3)}
    assert all(
        type(v) is int for cell in seen_obstacles(positions, (5, 5), 5).values() for v in cell
    )
    static = np.zeros((5, 5), dtype=bool)
    static[0, 0] = True
    seen = {0: (2, 3), 1: (4, 4), 2: (1, 1)}
    out = agent_window(static, seen, (10, 10), (11, 11))  # goal at window cell (3, 3)
    expected = static.copy()
    expected[2, 3] = expected[4, 4] = expected[1, 1] = True
    np.testing.assert_array_equal(out, expected)
    assert not static[2, 3]  # the input is not written
    # the goal's cell stays free even when an obstacle is seen there
    out = agent_window(static, {0: (3, 3)}, (10, 10), (11, 11))
    assert not out[3, 3]
    # rows and columns are not mixed up: the goal one row down and two columns left
    blocked = np.ones((5, 5), dtype=bool)
    out = agent_window(blocked, {}, (10, 14), (11, 12))
    assert out.sum() == 24 and not out[3, 0]
    # a goal on the window's last row and column, and one just outside it
    blocked = np.ones((5, 5), dtype=bool)
    assert not agent_window(blocked, {}, (10, 10), (12, 12))[4, 4]
    assert not agent_window(blocked, {}, (10, 10), (8, 8))[0, 0]
    assert agent_window(blocked, {}, (10, 10), (13, 10)).all()
    assert agent_window(blocked, {}, (10, 10), (10, 7)).all()
    assert agent_window(blocked, {}, (10, 10), (7, 10)).all()
    assert agent_window(blocked, {}, (10, 10), (10, 13)).all()
