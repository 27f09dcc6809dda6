"""``imipath/GridNav-v0``: one agent on an occupancy grid under the ``fov x fov`` view.

The environment is the closed loop of the online planners (spec §7) for learning agents:

- **Observation**: the 4-channel encoding of :mod:`imipath.observe.encode`, ``Box`` float32
  ``(4, fov, fov)``: start cue, obstacles of the current window (outside the map blocked), goal
  cue, decayed visit history. Channels 0-2 lie in ``[0, 1]``, the history in
  ``[0, 1 / (1 - gamma)]``. It is exactly what STAPNet takes (the shipped model: fov 11,
  gamma 0.9, polar projection, the defaults).
- **Actions**: ``Discrete(8)``, the moves of :data:`~imipath.grid.moves.MOVES` (``0 N .. 7 NW``);
  ``Discrete(9)`` with ``allow_stop=True``, where action 8 is STOP (stay). With
  ``connectivity=4`` (a 4-connected world, as POGEMA's) the indices stay and the diagonal moves
  are always illegal. ``info["action_mask"]`` marks the actions legal now (int8, 1 = legal);
  :meth:`~GridNavEnv.action_masks` returns the same as bools, the method sb3-contrib's
  ``MaskablePPO`` calls.
- **Reward**: each legal move costs ``step_cost`` times its length (1 straight, sqrt 2
  diagonal); STOP costs ``step_cost``; an illegal move (into a blocked or off-map cell, or a
  forbidden corner cut) costs ``collision_penalty`` and leaves the agent where it is; reaching
  the goal adds ``goal_reward``.
- **End**: ``terminated`` when the agent stands on the goal; ``truncated`` when ``max_steps``
  actions were taken (default ``H * W``). A ``step`` after either, or before the first
  ``reset``, raises :class:`~imipath.errors.EpisodeError`; an action that is not an integer
  (``None``, ``3.5``, ``"1"``, ``True``) or out of range raises a ``ConfigError``.

``reset(seed=..., options=...)`` draws a fresh instance from ``np_random`` (a map of ``family``,
or of one of the MP-dataset families drawn uniformly, ``size x size``, with a solvable query),
or takes ``options={"grid": ..., "start": (r, c), "goal": (r, c)}``, or a benchmark suite
instance ``options={"suite": "small", "index": 3}``. ``render()`` returns an ``rgb_array``.
"""

from __future__ import annotations

import math
from typing import Any, SupportsFloat

import numpy as np

from imipath.errors import ConfigError, EpisodeError
from imipath.extras import needs
from imipath.grid.core import (
    Cell,
    check_connectivity,
    legal_moves,
    validate_grid,
    validate_query,
)
from imipath.grid.generators import DATASET_FAMILIES, FAMILIES
from imipath.grid.moves import MOVE_COST, MOVES, NUM_MOVES, STOP
from imipath.grid.sampling import generate_instance
from imipath.observe.encode import ObservationEncoder
from imipath.observe.window import WindowView
from imipath.options import Bounds, check_value, short_repr

with needs("gym"):
    import gymnasium
    from gymnasium import spaces

COLOURS: dict[str, tuple[int, int, int]] = {
    "free": (255, 255, 255),
    "blocked": (40, 40, 40),
    "unseen_free": (205, 205, 205),
    "unseen_blocked": (110, 110, 110),
    "trajectory": (31, 119, 180),
    "agent": (214, 39, 40),
    "start": (255, 127, 14),
    "goal": (44, 160, 44),
}
"""RGB of each element of :meth:`GridNavEnv.render` (cells outside the window drawn dimmer)."""

MAX_SIZE = 512
"""Largest side of the drawn maps (a 512x512 map is drawn in about a second)."""

MAX_CELL_PX = 64
"""Largest ``cell_px`` of :meth:`GridNavEnv.render`."""

MAX_RENDER_PIXELS = 4096 * 4096
"""Most pixels of one :meth:`GridNavEnv.render` frame (48 MiB of RGB)."""


