"""The dynamic episode: what the planner sees (no peeking), statuses, waits and collisions."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from imipath.grid.core import move_allowed
from imipath.grid.moves import MOVES, STOP
from imipath.grid.scene import Obstacle, Scene, collision, is_step, random_walk
from imipath.observe.encode import ObservationEncoder
from imipath.planners import make_planner
from imipath.planners.dynamic.episode import DynamicContext, run_dynamic_episode
from imipath.planners.dynamic.planners import (
    DynamicOnlinePlanner,
    SpaceTimeLocalPlanner,
    scene_planner_spec,
)
from imipath.planners.engine.online import LocalDecision
from imipath.search.spacetime import MoveTable

FOV = 7
PLANNERS = [
    "dynamic_astar_local",
    "dynamic_dstar_lite",
    "dynamic_imipath_astar_local@model=uniform",
    "dynamic_stapnet@model=uniform",
]


class LinearActionPrior:
    """A fake 9-action prior (no torch): softmax of a fixed random linear map."""

    def __init__(self, fov: int) -> None:
        self.encoder = ObservationEncoder(fov=fov)
        self.weights = np.random.default_rng(0).normal(size=(4 * fov * fov, 9))

    def action_probs(self, obs: np.ndarray) -> np.ndarray:
        z = obs.reshape(len(obs), -1) @ self.weights
        e = np.exp(z - z.max(axis=1, keepdims=True))
        return (e / e.sum(axis=1, keepdims=True)).astype(np.float32)


class Recorder:
    """Wraps a dynamic local planner and keeps every context it was given."""

    def __init__(self, inner: Any) -> None:
        self.inner = inner
        self.seen: list[DynamicContext] = []

    def reset(self, shape: Any, start: Any, goal: Any, *, rng: np.random.Generator) -> None:
        self.inner.reset(shape, start, goal, rng=rng)

    def decide(self, ctx: DynamicContext) -> LocalDecision:
        self.seen.append(ctx)
        return self.inner.decide(ctx)


def local_of(spec: str) -> Any:
    if spec == "linear":
        return SpaceTimeLocalPlanner(
            LinearActionPrior(FOV),
            horizon=FOV,
            mu=0.5,
            eps=1e-6,
            wait_cost=0.25,
            prediction="velocity",
            escape="seen",
            clearance=1.0,
        )
    planner = make_planner(spec, fov=FOV)
    assert isinstance(planner, DynamicOnlinePlanner)
    return planner.make_local()


def busy_scene(seed: int, extra: tuple[Obstacle, ...] = ()) -> Scene:
    grid = np.random.default_rng(seed).random((24, 24)) < 0.12
    grid[0, :] = grid[:, 0] = grid[-1, :] = grid[:, -1] = False
    grid[1:4, 1:4] = False
    grid[-4:-1, -4:-1] = False
    grid[:, 12] = False
    walks = tuple(random_walk(grid, (r, 12), 200, seed + r) for r in (3, 9, 15, 21))
    return Scene(grid=grid, start=(1, 1), goal=(22, 22), obstacles=walks + extra)


def signature(ctxs: list[DynamicContext]) -> list[tuple[Any, ...]]:
    return [
        (c.time, c.local.position, c.local.window.tobytes(), tuple(sorted(c.obstacles.items())))
        for c in ctxs
    ]


def episode(scene: Scene, spec: str) -> tuple[Any, Recorder]:
    rec = Recorder(local_of(spec))
    memory = "seen" if "dstar" in spec else "none"
    return run_dynamic_episode(scene, rec, name=spec, fov=FOV, memory=memory, max_steps=150), rec


@pytest.mark.parametrize("spec", [*PLANNERS, "linear"])
def test_only_current_cells_inside_the_window_are_seen(spec: str) -> None:
    scene = busy_scene(1)
    _, rec = episode(scene, spec)
    r = (FOV - 1) // 2
    for ctx in rec.seen:
        pos = ctx.local.position
        want = {
            i: (o[0] - pos[0] + r, o[1] - pos[1] + r)
            for i, o in enumerate(scene.positions(ctx.time))
            if max(abs(o[0] - pos[0]), abs(o[1] - pos[1])) <= r
        }
        assert dict(ctx.obstacles) == want
        for i, j in want.values():
            on_goal = ctx.local.to_map((i, j)) == scene.goal
            assert ctx.local.window[i, j] != on_goal and not ctx.static_window[i, j]


def test_the_space_time_recovery_remembers_walls_only() -> None:
    """``dynamic_imipath_astar_local``'s recovery plans over the static windows seen: its seen
    layer holds the walls, the moving obstacles seen on the way never; the episode's knowledge
    holds them as last seen."""
    scene = busy_scene(1)
    _, rec = episode(scene, "dynamic_imipath_astar_local@model=uniform")
    walls, merged = rec.inner.walls, rec.seen[-1].local.knowledge
    assert walls is not None and walls is not merged
    np.testing.assert_array_equal(walls.seen, merged.seen)
    np.testing.assert_array_equal(walls.seen_blocked, scene.grid & walls.seen)
    assert (merged.seen_blocked & ~scene.grid).any()  # an obstacle seen, kept as last seen


@pytest.mark.parametrize("spec", [*PLANNERS, "linear"])
def test_no_peeking_outside_the_window(spec: str) -> None:
    """An obstacle patrolling where the agent never looks changes nothing."""
    scene = busy_scene(2)
    res, rec = episode(scene, spec)
    far = [
        (r, c)
        for r in range(24)
        for c in range(24)
        if not scene.grid[r, c]
        and all(max(abs(r - p[0]), abs(c - p[1])) > (FOV - 1) // 2 + 1 for p in res.path)
    ]
    assert len(far) >= 2
    ghost = Obstacle((far[0],), "once")
    res2, rec2 = episode(busy_scene(2, (ghost,)), spec)
    assert res2.path == res.path and res2.status == res.status
    assert signature(rec2.seen) == signature(rec.seen)


@pytest.mark.parametrize("spec", [*PLANNERS, "linear"])
def test_no_peeking_at_the_future(spec: str) -> None:
    """Obstacles that agree up to time t0 and differ afterwards give the same decisions up to t0."""
    scene = busy_scene(3)
    t0 = 15
    changed = tuple(
        Obstacle(ob.cells[: t0 + 1] + (ob.cells[t0],) * 50, "once") for ob in scene.obstacles
    )
    other = Scene(grid=scene.grid, start=scene.start, goal=scene.goal, obstacles=changed)
    res, rec = episode(scene, spec)
    res2, rec2 = episode(other, spec)
    n = min(t0 + 1, len(rec.seen))
    assert signature(rec.seen[:n]) == signature(rec2.seen[:n])
    assert res.path[: n + 1] == res2.path[: n + 1]


def crossing() -> Scene:
    """The agent walks a corridor (row 4); an obstacle crosses it on column 4 as it arrives."""
    grid = np.ones((9, 9), dtype=bool)
    grid[4, :] = False
    grid[:, 4] = False
    cross = Obstacle(tuple((r, 4) for r in range(9)), "once")
    return Scene(grid=grid, start=(4, 0), goal=(4, 8), obstacles=(cross,))


def test_static_assumption_collides_and_the_space_time_planner_waits() -> None:
    scene = crossing()
    astar = make_planner("dynamic_astar_local").plan_scene(scene)
    assert astar.status.value == "collision" and astar.info["collisions"] == 1
    assert astar.info["kind"] in ("vertex", "swap")
    imi = make_planner("dynamic_imipath_astar_local@model=uniform").plan_scene(scene)
    assert imi.solved and imi.info["collisions"] == 0 and imi.info["waits"] >= 1
    assert imi.steps == round(imi.length) + imi.info["waits"]  # straight moves only
    assert any(a == b for a, b in zip(imi.path[:-1], imi.path[1:], strict=True))
    for t, (a, b) in enumerate(zip(imi.path[:-1], imi.path[1:], strict=True)):
        assert collision(scene, t, a, b) is None
    oracle = make_planner("dynamic_oracle").plan_scene(scene)
    assert oracle.solved and oracle.length == 8.0


def test_wall_moves_and_stop_actions() -> None:
    class Fixed:
        def __init__(self, moves: list[int]) -> None:
            self.moves = moves

        def reset(self, *args: Any, **kw: Any) -> None:
            pass

        def decide(self, ctx: DynamicContext) -> LocalDecision:
            return LocalDecision(move=self.moves[ctx.time])

    scene = crossing()
    res = run_dynamic_episode(scene, Fixed([STOP, 2, 0]), name="x", fov=FOV)
    assert res.status.value == "collision" and res.info["kind"] == "wall"
    assert res.path == ((4, 0), (4, 0), (4, 1)) and res.info["waits"] == 1


def test_scene_planner_spec() -> None:
    assert scene_planner_spec("imipath_astar_local@mu=1") == "dynamic_imipath_astar_local@mu=1"
    assert scene_planner_spec("dynamic_oracle") == "dynamic_oracle"


def pocket(delay: int) -> Scene:
    """A corridor with a one-cell dead end below it; an obstacle walks down the corridor towards
    the agent (after ``delay`` steps) and turns into the dead end."""
    rows = ["#############", ".............", "####.########", "#############"]
    grid = np.array([[ch == "#" for ch in row] for row in rows])
    walk = [(1, 12)] * delay + [(1, c) for c in range(12, 3, -1)] + [(2, 4)]
    return Scene(grid=grid, start=(1, 0), goal=(1, 12), obstacles=(Obstacle(tuple(walk)),))


@pytest.mark.parametrize("delay", [0, 2])
def test_lookahead_keeps_an_escape_route(delay: int) -> None:
    """Without the lookahead rule the agent hides in the dead end (safe for one step whatever the
    obstacle does, and safe later under constant velocity), the obstacle follows it in and the
    least-risk fallback loses; with it the agent backs down the corridor and arrives."""
    scene = pocket(delay)
    old = make_planner("dynamic_imipath_astar_local@model=uniform@lookahead=0").plan_scene(scene)
    assert old.status.value == "collision" and (2, 4) in old.path
    new = make_planner("dynamic_imipath_astar_local@model=uniform").plan_scene(scene)
    assert new.solved and new.info["collisions"] == 0 and (2, 4) not in new.path
    for t, (a, b) in enumerate(zip(new.path[:-1], new.path[1:], strict=True)):
        assert collision(scene, t, a, b) is None


def _walk_ends(grid: np.ndarray, start: Any, k: int) -> set[Any]:
    """Every cell a legal walk of ``k`` steps (stays included) from ``start`` can end on."""
    ends = {start}
    for _ in range(k):
        ends = {
            (c[0] + dr, c[1] + dc)
            for c in ends
            for dr in (-1, 0, 1)
            for dc in (-1, 0, 1)
            if 0 <= c[0] + dr < grid.shape[0]
            and 0 <= c[1] + dc < grid.shape[1]
            and is_step(grid, c, (c[0] + dr, c[1] + dc))
        }
    return ends


@pytest.mark.parametrize("seed", range(30))
def test_survival_matches_brute_force(seed: int) -> None:
    """The steps each first action survives, against enumerating every timed path of the agent
    and every walk of each obstacle."""
    rng = np.random.default_rng(seed)
    fov, depth = 7, int(rng.integers(1, 4))
    grid = rng.random((fov, fov)) < 0.3
    center = (3, 3)
    grid[center] = False
    free = [tuple(int(x) for x in c) for c in np.argwhere(~grid) if tuple(c) != center]
    wild = [free[i] for i in rng.choice(len(free), size=int(rng.integers(1, 3)), replace=False)]
    planner = local_of("dynamic_imipath_astar_local@model=uniform")
    planner.lookahead = depth
    ctx = SimpleNamespace(local=SimpleNamespace(center=center), static_window=grid)
    empty = [set() for _ in range(planner.horizon + 1)]
    got = planner._survival(ctx, MoveTable(grid), empty, empty[:-1], wild)
    if got is None:  # no obstacle near enough: every legal first action survives the depth
        assert all(max(abs(o[0] - 3), abs(o[1] - 3)) > 2 * depth for o in wild)
        got = np.array(
            [depth if a == STOP or move_allowed(grid, center, a) else -1 for a in range(9)]
        )
    danger = [set().union(*(_walk_ends(grid, o, k) for o in wild)) for k in range(depth + 1)]

    def lasts(cell: Any, k: int) -> int:
        """Steps survived from ``cell`` entered at time ``k`` (0 if it is reachable then)."""
        if cell in danger[k]:
            return k - 1
        if k == depth:
            return k
        nxt = [n for n in _walk_ends(grid, cell, 1) if n != cell] + [cell]
        return max(lasts(n, k + 1) for n in nxt)

    for a in range(9):
        if a == STOP:
            cell = center
        else:
            cell = (center[0] + int(MOVES[a, 0]), center[1] + int(MOVES[a, 1]))
            if not move_allowed(grid, center, a):
                assert got[a] == -1
                continue
        assert int(got[a]) == max(lasts(cell, 1), 0)
