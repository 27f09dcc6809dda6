"""The leakage counts of imipath.evaluation.leakage on small suites built here, with the training
side replaced by lists written out in the test, so every count can be worked by hand (the
real-data checks are tests/test_leakage.py, minutes long)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from imipath.data.holdout import map_key
from imipath.evaluation import leakage
from imipath.evaluation.leakage import LeakRow, family_label, is_heldout, suite_leakage


def _map(side: int, k: int, cols: int | None = None) -> np.ndarray:
    """A distinct map: cell ``k`` (row-major) blocked."""
    grid = np.zeros((side, cols or side), dtype=bool)
    grid.flat[k] = True
    return grid


def test_family_labels() -> None:
    assert family_label("mp_test", "mazes/0012") == "mpd32/mazes"
    assert family_label("mp_test", "forest") == "mpd32/forest"
    assert family_label("authors10", "maze12") == "maze"
    assert family_label("authors10", "Rooms_3") == "Rooms"
    assert family_label("authors10", "12") == "numbered"
    assert family_label("generated", "mazes/0012") == "mazes/0012"
    assert family_label("data", "maze12") == "maze12"


def test_held_out_families_and_groups() -> None:
    assert is_heldout("motion_planning/mazes")  # a held-out dataset group
    assert is_heldout("alternating_gaps") and is_heldout("shifting_gaps")
    assert is_heldout("mpd32/alternating_gaps") and is_heldout("a/b/shifting_gaps")
    assert not is_heldout("mpd32/forest")
    assert not is_heldout("forest")
    assert not is_heldout("alternating_gaps/forest")
    assert not is_heldout("motion_planning/mazes/x")


class _Windows:
    """A stand-in for the training windows of one side: the maps listed, by content."""

    def __init__(self, side: int, grids: list[np.ndarray]) -> None:
        self.side = side
        self.keys = {map_key(g) for g in grids}

    def __contains__(self, grid: object) -> bool:
        assert isinstance(grid, np.ndarray) and grid.shape == (self.side, self.side)
        return map_key(grid) in self.keys


def _patch(
    monkeypatch: pytest.MonkeyPatch,
    kind: str,
    instances: list[tuple[str, np.ndarray]],
    *,
    training: Sequence[np.ndarray] = (),
    windows: Sequence[np.ndarray] = (),
    test_maps: Sequence[np.ndarray] = (),
) -> list[tuple[str, object]]:
    calls: list[tuple[str, object]] = []
    names: list[str] = []

    def load_suite(name: str, data_dir: str) -> SimpleNamespace:
        calls.append(("load_suite", (name, data_dir)))
        names.append(name)
        return SimpleNamespace(instances=[SimpleNamespace(family=f, grid=g) for f, g in instances])

    def training_keys(data_dir: str) -> frozenset[bytes]:
        calls.append(("training_keys", data_dir))
        return frozenset(map_key(g) for g in training)

    def train_windows(data_dir: str, side: int) -> _Windows:
        calls.append(("train_windows", (data_dir, side)))
        return _Windows(side, [w for w in windows if w.shape == (side, side)])

    test_keys = {map_key(g) for g in test_maps}
    monkeypatch.setattr(leakage, "load_suite", load_suite)

    def suite_spec(name: str) -> SimpleNamespace:
        assert name == names[-1]  # the suite loaded
        return SimpleNamespace(kind=kind)

    monkeypatch.setattr(leakage, "suite_spec", suite_spec)
    monkeypatch.setattr(leakage, "_training_keys", training_keys)
    monkeypatch.setattr(leakage, "train_windows", train_windows)
    monkeypatch.setattr(leakage, "content_split", lambda k: "test" if k in test_keys else "train")
    return calls


def test_a_data_suite_counts_equal_maps_and_windows_per_family(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    a0, a1, a2 = _map(5, 0), _map(5, 1), _map(5, 2)
    b0, wide = _map(64, 3), _map(4, 0, cols=6)
    c0 = _map(65, 4)
    instances = [
        ("forest", a0),
        ("single_bugtrap/1", b0),
        ("forest", a1),
        ("forest", a2),
        ("single_bugtrap/2", wide),
        ("alternating_gaps", c0),
    ]
    calls = _patch(
        monkeypatch,
        "mp_test",
        instances,
        training=[a1, a2, wide, c0],
        windows=[a0, a2, b0, _map(4, 0)],
    )
    rows = suite_leakage("tiny", Path("/data"))
    assert rows == [
        LeakRow(
            suite="tiny",
            family="mpd32/forest",
            instances=3,
            equal_map=2,
            seen_window=2,
            heldout=False,
        ),
        LeakRow(
            suite="tiny",
            family="mpd32/single_bugtrap",
            instances=2,
            equal_map=1,
            seen_window=1,  # the 64x64 map is checked, the 4x6 one is not square
            heldout=True,  # a held-out group
        ),
        LeakRow(
            suite="tiny",
            family="mpd32/alternating_gaps",
            instances=1,
            equal_map=1,
            seen_window=None,  # side 65 is above every training window
            heldout=True,
        ),
    ]
    assert calls[0] == ("load_suite", ("tiny", "/data"))
    assert {c[1] for c in calls if c[0] == "training_keys"} == {"/data"}
    assert sorted({c[1] for c in calls if c[0] == "train_windows"}) == [("/data", 5), ("/data", 64)]


def test_a_generated_suite_counts_train_content_outside_held_out_families(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    g0, g1, g2, g3 = _map(6, 0), _map(6, 1), _map(6, 2), _map(6, 3)
    calls = _patch(
        monkeypatch,
        "generated",
        [("forest", g0), ("forest", g1), ("shifting_gaps", g2), ("forest", g3)],
        training=[g0, g1, g2, g3],  # not asked for a generated suite
        windows=[g3],
        test_maps=[g1],
    )
    rows = suite_leakage("gen", "/d")
    assert [(r.family, r.instances, r.equal_map, r.seen_window, r.heldout) for r in rows] == [
        ("forest", 3, 2, 1, False),  # g1 is a test map; g0 and g3 fall into training's split
        ("shifting_gaps", 1, 0, 0, True),  # held out: never drawn by training
    ]
    assert not any(c[0] == "training_keys" for c in calls)
