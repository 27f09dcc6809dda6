"""No peeking (spec §3): an online planner's result depends only on the cells it observed.

Run an episode, take the union of the windows along the executed path (every cell the agent
could have seen), flip cells outside it at random (start and goal stay free), run again with the
same seed: the result must be identical. :data:`ONLINE_PLANNERS` comes from the registry, so a
newly registered online planner is checked without editing this file.
"""

from __future__ import annotations

import numpy as np
import pytest
from oracle import LinearPrior, solvable_instance

from imipath.planners import Planner, Status, available_planners, make_planner
from imipath.planners.engine.online import OnlinePlanner, SeenMapPlanner
from imipath.planners.engine.registry import PLANNERS, planner_class

FOV = 7


def _online_planners() -> list[str]:
    """Every registered planner under partial observability, from the registry: each planner
    class by its own name, and the colonies once per variant, with and without the prior
    (Hybrid v2), at the light budget that keeps the test short."""
    names = []
    for name in available_planners():
        cls = planner_class(name)
        if not (isinstance(cls, type) and issubclass(cls, OnlinePlanner)):
            continue
        fixed = dict(PLANNERS.entry(name).options)
        colony = fixed.get("budget") == "light" and "prior_radius" not in fixed
        if not fixed or (colony and fixed.get("fusion") in ("none", "v2")):
            names.append(name)
    return names


ONLINE_PLANNERS = _online_planners()
"""Registry names of the planners under partial observability."""

EXTRA_OPTIONS: dict[str, list[dict[str, object]]] = {
    "imipath_astar_local_plus": [
        {},  # the shipped occupancy prior, expected-cost search
        {"model": "uniform"},  # the occupancy rule's prior-free twin
        {"connectivity": 4},
        {"check": 50},  # the self-check
        {"prior": "moves"},
        {"prior": "moves", "model": "uniform"},
        {"prior": "moves", "local_goal": "paper"},
    ],
    "imipath_pfaco_plus": [{"budget": "light"}],
    "astar_local": [{}, {"escape": "none"}, {"escape": "unvisited"}, {"connectivity": 4}],
    "astar_replan": [{}, {"connectivity": 4}],
    "dstar_lite": [{}, {"connectivity": 4}],
    "pfaco_light": [{}, {"connectivity": 4}],
    "imipath_astar_local": [
        {"model": "uniform"},
        {"model": "uniform", "escape": "none"},
        {"model": LinearPrior(FOV)},
        {"model": LinearPrior(FOV), "escape": "none"},
        {"model": LinearPrior(FOV), "escape": "prior"},
    ],
    "stapnet": [{}, {"model": LinearPrior(FOV)}],  # shipped 11x11 network on the 7x7 view
}
"""Option sets to check per planner (default: the planner's defaults only)."""
EXTRA_OPTIONS.update(  # fused ant colonies with the uniform prior: no torch needed
    {
        n: [{"model": "uniform"}]
        for n in ONLINE_PLANNERS
        if n.startswith("imipath_") and "_light" in n
    }
)


def _memories(name: str) -> tuple[str, ...]:
    """The knowledge modes a planner accepts: planners on the seen map take ``"seen"`` only."""
    cls = planner_class(name)
    return ("seen",) if isinstance(cls, type) and issubclass(cls, SeenMapPlanner) else MODES


MODES = ("none", "seen")


def _instance(seed: int) -> tuple[np.ndarray, tuple[int, int], tuple[int, int]]:
    """A 24x24 map with 25% obstacles and a start/goal pair in one 4-connected component."""
    return solvable_instance(np.random.default_rng(seed), (24, 24), 0.25, min_cells=20)


def _observed(shape: tuple[int, int], path: tuple[tuple[int, int], ...], fov: int) -> np.ndarray:
    r = (fov - 1) // 2
    seen = np.zeros(shape, dtype=bool)
    for row, col in path:
        seen[max(row - r, 0) : row + r + 1, max(col - r, 0) : col + r + 1] = True
    return seen


def check_no_peeking(planner: Planner, seed: int) -> None:
    """Plan on :func:`_instance` ``(seed)``, flip the cells no window along the path covered, plan
    again with the same seed: the results must be identical (``planner.fov`` gives the window)."""
    fov = int(getattr(planner, "fov", FOV))
    grid, start, goal = _instance(seed)
    first = planner.plan(grid, start, goal, rng=np.random.default_rng(seed))
    seen = _observed(grid.shape, first.path, fov)
    assert not seen.all(), "the test needs unobserved cells to flip"
    flip = ~seen & (np.random.default_rng(100 + seed).random(grid.shape) < 0.5)
    other = grid ^ flip
    other[start] = other[goal] = False
    assert (other != grid).any()
    second = planner.plan(other, start, goal, rng=np.random.default_rng(seed))
    # stalled or no_path is judged on the true map after the planner gave up: the flipped cells
    # may close the last path, the planner's moves stay the same
    gave_up = {Status.STALLED, Status.NO_PATH}
    assert second.status == first.status or {first.status, second.status} <= gave_up
    assert second.path == first.path
    assert second.explored == first.explored
    assert second.replans == first.replans
    assert second.length == first.length


CASES = [
    (name, options, memory)
    for name in ONLINE_PLANNERS
    for options in EXTRA_OPTIONS.get(name, [{}])
    for memory in _memories(name)
]
"""Every planner, option set and knowledge mode it accepts (no case is skipped)."""


@pytest.mark.parametrize(("name", "options", "memory"), CASES)
@pytest.mark.parametrize("seed", range(3))
def test_unobserved_cells_do_not_matter(
    name: str, options: dict[str, object], memory: str, seed: int
) -> None:
    check_no_peeking(make_planner(name, fov=FOV, memory=memory, **options), seed)
