"""imipath planners as POGEMA policies (the extra ``imipath[pogema]``, in its own environment).

POGEMA (``pogema`` 1.4.0) is a 4-connected world: actions ``0 stay, 1 up, 2 down, 3 left,
4 right`` (its ``GridConfig.MOVES``, ``(dx, dy)`` with ``x`` the row and ``y`` the column, the
same ``(row, col)`` convention as imipath). Its POMAPF observations give each agent an
``(2r + 1, 2r + 1)`` window of ``obstacles`` and ``agents`` around it (out of the map reads
blocked) and its ``xy`` and ``target_xy`` relative to the cell it started on; it never tells the
agent the map. :class:`ImipathPolicy` plays an imipath planner at ``connectivity=4`` from those
observations alone: each agent keeps its own knowledge in a frame centred on its start, large
enough for any map of the configured size, and decides one move per step.

Several agents: each plans alone. The others it sees are blocked cells of this step's window (not
of its memory: they move) and of its seen layer as last seen, the goal excepted; a move into a
cell another agent occupies becomes ``stay``, and after :data:`BLOCKED_PATIENCE` steps in a row
without moving the agent takes a random free straight move (POGEMA's ``AStarAgent`` moves at
random whenever it did not move).

Example::

    from pogema import GridConfig, pogema_v0
    from imipath.integrations.pogema import ImipathPolicy, play

    config = GridConfig(size=32, density=0.3, num_agents=8, seed=0, obs_radius=5,
                        observation_type="POMAPF", on_target="nothing", max_episode_steps=256)
    metrics = play(pogema_v0(config), ImipathPolicy(config, "astar_local@connectivity=4"))
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from imipath.errors import ConfigError
from imipath.evaluation.suites import SUITE_SIZE, Suite, SuiteInstance, SuiteSpec
from imipath.extras import needs
from imipath.grid.core import Cell
from imipath.grid.generators import mazes
from imipath.grid.moves import MOVES, moved
from imipath.observe.window import to_window, window_origin
from imipath.planners import make_planner, planner_spec
from imipath.planners.engine.online import (
    Episode,
    LocalContext,
    LocalPlanner,
    OnlinePlanner,
    take_step,
)
from imipath.planners.engine.result import Status

with needs("pogema"):
    from pogema import GridConfig
    from pogema.grid import Grid

STAY = 0
"""POGEMA's action that keeps the agent in place."""

POGEMA_ACTIONS: dict[int, int] = {0: 1, 4: 2, 6: 3, 2: 4}
"""imipath move index (:data:`~imipath.grid.moves.MOVES`: 0 N, 2 E, 4 S, 6 W) -> POGEMA action
(1 up ``(-1, 0)``, 2 down ``(1, 0)``, 3 left ``(0, -1)``, 4 right ``(0, 1)``)."""

BLOCKED_PATIENCE = 3
"""Steps in a row without moving (another agent in the way) before a random free move."""


def pogema_action(move: int | None) -> int:
    """The POGEMA action of an imipath move (``None``: no move, :data:`STAY`).

    Raises:
        ConfigError: a diagonal move (POGEMA has none).
    """
    if move is None:
        return STAY
    if move not in POGEMA_ACTIONS:
        raise ConfigError(f"move {move} is diagonal; POGEMA's world is 4-connected")
    return POGEMA_ACTIONS[move]


