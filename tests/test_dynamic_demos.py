"""Dynamic demonstrations: the space-time expert's actions with STOP labels, what the agent saw."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from imipath.data.dynamic import SceneConfig, collect, demonstration, load_demonstrations
from imipath.errors import DatasetError
from imipath.grid.moves import STOP
from imipath.grid.scene import read_scene
from imipath.observe.encode import CH_HISTORY, CH_OBSTACLE, ObservationEncoder
from imipath.planners.dynamic.episode import SpaceTimeOracle

CROSSING = Path(__file__).resolve().parents[1] / "examples" / "scenes" / "crossing.json"


def test_waits_become_stop_labels_and_obstacles_sit_in_m_o() -> None:
    scene = read_scene(CROSSING)
    res = SpaceTimeOracle().plan_scene(scene)
    enc = ObservationEncoder(fov=7)
    obs, actions = demonstration(scene, res.path, enc)
    assert len(actions) == res.steps and (actions == STOP).sum() == res.info["waits"] >= 1
    for k in np.flatnonzero(actions == STOP):
        assert res.path[k] == res.path[k + 1]
    r = 3
    for k in range(len(actions)):
        o = scene.positions(k)[0]
        i, j = o[0] - res.path[k][0] + r, o[1] - res.path[k][1] + r
        if 0 <= i < 7 and 0 <= j < 7:
            assert obs[k, CH_OBSTACLE, i, j] == 1.0  # the obstacle at its current cell
        nxt = scene.positions(k + 1)[0]
        i, j = nxt[0] - res.path[k][0] + r, nxt[1] - res.path[k][1] + r
        if (i, j) != (r, r) and 0 <= i < 7 and 0 <= j < 7 and nxt != o:
            assert obs[k, CH_OBSTACLE, i, j] == 0.0  # its next cell is not drawn (no future)
    k = int(np.flatnonzero(actions == STOP)[0]) + 1  # after a wait, M_T counts the cell twice
    assert obs[k, CH_HISTORY, r, r] == pytest.approx(1.0 + 0.9)


def test_collect_round_trip(tmp_path: Path) -> None:
    config = SceneConfig(size=12, families=("random_obstacles",), obstacles=(2, 4))
    out = collect(tmp_path / "d.npz", scenes=4, seed=5, config=config, crossings=2)
    arrays, meta = load_demonstrations(out)
    assert arrays["obs"].shape[1:] == (4, 11, 11) and arrays["obs"].dtype == np.float32
    assert len(arrays["actions"]) == len(arrays["scene"]) == len(arrays["obs"])
    assert set(np.unique(arrays["scene"])) == {0, 1, 2, 3}
    assert arrays["actions"].min() >= 0 and arrays["actions"].max() <= STOP
    assert meta["expert"] == "dynamic_oracle" and meta["crossings"] == 2
    again = collect(tmp_path / "e.npz", scenes=4, seed=5, config=config, crossings=2)
    np.testing.assert_array_equal(load_demonstrations(again)[0]["obs"], arrays["obs"])
    bad = tmp_path / "bad.npz"
    np.savez(bad, obs=np.zeros(1))
    with pytest.raises(DatasetError):
        load_demonstrations(bad)
