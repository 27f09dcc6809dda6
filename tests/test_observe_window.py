"""The W x W view and the knowledge modes."""

from __future__ import annotations

import numpy as np
import pytest
from oracle import ascii_map

from imipath.errors import ConfigError
from imipath.observe.window import (
    MEMORY_MODES,
    Knowledge,
    WindowView,
    check_choice,
    check_fov,
    check_memory,
    crop_window,
    in_window,
    window_origin,
)

MAP = ascii_map(
    """
    .#....
    ..#...
    ......
    ...##.
    #.....
    """
)


@pytest.mark.parametrize("fov", [0, 1, 2, 4, 10, -3, 3.0, "11", True])
def test_bad_fov_is_a_config_error(fov: object) -> None:
    with pytest.raises(ConfigError, match="odd integer"):
        check_fov(fov)
    with pytest.raises(ConfigError):
        Knowledge((5, 5), fov)  # type: ignore[arg-type]


def test_bad_memory_is_a_config_error() -> None:
    with pytest.raises(ConfigError, match="memory"):
        Knowledge((5, 5), 3, memory="all")


def test_corner_crop_blocks_outside_the_map() -> None:
    win = crop_window(MAP, (0, 0), 3)
    expected = np.array([[1, 1, 1], [1, 0, 1], [1, 0, 0]], dtype=bool)
    np.testing.assert_array_equal(win, expected)
    assert window_origin((0, 0), 3) == (-1, -1)


def test_edge_crop_matches_the_padded_map() -> None:
    # bottom-right corner, fov 5: rows 2..6, cols 3..7 of the map.
    win = crop_window(MAP, (4, 5), 5)
    padded = np.pad(MAP, 2, constant_values=True)
    np.testing.assert_array_equal(win, padded[4:9, 5:10])
    assert win[2, 2] == MAP[4, 5]
    assert win[4].all() and win[:, 3:].all()  # below the map and right of it: blocked


def test_window_view_agrees_with_crop_everywhere() -> None:
    rng = np.random.default_rng(3)
    grid = rng.random((7, 9)) < 0.3
    for fov in (3, 5, 11, 21):
        view = WindowView(grid, fov)
        for r in range(7):
            for c in range(9):
                np.testing.assert_array_equal(view.crop((r, c)), crop_window(grid, (r, c), fov))
    with pytest.raises(ConfigError, match="outside"):
        WindowView(grid, 3).crop((7, 0))


def test_window_crop_is_a_copy() -> None:
    grid = MAP.copy()
    view = WindowView(grid, 3)
    win = view.crop((2, 2))
    win[:] = True
    assert not view.crop((2, 2))[1, 1]


def test_in_window_is_chebyshev() -> None:
    assert in_window((5, 5), (0, 10), 11)
    assert not in_window((5, 5), (0, 11), 11)
    assert not in_window((5, 5), (-1, 5), 11)


def test_memory_none_keeps_only_the_current_window_and_the_trajectory() -> None:
    view = WindowView(MAP, 3)
    kn = Knowledge(MAP.shape, 3, memory="none")
    kn.observe(view.crop((1, 1)), (1, 1))
    assert kn.belief[0, 1] and kn.belief[1, 2]
    assert kn.known[:3, :3].all() and kn.known.sum() == 9
    assert sorted(kn.changed) == [(0, 1), (1, 2)]
    kn.observe(view.crop((2, 3)), (2, 3))
    # (0, 1) left the view: unknown again, so free; (1, 2) is still in view; (3, 3), (3, 4) new.
    assert not kn.belief[0, 1]
    assert kn.belief[1, 2] and kn.belief[3, 3] and kn.belief[3, 4]
    assert sorted(kn.changed) == [(0, 1), (3, 3), (3, 4)]
    assert kn.known[1, 1]  # the trajectory stays known
    assert kn.known.sum() == 9 + 1
    assert not kn.known[0, 0]
    np.testing.assert_array_equal(kn.window_at((2, 3)), view.crop((2, 3)))


def test_memory_seen_keeps_every_observed_cell() -> None:
    view = WindowView(MAP, 3)
    kn = Knowledge(MAP.shape, 3, memory="seen")
    kn.observe(view.crop((1, 1)), (1, 1))
    kn.observe(view.crop((2, 3)), (2, 3))
    assert kn.belief[0, 1] and kn.belief[1, 2] and kn.belief[3, 3]
    assert sorted(kn.changed) == [(3, 3), (3, 4)]
    assert kn.known.sum() == 9 + 9 - 2  # the two windows share (1, 2) and (2, 2)
    # Belief = the true map on known cells, free elsewhere.
    np.testing.assert_array_equal(kn.belief, MAP & kn.known)


