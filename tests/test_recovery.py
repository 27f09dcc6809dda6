"""The prior-free ``"seen"`` recovery (planners/engine/recovery.py) and the like-for-like
defaults."""

from __future__ import annotations

import numpy as np
import pytest
from oracle import ascii_map, solvable_instance

from imipath.errors import ConfigError
from imipath.evaluation.suites import GENERATED_FAMILIES
from imipath.grid.core import Cell
from imipath.grid.paths import check_path
from imipath.grid.sampling import generate_instance
from imipath.observe.encode import ObservationEncoder
from imipath.planners import make_planner
from imipath.planners.astar_local import AStarLocal, AStarLocalPlanner
from imipath.planners.engine.online import LocalContext, LocalDecision, run_episode
from imipath.planners.engine.recovery import SeenRecovery
from imipath.planners.engine.result import Status
from imipath.planners.imipath_astar import ImiPathAStarLocal, ImiPathAStarLocalPlanner

WALL = np.zeros((25, 25), dtype=bool)
WALL[3:22, 12] = True  # wider than the 11x11 view, across the goal direction
START, GOAL = (12, 2), (12, 22)


def test_the_default_names_share_the_recovery_and_the_cadence() -> None:
    base = make_planner("astar_local")
    ours = make_planner("imipath_astar_local", model="uniform")
    assert isinstance(base, AStarLocal) and isinstance(ours, ImiPathAStarLocal)
    assert base.escape == ours.escape == "seen"
    lb, lo = base.make_local(), ours.make_local()
    assert isinstance(lb, AStarLocalPlanner) and isinstance(lo, ImiPathAStarLocalPlanner)
    assert isinstance(lb.recovery, SeenRecovery) and isinstance(lo.recovery, SeenRecovery)
    assert lb.recovery.leave == lo.recovery.leave == "record"
    # the paper's rule has no recovery on either side
    assert make_planner("imipath_astar_local_paper", model="uniform").escape == "none"  # type: ignore[attr-defined]
    assert AStarLocal(escape="none").make_local().recovery is None  # type: ignore[attr-defined]
    # same cadence: one decision per executed move on both sides, recovery steps included
    rb, ro = base.plan(WALL, START, GOAL), ours.plan(WALL, START, GOAL)
    assert rb.status == ro.status == Status.SOLVED
    assert rb.replans == rb.steps and ro.replans == ro.steps


def test_a_wall_wider_than_the_view_enters_and_leaves_the_recovery() -> None:
    local = AStarLocalPlanner("seen")
    res = run_episode(WALL, START, GOAL, local, name="a")
    assert res.status is Status.SOLVED
    check_path(WALL, res.path, START, GOAL)
    assert local.recovery is not None
    assert local.recovery.entries >= 1 and not local.recovery.active  # left once past the wall
    # the paper's rule stalls at the wall; the recovery walks around it near the optimum
    assert AStarLocal(escape="none").plan(WALL, START, GOAL).status is Status.STALLED
    optimum = make_planner("astar_global").plan(WALL, START, GOAL).length
    assert res.length < 1.3 * optimum


def test_leave_never_follows_the_plan_to_the_goal() -> None:
    local = AStarLocalPlanner("seen")
    local.recovery = SeenRecovery(leave="never")
    res = run_episode(WALL, START, GOAL, local, name="a")
    assert res.status is Status.SOLVED and local.recovery.active
    with pytest.raises(ConfigError, match="leave"):
        SeenRecovery(leave="sometimes")


def test_the_plan_is_searched_again_when_a_new_obstacle_blocks_a_diagonal() -> None:
    """A kept plan whose diagonal step loses a side cell is refused (else a collision)."""
    grid = ascii_map(
        """
        ..........
        ..........
        ..........
        ..........
        """
    )
    rec = SeenRecovery()
    rec.reset((3, 9))
    rec._plan = [(0, 0), (1, 1), (2, 2)]
    belief = np.zeros(grid.shape, dtype=bool)
    assert rec._valid(belief, (0, 0), corner_cutting=False)
    belief[0, 1] = True  # a side cell of the step (0, 0) -> (1, 1)
    assert not rec._valid(belief, (0, 0), corner_cutting=False)
    assert rec._valid(belief, (0, 0), corner_cutting=True)  # one free side suffices with cutting
    belief[1, 0] = True
    assert not rec._valid(belief, (0, 0), corner_cutting=True)
    assert not rec._valid(belief, (1, 1), corner_cutting=False)  # not at the plan's start