class _Agent:
    """One agent's frame, episode and local planner."""

    def __init__(self, planner: OnlinePlanner, size: tuple[int, int], fov: int, seed: int):
        r = (fov - 1) // 2
        # relative coordinates lie in [-(H - 1), H - 1] x [-(W - 1), W - 1]; the window adds r
        self.offset = (size[0] - 1 + r, size[1] - 1 + r)
        self.shape = (2 * self.offset[0] + 1, 2 * self.offset[1] + 1)
        # POGEMA's world: straight moves only; POGEMA, not the planner's max_steps, ends episodes
        self.options: dict[str, Any] = {
            **planner.episode_options(),
            "max_steps": None,
            "connectivity": 4,
        }
        self.local: LocalPlanner = planner.make_local()
        self.episode: Episode | None = None
        self.still = 0
        self.rng = np.random.default_rng(seed)

    def cell(self, xy: Sequence[int]) -> Cell:
        return int(xy[0]) + self.offset[0], int(xy[1]) + self.offset[1]

    def act(self, obs: Mapping[str, Any], others: bool) -> int:
        pos, goal = self.cell(obs["xy"]), self.cell(obs["target_xy"])
        ep = self.episode
        if ep is None or goal != ep.goal:  # a new episode (or a new target): start afresh
            ep = self.episode = Episode(
                shape=self.shape,
                start=pos,
                goal=goal,
                local=self.local,
                rng=self.rng,
                **self.options,
            )
            self.still = 0
        if ep.trajectory and ep.trajectory[-1] == pos:
            self.still += 1
        else:
            ep.trajectory.append(pos)
            self.still = 0
        window = np.asarray(obs["obstacles"]) > 0
        agents = np.asarray(obs["agents"]) > 0 if others else None
        others_here = _Others(window, agents, pos, goal)
        move = take_step(ep, window, others_here)  # every step, so incremental planners see it
        if ep.status is Status.SOLVED:
            return STAY
        ep.status = None  # POGEMA ends the episode: an agent without a move stays, and goes on
        if self.still >= BLOCKED_PATIENCE:
            return self._random_free(window | others_here.agents)
        if move is not None and others_here.agents[moved(others_here.center, move)]:
            return STAY
        return pogema_action(move)

    def _random_free(self, blocked: np.ndarray) -> int:
        c = (blocked.shape[0] - 1) // 2
        free = [k for k in POGEMA_ACTIONS if not blocked[c + MOVES[k, 0], c + MOVES[k, 1]]]
        return POGEMA_ACTIONS[int(self.rng.choice(free))] if free else STAY


