"""The 4-channel observation."""

from __future__ import annotations

import json

import numpy as np
import pytest

from imipath.errors import ConfigError, QueryError
from imipath.grid.moves import MOVES_VERSION
from imipath.observe.encode import (
    CHANNELS,
    OBS_VERSION,
    ObservationEncoder,
    encode_observation,
    encoding_spec,
    project_offset,
)
from imipath.observe.window import crop_window


@pytest.mark.parametrize(
    ("offset", "cell"),
    [
        ((15, 3), (10, 6)),
        ((-6, 0), (0, 5)),
        ((-7, -7), (1, 1)),
        ((0, 9), (5, 10)),
        ((2, -3), (7, 2)),  # inside: the true cell
    ],
)
def test_design_worked_examples_polar(offset: tuple[int, int], cell: tuple[int, int]) -> None:
    assert project_offset(*offset, 11, "polar") == cell


def test_design_worked_example_clamp() -> None:
    assert project_offset(15, 3, 11, "clamp") == (10, 8)
    assert project_offset(2, -3, 11, "clamp") == (7, 2)
    assert project_offset(-20, -20, 11, "clamp") == (0, 0)


def test_inside_cues_are_never_moved() -> None:
    for dr in range(-5, 6):
        for dc in range(-5, 6):
            assert project_offset(dr, dc, 11) == (5 + dr, 5 + dc)


def test_polar_cue_lies_on_the_circle_and_in_the_window() -> None:
    rng = np.random.default_rng(0)
    for _ in range(500):
        dr, dc = (int(v) for v in rng.integers(-60, 61, size=2))
        if max(abs(dr), abs(dc)) <= 5:
            continue
        i, j = project_offset(dr, dc, 11)
        assert 0 <= i < 11 and 0 <= j < 11
        assert abs(np.hypot(i - 5, j - 5) - 5) <= np.sqrt(0.5) + 1e-9
        # same quadrant as the offset
        assert np.sign(i - 5) in (np.sign(dr), 0) and np.sign(j - 5) in (np.sign(dc), 0)


def test_channel_order_version_and_spec() -> None:
    assert CHANNELS == ("M_S", "M_O", "M_G", "M_T")
    assert isinstance(OBS_VERSION, int)
    spec = encoding_spec(fov=7, gamma=0.8, projection="clamp")
    assert spec == {
        "channels": ["M_S", "M_O", "M_G", "M_T"],
        "obs_version": OBS_VERSION,
        "fov": 7,
        "gamma": 0.8,
        "projection": "clamp",
        "moves_version": MOVES_VERSION,
    }
    json.dumps(spec)
    assert ObservationEncoder().spec() == encoding_spec()


def test_bad_encoder_options() -> None:
    with pytest.raises(ConfigError):
        ObservationEncoder(gamma=0.0)
    with pytest.raises(ConfigError):
        ObservationEncoder(gamma=1.5)
    with pytest.raises(ConfigError):
        ObservationEncoder(projection="square")
    with pytest.raises(ConfigError):
        ObservationEncoder(fov=8)


def test_observation_channels() -> None:
    rng = np.random.default_rng(1)
    grid = rng.random((30, 30)) < 0.3
    pos, start, goal = (2, 3), (4, 1), (25, 6)
    for cell in (pos, start, goal):
        grid[cell] = False
    win = crop_window(grid, pos, 11)
    obs = encode_observation(win, pos, start, goal, [start, (3, 2), pos])
    assert obs.shape == (4, 11, 11) and obs.dtype == np.float32
    np.testing.assert_array_equal(obs[1], win.astype(np.float32))
    assert obs[1, :3].all() and obs[1, :, :2].all()  # off the map (rows < 0, cols < 0) blocked
    assert obs[0].sum() == 1 and obs[0, 5 + 2, 5 - 2] == 1  # start inside: the true cell
    assert obs[2].sum() == 1
    i, j = np.argwhere(obs[2])[0]
    assert (i, j) == project_offset(23, 3, 11)


def test_history_decays_and_revisits_add_up() -> None:
    enc = ObservationEncoder(fov=5, gamma=0.5)
    traj = [(10, 10), (10, 11), (10, 10), (11, 10), (10, 10)]  # T = 4, current (10, 10)
    m_t = enc.history((10, 10), traj)
    assert m_t.dtype == np.float32
    assert m_t[2, 2] == pytest.approx(0.5**4 + 0.5**2 + 1.0)
    assert m_t[2, 3] == pytest.approx(0.5**3)
    assert m_t[3, 2] == pytest.approx(0.5**1)
    assert m_t.sum() == pytest.approx(sum(0.5**k for k in range(5)))
    # cells outside the window drop out; array input gives the same answer
    far = [(0, 0), (0, 1), *traj]
    np.testing.assert_allclose(enc.history((10, 10), np.array(far)), m_t)


def test_history_gamma_one_counts_visits() -> None:
    enc = ObservationEncoder(fov=3, gamma=1.0)
    m_t = enc.history((1, 1), [(1, 1), (0, 0), (1, 1), (0, 0), (1, 1)])
    assert m_t[1, 1] == 3.0 and m_t[0, 0] == 2.0 and m_t.sum() == 5.0


def test_history_must_end_at_the_position() -> None:
    enc = ObservationEncoder()
    with pytest.raises(QueryError, match="ends at"):
        enc.history((3, 3), [(3, 3), (3, 4)])
    with pytest.raises(QueryError):
        enc.history((3, 3), [])


def test_out_buffer_is_reused_and_cleared() -> None:
    enc = ObservationEncoder(fov=5)
    grid = np.zeros((9, 9), dtype=bool)
    buf = np.full((4, 5, 5), 7.0, dtype=np.float32)
    a = enc.encode(crop_window(grid, (4, 4), 5), (4, 4), (0, 0), (8, 8), [(4, 4)], out=buf)
    assert a is buf
    np.testing.assert_array_equal(
        a, enc.encode(a[1].astype(bool), (4, 4), (0, 0), (8, 8), [(4, 4)])
    )
    assert a.sum() == 3.0  # start cue, goal cue, history 1 (no obstacles)


def test_history_matches_a_plain_sum_on_random_walks() -> None:
    rng = np.random.default_rng(4)
    enc = ObservationEncoder(fov=7, gamma=0.85)
    for _ in range(20):
        steps = rng.integers(-1, 2, size=(int(rng.integers(1, 120)), 2))
        traj = [(20, 20)]
        for dr, dc in steps:
            traj.append((traj[-1][0] + int(dr), traj[-1][1] + int(dc)))
        pos = traj[-1]
        expected = np.zeros((7, 7))
        t_last = len(traj) - 1
        for k, (row, col) in enumerate(traj):
            i, j = row - pos[0] + 3, col - pos[1] + 3
            if 0 <= i < 7 and 0 <= j < 7:
                expected[i, j] += 0.85 ** (t_last - k)
        np.testing.assert_allclose(enc.history(pos, traj), expected, rtol=1e-5, atol=1e-6)
