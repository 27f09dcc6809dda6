"""Dynamic scenes: obstacle modes, the collision rule (vertex and swap), and bad scene files."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from imipath.grid.scene import (
    Obstacle,
    ObstacleInWallError,
    ObstacleJumpError,
    ObstacleOffMapError,
    Scene,
    SceneError,
    collision,
    random_walk,
    read_scene,
    scene_from_dict,
    write_scene,
)

GRID = np.zeros((6, 6), dtype=bool)
GRID[2, 2] = True


def test_modes_run_through_their_cells() -> None:
    cells = ((0, 5), (1, 5), (2, 5))
    bounce = Obstacle(cells, "bounce")
    loop = Obstacle(((0, 0), (0, 1), (1, 1), (1, 0)), "loop")
    once = Obstacle(cells, "once")
    assert [bounce.cell_at(t)[0] for t in range(7)] == [0, 1, 2, 1, 0, 1, 2]
    assert [loop.cell_at(t) for t in (0, 3, 4, 5)] == [(0, 0), (1, 0), (0, 0), (0, 1)]
    assert [once.cell_at(t)[0] for t in (0, 2, 9)] == [0, 2, 2]
    assert (bounce.period, loop.period, Obstacle(((1, 1),), "loop").period) == (4, 4, 1)


def test_collision_vertex_and_swap() -> None:
    ob = Obstacle(((0, 4), (0, 3), (0, 2)), "once")
    scene = Scene(grid=GRID, start=(0, 0), goal=(5, 5), obstacles=(ob,))
    assert collision(scene, 0, (1, 3), (0, 3)) == ("vertex", 0)  # both enter (0, 3) at t = 1
    assert collision(scene, 0, (0, 3), (0, 4)) == ("swap", 0)  # (0, 3) <-> (0, 4)
    assert collision(scene, 0, (0, 3), (1, 4)) is None  # the agent leaves as it comes: no swap
    assert collision(scene, 1, (0, 2), (0, 2)) == ("vertex", 0)  # waiting where it arrives
    assert collision(scene, 5, (0, 1), (0, 1)) is None  # a "once" obstacle stays at (0, 2)
    assert collision(scene, 5, (0, 1), (0, 2)) == ("vertex", 0)


def test_diagonal_crossing_is_not_a_collision() -> None:
    ob = Obstacle(((0, 1), (1, 0)), "once")
    scene = Scene(grid=np.zeros((3, 3), dtype=bool), start=(0, 0), goal=(2, 2), obstacles=(ob,))
    assert collision(scene, 0, (0, 0), (1, 1)) is None


def test_random_walk_is_seeded_and_legal() -> None:
    a = random_walk(GRID, (0, 0), 50, 3)
    b = random_walk(GRID, (0, 0), 50, 3)
    assert a == b and len(a.cells) == 51
    a.check(GRID, corner_cutting=False)  # raises when a step breaks the rules


def _scene_dict(**changes: Any) -> dict[str, Any]:
    data: dict[str, Any] = {
        "format": "imipath-scene",
        "version": 1,
        "map": ["......", "......", "..#...", "......", "......", "......"],
        "start": [0, 0],
        "goal": [5, 5],
        "obstacles": [{"mode": "bounce", "cells": [[0, 5], [1, 5], [2, 5]]}],
    }
    data.update(changes)
    return data


def test_round_trip(tmp_path: Path) -> None:
    scene = scene_from_dict(
        _scene_dict(
            obstacles=[
                {"mode": "loop", "cells": [[4, 4], [4, 5], [5, 5], [5, 4]]},
                {"mode": "random_walk", "start": [3, 0], "steps": 12, "seed": 1},
            ]
        )
    )
    back = read_scene(write_scene(tmp_path / "s.json", scene))
    assert back.obstacles == scene.obstacles
    assert (back.grid == scene.grid).all() and (back.start, back.goal) == ((0, 0), (5, 5))
    assert back.obstacles[1].seed == 1 and len(back.obstacles[1].cells) == 13


@pytest.mark.parametrize(
    ("obstacle", "error", "match"),
    [
        ({"mode": "once", "cells": [[0, 5], [0, 6]]}, ObstacleOffMapError, "outside the 6x6"),
        ({"mode": "once", "cells": [[1, 2], [2, 2]]}, ObstacleInWallError, "blocked map cell"),
        ({"mode": "once", "cells": [[0, 5], [2, 5]]}, ObstacleJumpError, "step 0"),
        ({"mode": "once", "cells": [[1, 1], [2, 1], [3, 3]]}, ObstacleJumpError, "step 1"),
        ({"mode": "once", "cells": [[1, 3], [2, 3], [3, 2]]}, ObstacleJumpError, "legal"),
        ({"mode": "loop", "cells": [[4, 4], [4, 5], [5, 5]]}, None, None),
        ({"mode": "loop", "cells": [[3, 3], [3, 4], [3, 5]]}, ObstacleJumpError, "step 2"),
        ({"mode": "fly", "cells": [[0, 5]]}, SceneError, "mode must be"),
        ({"mode": "once", "cells": []}, SceneError, "non-empty"),
        ({"mode": "once", "cells": [[0, 5.5]]}, SceneError, "two integers"),
        (
            {"mode": "random_walk", "start": [2, 2], "steps": 3, "seed": 0},
            ObstacleInWallError,
            "walk",
        ),
        ({"mode": "random_walk", "start": [0, 3], "steps": -1, "seed": 0}, SceneError, "steps"),
        ({"mode": "once", "cells": [[0, 0]]}, SceneError, "starts on the agent's start"),
    ],
)
def test_bad_obstacles(obstacle: dict[str, Any], error: type | None, match: str | None) -> None:
    data = _scene_dict(obstacles=[obstacle])
    if error is None:
        scene_from_dict(data)
        return
    with pytest.raises(error, match=match):
        scene_from_dict(data)


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"format": "other"}, "not a scene file"),
        ({"version": 9}, "version 9"),
        ({"map": ["..x"]}, "ASCII maps"),
        ({"map": "......"}, "list of rows"),
        ({"start": [2, 2]}, "blocked"),
        ({"goal": [9, 9]}, "outside"),
        ({"obstacles": {}}, "must be a list"),
        ({"corner_cutting": 1}, "corner_cutting"),
    ],
)
def test_bad_scene_fields(changes: dict[str, Any], match: str) -> None:
    with pytest.raises(SceneError, match=match):
        scene_from_dict(_scene_dict(**changes))


def test_bad_files(tmp_path: Path) -> None:
    with pytest.raises(SceneError, match="cannot read"):
        read_scene(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(SceneError, match="not valid JSON"):
        read_scene(bad)
    bad.write_text(json.dumps([1, 2]))
    with pytest.raises(SceneError, match="JSON object"):
        read_scene(bad)