class _Others:
    """The other agents of one step, the world hook of
    :func:`~imipath.planners.engine.online.take_step`: blocked cells of this step's window and of
    the seen layer (not of the memory: they move), the agent's own cell and the goal excepted
    (``pos``, ``goal``: map coords)."""

    def __init__(self, walls: np.ndarray, agents: np.ndarray | None, pos: Cell, goal: Cell):
        self.walls = walls
        self.agents = np.zeros_like(walls) if agents is None else agents
        self.center = ((walls.shape[0] - 1) // 2,) * 2
        self.others: np.ndarray | None = None
        if self.agents.any():
            self.others = self.agents.copy()
            self.others[self.center] = False
            fov = walls.shape[0]
            gi, gj = to_window(goal, window_origin(pos, fov))
            if 0 <= gi < fov and 0 <= gj < fov:
                self.others[gi, gj] = False

    def context(self, ctx: LocalContext) -> LocalContext:
        """The view with the other agents blocked (none but the agent itself and the goal)."""
        if self.others is None:
            return ctx
        self.agents = self.others
        return dataclasses.replace(ctx, window=ctx.window | self.others)

    def action(self, move: int | None) -> int | None:
        """The planner's move as it is."""
        return move


class ImipathPolicy:
    """An imipath planner as a POGEMA policy: ``act(observations) -> actions``.

    Args:
        grid_config: the episode's ``pogema.GridConfig`` (POMAPF or MAPF observations; its
            ``obs_radius`` gives the view ``fov = 2 * obs_radius + 1``, its ``width`` and
            ``height`` the frame; nothing else of it is read).
        planner: an imipath planner spec (``NAME@key=value...``) or an online planner; it runs
            at ``connectivity=4`` (a spec without it gets it).
        seed: seed of each agent's generator (agent ``i`` uses ``seed + i``).

    Raises:
        ConfigError: a planner that cannot run at ``connectivity=4``, a planner not under the
            view, default observations (no coordinates), or lifelong targets.
    """

    def __init__(
        self, grid_config: Any, planner: str | OnlinePlanner = "astar_local", *, seed: int = 0
    ):
        if grid_config.observation_type not in ("POMAPF", "MAPF"):
            raise ConfigError(
                "ImipathPolicy needs observation_type='POMAPF' (or 'MAPF'): the coordinates, "
                f"got {grid_config.observation_type!r}"
            )
        if grid_config.on_target == "restart":
            raise ConfigError("ImipathPolicy plays one target per agent, not on_target='restart'")
        fov = 2 * grid_config.obs_radius + 1
        if isinstance(planner, str):
            given = planner_spec(planner).given  # the spec's own values win, then are checked
            defaults = {"connectivity": 4, "fov": fov}
            built = make_planner(planner, **{k: v for k, v in defaults.items() if k not in given})
        else:
            built = planner
        if not isinstance(built, OnlinePlanner) or built.connectivity != 4:
            raise ConfigError(
                f"{getattr(built, 'name', planner)}: give an online planner at connectivity=4"
            )
        if built.fov != fov:
            raise ConfigError(
                f"{built.name}: fov {built.fov} differs from POGEMA's view {fov} "
                f"(obs_radius={grid_config.obs_radius})"
            )
        self.planner = built
        self.size = (int(grid_config.height), int(grid_config.width))
        self.seed = seed
        self._agents: dict[int, _Agent] = {}

    def act(self, observations: Sequence[Mapping[str, Any]]) -> list[int]:
        """One POGEMA action per agent from its observation."""
        others = len(observations) > 1
        actions = []
        for i, obs in enumerate(observations):
            if i not in self._agents:
                self._agents[i] = _Agent(self.planner, self.size, self.planner.fov, self.seed + i)
            actions.append(self._agents[i].act(obs, others))
        return actions

    def reset_states(self) -> None:
        """Forget every agent (call it between episodes, as with POGEMA's ``BatchAStarAgent``)."""
        self._agents = {}


def play(
    env: Any, policy: Any, *, seed: int | None = None, on_step: Callable[[], None] | None = None
) -> dict[str, float]:
    """Play one POGEMA episode with ``policy`` (``act(observations) -> actions``).

    Args:
        env: a POGEMA environment (``pogema_v0(config)``).
        policy: an :class:`ImipathPolicy`, POGEMA's ``BatchAStarAgent``, or any object with
            ``act``; its ``reset_states`` is called first when it has one.
        seed: passed to ``env.reset``.
        on_step: called after every environment step (tests, animations).

    Returns:
        POGEMA's metrics of the episode (``ISR``, ``CSR``, ``ep_length``, and with
        ``on_target='nothing'`` ``SoC`` and ``makespan``) plus ``steps`` (environment steps)
        and ``act_s`` (seconds spent in ``policy.act``, summed over the steps).
    """
    if hasattr(policy, "reset_states"):
        policy.reset_states()
    observations, _ = env.reset(seed=seed)
    act_s, steps = 0.0, 0
    while True:
        t0 = time.perf_counter()
        actions = policy.act(observations)
        act_s += time.perf_counter() - t0
        observations, _, terminated, truncated, infos = env.step(actions)
        steps += 1
        if on_step is not None:
            on_step()
        if all(terminated) or all(truncated):
            break
    metrics = {k: float(v) for k, v in infos[0].get("metrics", {}).items()}
    return {**metrics, "steps": float(steps), "act_s": act_s}


def episode_options(max_episode_steps: int) -> dict[str, Any]:
    """The ``GridConfig`` options of every episode here: POGEMA's 11x11 view
    (``obs_radius=5``), POMAPF observations, agents staying on their targets (POGEMA then
    reports SoC and makespan)."""
    return {
        "obs_radius": 5,
        "observation_type": "POMAPF",
        "on_target": "nothing",
        "max_episode_steps": max_episode_steps,
    }


def pogema_grid(grid_config: Any) -> tuple[np.ndarray, list[Cell], list[Cell]]:
    """The map and tasks POGEMA builds for ``grid_config`` (its generator, its seed), without
    its border: ``(grid (H, W) bool True = blocked, starts, targets)``, ``(row, col)`` cells."""
    built = Grid(grid_config)
    r = grid_config.obs_radius
    grid = np.asarray(built.obstacles, dtype=np.bool_)[r:-r, r:-r]

    def cells(xys: Sequence[Sequence[int]]) -> list[Cell]:
        return [(int(x) - r, int(y) - r) for x, y in xys]

    return np.ascontiguousarray(grid), cells(built.positions_xy), cells(built.finishes_xy)


def map_config(
    grid: np.ndarray, starts: Sequence[Cell], targets: Sequence[Cell], max_episode_steps: int
) -> Any:
    """A POGEMA episode on an imipath map (``(H, W)`` bool, True = blocked) with these tasks."""
    return GridConfig(
        map=np.asarray(grid, dtype=int).tolist(),
        agents_xy=[[int(r), int(c)] for r, c in starts],
        targets_xy=[[int(r), int(c)] for r, c in targets],
        **episode_options(max_episode_steps),
    )


def maze_query(size: int, rng: np.random.Generator) -> tuple[np.ndarray, Cell, Cell]:
    """A maze-like map of our ``mazes`` family (``size // 4`` maze cells per axis: corridors about
    3 cells wide) and a start and goal at least ``size`` apart (Manhattan), 4-connected."""
    from imipath.search.astar import astar

    while True:
        grid = mazes(size, rng=rng, cells=size // 4)
        free = np.argwhere(~grid)
        a, b = free[rng.choice(len(free), size=2, replace=False)]
        start, goal = (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))
        far = abs(start[0] - goal[0]) + abs(start[1] - goal[1]) >= size
        if far and astar(grid, start, goal, heuristic="manhattan", connectivity=4).found:
            return grid, start, goal


def random_suite(spec: SuiteSpec, data_dir: object) -> Suite:
    """POGEMA's random grids (density 0.3) with its own start and target, single agent:
    instance ``i`` is ``GridConfig(size=spec.size, density=0.3, seed=s_i)``, ``s_i`` the
    instance's seed (the builder of the ``pogema-random*`` suites)."""
    from imipath.evaluation.builders import make_suite

    del data_dir
    instances = []
    for i in range(SUITE_SIZE):
        _, seed = spec.instance_seeds(i)
        config = GridConfig(size=spec.size, density=0.3, seed=seed, **episode_options(64))
        grid, (start,), (goal,) = pogema_grid(config)
        instances.append(
            SuiteInstance(index=i, grid=grid, start=start, goal=goal, seed=seed, family="random")
        )
    return make_suite(spec, instances, {"source": "pogema 1.4.0 random grids, density 0.3"})


def maze_suite(spec: SuiteSpec, data_dir: object) -> Suite:
    """:func:`maze_query` maps, instance ``i`` from its own seed (the builder of the
    ``pogema-maze*`` suites, the maze-like episodes of the side-by-side benchmark)."""
    from imipath.evaluation.builders import make_suite

    del data_dir
    instances = []
    for i in range(SUITE_SIZE):
        draw, seed = spec.instance_seeds(i)
        grid, start, goal = maze_query(spec.size, np.random.default_rng(draw))
        instances.append(
            SuiteInstance(index=i, grid=grid, start=start, goal=goal, seed=seed, family="mazes")
        )
    return make_suite(spec, instances, {"source": "imipath mazes, size // 4 cells per axis"})


__all__ = [
    "BLOCKED_PATIENCE",
    "POGEMA_ACTIONS",
    "STAY",
    "ImipathPolicy",
    "episode_options",
    "map_config",
    "maze_query",
    "maze_suite",
    "play",
    "pogema_action",
    "pogema_grid",
    "random_suite",
]