class GridNavEnv(gymnasium.Env[np.ndarray, np.int64]):
    """Navigate to a goal seeing only the ``fov x fov`` window (registered ``imipath/GridNav-v0``).

    Args:
        size: side of the drawn maps, cells, in ``11..MAX_SIZE``.
        family: map family of the drawn maps (a key of ``imipath.grid.generators.FAMILIES``);
            ``None`` draws one of the MP-dataset families per reset.
        fov: window size, odd, 3..2047.
        gamma: history decay of the observation's ``M_T`` channel, in ``(0, 1)``.
        projection: how a cue outside the window is drawn, ``"polar"`` (the paper) or ``"clamp"``.
        max_steps: actions per episode before truncation; ``None`` = ``H * W``.
        allow_stop: add action 8, STOP.
        step_cost: reward lost per unit of path length.
        goal_reward: reward on reaching the goal.
        collision_penalty: reward lost for an illegal move.
        corner_cutting: the diagonal-move rule.
        connectivity: 8 (default) or 4 (straight moves only; the diagonal actions are illegal).
        render_mode: ``None`` or ``"rgb_array"``.
        cell_px: pixels per cell side in :meth:`render`, in ``1..MAX_CELL_PX``.

    Raises:
        ConfigError: an option out of range.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 8}  # noqa: RUF012

    def __init__(
        self,
        *,
        size: int = 32,
        family: str | None = None,
        fov: int = 11,
        gamma: float = 0.9,
        projection: str = "polar",
        max_steps: int | None = None,
        allow_stop: bool = False,
        step_cost: float = 0.01,
        goal_reward: float = 1.0,
        collision_penalty: float = 0.1,
        corner_cutting: bool = False,
        connectivity: int = 8,
        render_mode: str | None = None,
        cell_px: int = 8,
    ) -> None:
        if family is not None and family not in FAMILIES:
            raise ConfigError(
                f"family must be one of {', '.join(FAMILIES)} or None; got {family!r}"
            )
        if render_mode not in (None, "rgb_array"):
            raise ConfigError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        check_value("size", size, int, Bounds(ge=11, le=MAX_SIZE))
        check_value("max_steps", max_steps, int | None, Bounds(ge=1))
        for name, value in (
            ("step_cost", step_cost),
            ("goal_reward", goal_reward),
            ("collision_penalty", collision_penalty),
        ):
            check_value(name, value, float, Bounds(ge=0))
        check_value("gamma", gamma, float, Bounds(gt=0, lt=1))
        check_value("cell_px", cell_px, int, Bounds(ge=1, le=MAX_CELL_PX))
        check_value("allow_stop", allow_stop, bool)
        check_value("corner_cutting", corner_cutting, bool)
        self.connectivity = check_connectivity(connectivity)
        self.encoder = ObservationEncoder(fov=fov, gamma=gamma, projection=projection)
        self.size, self.family, self.fov = size, family, self.encoder.fov
        self.max_steps, self.allow_stop = max_steps, bool(allow_stop)
        self.step_cost, self.goal_reward = float(step_cost), float(goal_reward)
        self.collision_penalty = float(collision_penalty)
        self.corner_cutting, self.render_mode, self.cell_px = (
            bool(corner_cutting),
            render_mode,
            cell_px,
        )
        high = np.ones((4, fov, fov), dtype=np.float32)
        high[3] = 1.0 / (1.0 - gamma)
        self.observation_space = spaces.Box(0.0, high, dtype=np.float32)
        self.num_actions = NUM_MOVES + int(self.allow_stop)
        self.action_space = spaces.Discrete(self.num_actions)
        self._suites: dict[str, Any] = {}
        self._running = False

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode (see the module docstring for ``options``).

        Raises:
            ConfigError: unknown option keys, or a suite index out of range.
            MapError, QueryError: a bad map or query in ``options``.
        """
        super().reset(seed=seed)
        grid, start, goal = self._instance(options or {})
        self.grid, self.start, self.goal = grid, start, goal
        h, w = grid.shape
        self.budget = h * w if self.max_steps is None else self.max_steps
        self.view = WindowView(grid, self.fov)
        self.position: Cell = start
        self.trajectory: list[Cell] = [start]
        self.steps = 0
        self._running = True
        return self._observe(), self._info()

    def step(
        self, action: np.int64 | int
    ) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Take one action; returns ``(obs, reward, terminated, truncated, info)``.

        ``info["collision"]`` is True when the action was an illegal move.

        Raises:
            EpisodeError: before :meth:`reset`, or after the episode ended.
            ConfigError: an action that is not an integer in ``0..num_actions - 1``.
        """
        if not self._running:
            raise EpisodeError("the episode has ended or not begun: call reset() first")
        a = self._action(action)
        self.steps += 1
        collision = False
        if a == STOP:
            reward = -self.step_cost
        elif self._legal()[a]:
            r, c = self.position
            self.position = (r + int(MOVES[a, 0]), c + int(MOVES[a, 1]))
            self.trajectory.append(self.position)
            reward = -self.step_cost * float(MOVE_COST[a])
        else:
            collision = True
            reward = -self.collision_penalty
        terminated = self.position == self.goal
        if terminated:
            reward += self.goal_reward
        truncated = not terminated and self.steps >= self.budget
        self._running = not (terminated or truncated)
        info = self._info()
        info["collision"] = collision
        return self._observe(), reward, terminated, truncated, info

    def render(self) -> np.ndarray | None:
        """``(H * cell_px, W * cell_px, 3)`` uint8: the map, the window, the trajectory, the agent.

        Cells outside the current window are drawn dimmer (the agent does not see them now).

        Raises:
            ConfigError: a frame of more than :data:`MAX_RENDER_PIXELS` pixels.
        """
        if self.render_mode != "rgb_array":
            return None
        h, w = self.grid.shape
        pixels = h * w * self.cell_px**2
        if pixels > MAX_RENDER_PIXELS:
            fit = math.isqrt(MAX_RENDER_PIXELS // (h * w))
            hint = f"use cell_px {fit} or less" if fit else "the map is too large to draw"
            raise ConfigError(
                f"a {h}x{w} map at cell_px {self.cell_px} is {pixels:,} pixels, more than "
                f"{MAX_RENDER_PIXELS:,}: {hint}"
            )
        img = np.empty((h, w, 3), dtype=np.uint8)
        seen = np.zeros((h, w), dtype=bool)
        rad = (self.fov - 1) // 2
        pr, pc = self.position
        seen[max(pr - rad, 0) : pr + rad + 1, max(pc - rad, 0) : pc + rad + 1] = True
        for key, mask in (
            ("free", seen & ~self.grid),
            ("blocked", seen & self.grid),
            ("unseen_free", ~seen & ~self.grid),
            ("unseen_blocked", ~seen & self.grid),
        ):
            img[mask] = COLOURS[key]
        for cell in self.trajectory:
            img[cell] = COLOURS["trajectory"]
        img[self.start] = COLOURS["start"]
        img[self.goal] = COLOURS["goal"]
        img[self.position] = COLOURS["agent"]
        return np.repeat(np.repeat(img, self.cell_px, axis=0), self.cell_px, axis=1)

    def _instance(self, options: dict[str, Any]) -> tuple[np.ndarray, Cell, Cell]:
        keys = set(options)
        if keys == {"grid", "start", "goal"}:
            grid = validate_grid(options["grid"]).copy()
            start, goal = validate_query(grid, options["start"], options["goal"])
            return grid, start, goal
        if keys == {"suite", "index"}:
            inst = self._suite_instance(str(options["suite"]), options["index"])
            return np.array(inst.grid, dtype=bool), inst.start, inst.goal
        if keys:
            raise ConfigError(
                "reset options must be {grid, start, goal} or {suite, index}; "
                f"got {sorted(keys)}"
            )
        rng = self.np_random
        family = self.family or DATASET_FAMILIES[int(rng.integers(len(DATASET_FAMILIES)))]
        inst = generate_instance(
            family,
            self.size,
            rng=rng,
            min_distance=self.size / 3.0,
            corner_cutting=self.corner_cutting,
        )
        return inst.grid, inst.start, inst.goal

    def action_masks(self) -> np.ndarray:
        """``(num_actions,)`` bool: the actions legal now (STOP always is); sb3-contrib's
        ``MaskablePPO`` reads it before each step."""
        return self._mask().astype(bool)

    def _suite_instance(self, name: str, index: object) -> Any:
        from imipath.evaluation.builders import load_suite

        if name not in self._suites:
            self._suites[name] = load_suite(name)
        suite = self._suites[name]
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < len(suite):
            raise ConfigError(f"suite {name!r} has instances 0..{len(suite) - 1}, got {index!r}")
        return suite.instances[index]

    def _action(self, action: object) -> int:
        """``action`` as an int, when it is an integer (a Python or numpy one, or a 0-d array)."""
        value = action.item() if isinstance(action, np.ndarray) and action.ndim == 0 else action
        if (
            isinstance(value, bool | np.bool_)
            or not isinstance(value, int | np.integer)
            or not 0 <= value < self.num_actions
        ):
            raise ConfigError(
                f"action must be an integer in 0..{self.num_actions - 1}, got {short_repr(action)}"
            )
        return int(value)

    def _legal(self) -> np.ndarray:
        return legal_moves(
            self.grid,
            self.position,
            corner_cutting=self.corner_cutting,
            connectivity=self.connectivity,
        )

    def _observe(self) -> np.ndarray:
        window = self.view.crop(self.position)
        return self.encoder.encode(window, self.position, self.start, self.goal, self.trajectory)

    def _mask(self) -> np.ndarray:
        mask = np.ones(self.num_actions, dtype=np.int8)
        mask[:NUM_MOVES] = self._legal()
        return mask

    def _info(self) -> dict[str, Any]:
        return {
            "position": self.position,
            "goal": self.goal,
            "steps": self.steps,
            "action_mask": self._mask(),
        }


__all__ = ["COLOURS", "MAX_CELL_PX", "MAX_RENDER_PIXELS", "MAX_SIZE", "GridNavEnv"]