def _instances(n: int) -> list[tuple[np.ndarray, tuple[int, int], tuple[int, int], bool, int]]:
    """``n`` solvable maps: the ten generated families and uniform random obstacles, mixed
    sizes, both corner rules, views 5 to 11 (seed tag 9_100, not an evaluation seed)."""
    out = []
    for i in range(n):
        rng = np.random.default_rng(np.random.SeedSequence([9_100, i]))
        cut, fov = bool(i % 2), (5, 7, 11)[i % 3]
        if i % 11 == 10:
            grid, start, goal = solvable_instance(rng, (24, 28), float(rng.uniform(0.1, 0.4)))
        else:
            size = int(rng.integers(15, 41))
            inst = generate_instance(
                GENERATED_FAMILIES[i % 10], size, rng=rng, min_distance=size / 3,
                corner_cutting=cut,
            )  # fmt: skip
            grid, start, goal = inst.grid, inst.start, inst.goal
        out.append((grid, start, goal, cut, fov))
    return out


def test_astar_local_with_the_recovery_solves_every_solvable_map() -> None:
    solved = 0
    for grid, start, goal, cut, fov in _instances(200):
        res = AStarLocal(fov=fov, corner_cutting=cut).plan(grid, start, goal)
        assert res.status is Status.SOLVED, (start, goal, cut, fov, res.status)
        check_path(grid, res.path, start, goal, corner_cutting=cut)
        solved += 1
    assert solved == 200


def test_imipath_astar_local_with_the_recovery_solves_every_solvable_map() -> None:
    for grid, start, goal, cut, fov in _instances(40):
        planner = ImiPathAStarLocal(fov=fov, corner_cutting=cut, model="uniform")
        res = planner.plan(grid, start, goal)
        assert res.status is Status.SOLVED, (start, goal, cut, fov, res.status)
        check_path(grid, res.path, start, goal, corner_cutting=cut)


class _KeepsKnowledge(AStarLocalPlanner):
    """A*_Local keeping the knowledge of its last decision."""

    def decide(self, ctx: LocalContext) -> LocalDecision:
        self.knowledge = ctx.knowledge
        return super().decide(ctx)


def test_the_recovery_reads_only_observed_cells() -> None:
    """Flipping cells no window covered changes nothing, on a map where the recovery runs."""
    rng = np.random.default_rng(3)
    for _ in range(5):
        grid = WALL.copy()
        grid[rng.random(grid.shape) < 0.08] = True
        grid[START] = grid[GOAL] = False
        local = _KeepsKnowledge("seen")
        first = run_episode(grid, START, GOAL, local, name="a", fov=7)
        assert local.recovery is not None and local.recovery.entries >= 1
        seen = np.zeros(grid.shape, dtype=bool)
        for r, c in first.path[:-1]:  # the loop ends on the goal without observing there
            seen[max(r - 3, 0) : r + 4, max(c - 3, 0) : c + 4] = True
        # the recovery's belief, the seen layer: what was seen
        assert np.array_equal(local.knowledge.seen_blocked, grid & seen)
        other = grid ^ (~seen & (rng.random(grid.shape) < 0.5))
        other[START] = other[GOAL] = False
        second = run_episode(other, START, GOAL, AStarLocalPlanner("seen"), name="a", fov=7)
        assert (second.status, second.path, second.explored) == (
            first.status,
            first.path,
            first.explored,
        )