def test_window_at_a_hypothetical_cell_uses_knowledge_only() -> None:
    view = WindowView(MAP, 3)
    kn = Knowledge(MAP.shape, 3, memory="none")
    kn.observe(view.crop((1, 1)), (1, 1))
    far = kn.window_at((4, 0))  # never seen: free, except out of the map
    np.testing.assert_array_equal(far, np.array([[1, 0, 0], [1, 0, 0], [1, 1, 1]], dtype=bool))
    assert MAP[4, 0]  # the true map is blocked there, but the agent cannot know


def test_belief_is_read_only() -> None:
    kn = Knowledge((4, 4), 3)
    for layer in (kn.belief, kn.known, kn.seen, kn.seen_blocked):
        with pytest.raises(ValueError):
            layer[0, 0] = True


@pytest.mark.parametrize("memory", MEMORY_MODES)
def test_the_seen_layer_is_the_union_of_the_observed_windows(memory: str) -> None:
    """Whatever the memory, ``seen`` is the union of the windows' in-map cells (brute force:
    one window at a time, cell by cell), ``seen_blocked`` the map there, ``seen_before`` the
    union before the last window."""
    rng = np.random.default_rng(5)
    grid = rng.random((13, 9)) < 0.3
    fov, r = 5, 2
    view, kn = WindowView(grid, fov), Knowledge(grid.shape, fov, memory=memory)
    union = np.zeros(grid.shape, dtype=bool)
    pos = (0, 0)
    for _ in range(40):
        before = union.copy()
        kn.observe(view.crop(pos), pos)
        for i in range(pos[0] - r, pos[0] + r + 1):
            for j in range(pos[1] - r, pos[1] + r + 1):
                if 0 <= i < grid.shape[0] and 0 <= j < grid.shape[1]:
                    union[i, j] = True
        np.testing.assert_array_equal(kn.seen, union)
        np.testing.assert_array_equal(kn.seen_blocked, grid & union)
        part = kn.seen_before
        np.testing.assert_array_equal(part.seen, before[part.rows, part.cols])
        np.testing.assert_array_equal(part.blocked, (grid & before)[part.rows, part.cols])
        assert (
            union[part.rows, part.cols].all() and part.seen.size == union[part.rows, part.cols].size
        )
        step = rng.integers(-2, 3, size=2)
        pos = (int(np.clip(pos[0] + step[0], 0, 12)), int(np.clip(pos[1] + step[1], 0, 8)))
    if memory == "seen":  # the memory is the seen layer
        np.testing.assert_array_equal(kn.known, kn.seen)
        np.testing.assert_array_equal(kn.belief, kn.seen_blocked)
    else:  # the memoryless belief forgets what the seen layer keeps
        assert (kn.seen & ~kn.known).any() and (kn.seen_blocked & ~kn.belief).any()


def test_other_agents_are_seen_blocked_until_seen_free_and_never_in_the_belief() -> None:
    kn = Knowledge((6, 6), 3, memory="seen")
    others = np.zeros((3, 3), dtype=bool)
    others[0, 2] = True  # map cell (0, 3)
    free = np.zeros((3, 3), dtype=bool)
    kn.observe(free, (1, 2), others=others)
    assert kn.seen_blocked[0, 3] and not kn.belief[0, 3]
    kn.observe(free, (2, 2))  # (0, 3) out of view: still blocked as last seen
    assert kn.seen_blocked[0, 3]
    kn.observe(free, (1, 3))  # seen free
    assert not kn.seen_blocked.any() and not kn.belief.any()


def test_option_checks_list_the_allowed_names() -> None:
    assert check_choice("projection", "clamp", ("polar", "clamp")) == "clamp"
    assert [check_memory(m) for m in MEMORY_MODES] == list(MEMORY_MODES)
    with pytest.raises(ConfigError, match="projection must be one of polar, clamp; got 'x'"):
        check_choice("projection", "x", ("polar", "clamp"))
    with pytest.raises(ConfigError, match="memory must be one of none, seen"):
        check_memory("all")