def test_uniform_prior_rho_one_reproduces_astar_local_under_the_default() -> None:
    entered = 0
    for grid, start, goal, cut, fov in _instances(40):
        base_local = AStarLocalPlanner()
        base = run_episode(grid, start, goal, base_local, name="a", fov=fov, corner_cutting=cut)
        ours = ImiPathAStarLocal(fov=fov, corner_cutting=cut, model="uniform", rho=1.0)
        res = ours.plan(grid, start, goal)
        assert (res.status, res.path, res.explored, res.replans) == (
            base.status,
            base.path,
            base.explored,
            base.replans,
        )
        assert base_local.recovery is not None
        entered += base_local.recovery.entries > 0
    assert entered >= 5  # the recovery ran on part of the maps


class _CountingPrior:
    """The uniform prior, counting the observations it is asked about."""

    def __init__(self, fov: int) -> None:
        self.encoder = ObservationEncoder(fov=fov)
        self.calls = 0

    def probs(self, obs: np.ndarray) -> np.ndarray:
        self.calls += len(obs)
        return np.full((len(obs), 8), 1.0 / 8, dtype=np.float32)


def test_the_default_prior_never_chooses_a_recovery_move() -> None:
    """While the recovery is active ImiPath_A*_Local asks no prior and moves as A*_Local does."""
    prior = _CountingPrior(11)
    local = ImiPathAStarLocalPlanner(prior, cache=False)
    base = AStarLocalPlanner()
    base.reset(WALL.shape, START, GOAL, rng=np.random.default_rng(0))
    active_steps = 0

    class Both:
        """Runs ImiPath_A*_Local and hands every context to A*_Local too."""

        def reset(
            self, shape: tuple[int, int], start: Cell, goal: Cell, *, rng: np.random.Generator
        ) -> None:
            local.reset(shape, start, goal, rng=rng)

        def decide(self, ctx: LocalContext) -> LocalDecision:
            nonlocal active_steps
            before = prior.calls
            ours = local.decide(ctx)
            theirs = base.decide(ctx)
            assert local.recovery is not None and base.recovery is not None
            assert local.recovery.active == base.recovery.active
            if local.recovery.active:
                active_steps += 1
                assert prior.calls == before and ours == theirs
            return ours

    res = run_episode(WALL, START, GOAL, Both(), name="x")
    assert res.status is Status.SOLVED and active_steps > 5 and prior.calls > 0


@pytest.mark.parametrize(
    ("name", "options"),
    [
        ("astar_local", {}),
        ("imipath_astar_local", {"model": "uniform", "recovery_prior": True}),
        ("imipath_astar_local_plus", {"model": "uniform"}),
        ("imipath_astar_local_plus", {"model": "uniform", "prior": "moves"}),
        ("pfaco", {}),
        ("imipath_pfaco_plus", {"model": "uniform"}),
    ],
)
def test_the_planners_keep_no_seen_map_of_their_own(name: str, options: dict[str, object]) -> None:
    """The recovery and the plus planners read the knowledge's seen layer: after an episode past
    a wall wider than the view, no part of the decision maker holds an ``(H, W)`` bool array
    (but the mask of the field's rows filled so far, :class:`FieldTerms`)."""
    from imipath.planners.imipath_plus import FieldTerms

    planner = make_planner(name, **options)
    local = planner.make_local()  # type: ignore[attr-defined]
    result = planner.run_local(local, WALL, START, GOAL)  # type: ignore[attr-defined]
    assert result.status is Status.SOLVED
    found, todo, walked = [], [local], set()
    while todo:
        obj = todo.pop()
        if id(obj) in walked:
            continue
        walked.add(id(obj))
        if isinstance(obj, FieldTerms):
            todo.append(obj.arrays()[0])  # its rows; its (H, W) mask says which are filled
        elif isinstance(obj, np.ndarray):
            found += [obj.shape] if obj.shape == WALL.shape and obj.dtype == bool else []
        elif isinstance(obj, dict | list | tuple):
            todo += list(obj.values()) if isinstance(obj, dict) else list(obj)
        elif hasattr(obj, "__dict__") or hasattr(obj, "__slots__"):
            slots = [getattr(obj, s) for s in getattr(obj, "__slots__", ()) if hasattr(obj, s)]
            todo += list(getattr(obj, "__dict__", {}).values()) + slots
    assert found == []
