"""STAPNet alone as an online planner: closed-loop argmax of phi (registry ``stapnet``).

At every step the agent encodes its observation (the ``fov x fov`` window it sees, its start and
goal cues and its own trajectory) with the prior's encoder, asks the network for phi and
executes the most probable move among those legal now (moves into blocked or off-map cells, and
forbidden corner cuts, are masked). There is no search: each decision evaluates one node, so an
episode's ``explored`` equals its number of decisions. Time includes the network inference.

When the planner's ``fov`` differs from the network's, the network still gets its own window
size, cropped from what the agent knows (``Knowledge.belief``: unknown cells free, outside the map
blocked), so the planner never uses a cell it has not observed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from imipath.errors import ConfigError
from imipath.grid.core import Cell, move_allowed
from imipath.grid.moves import MOVES, NUM_MOVES
from imipath.observe.window import crop_window
from imipath.planners.engine.online import (
    LocalContext,
    LocalDecision,
    LocalPlanner,
    OnlinePlanner,
    run_episode,
)
from imipath.planners.engine.result import PlanResult
from imipath.prior import Prior, model_label, resolve


class STAPNetLocalPlanner:
    """The per-step decision of the ``stapnet`` planner (a ``LocalPlanner``).

    Args:
        prior: the decision prior (its encoder builds the observations).
        record: when given, every encoded observation ``(4, W, W)`` is appended to it (the DAgger
            rollouts label exactly the states the planner saw).
    """

    def __init__(self, prior: Prior, *, record: list[np.ndarray] | None = None) -> None:
        self.prior = prior
        self.encoder = prior.encoder
        self.record = record
        fov = self.encoder.fov
        self._obs = np.zeros((1, 4, fov, fov), dtype=np.float32)
        self._traj = np.zeros((64, 2), dtype=np.int64)
        self._n = 0
        self._start: Cell = (0, 0)
        self._goal: Cell = (0, 0)

    def reset(
        self, shape: tuple[int, int], start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> None:
        """Forget the previous episode's trajectory (the planner is deterministic)."""
        del shape, rng
        self._n = 0
        self._start, self._goal = start, goal

    def _trajectory(self, ctx: LocalContext) -> np.ndarray:
        """``p_0..p_t`` as an int64 array, grown by one cell per step."""
        t = len(ctx.trajectory)
        if t != self._n + 1:  # not the step after the last one: rebuild
            self._n = 0
            if self._traj.shape[0] < t:
                self._traj = np.zeros((2 * t, 2), dtype=np.int64)
            self._traj[:t] = np.asarray(ctx.trajectory, dtype=np.int64).reshape(t, 2)
        else:
            if self._traj.shape[0] < t:
                grown = np.zeros((2 * t, 2), dtype=np.int64)
                grown[: self._n] = self._traj[: self._n]
                self._traj = grown
            self._traj[t - 1] = ctx.position
        self._n = t
        return self._traj[:t]

    def decide(self, ctx: LocalContext) -> LocalDecision:
        """Argmax of phi over the moves legal from the agent's cell."""
        fov = self.encoder.fov
        window = (
            ctx.window if fov == ctx.fov else crop_window(ctx.knowledge.belief, ctx.position, fov)
        )
        obs = self.encoder.encode(
            window, ctx.position, ctx.start, ctx.goal, self._trajectory(ctx), out=self._obs[0]
        )
        if self.record is not None:
            self.record.append(obs.copy())
        phi = self.prior.probs(self._obs)[0]
        center = ctx.center
        legal = np.array(
            [
                move_allowed(ctx.window, center, k, corner_cutting=ctx.corner_cutting)
                for k in range(NUM_MOVES)
            ]
        )
        if not legal.any():
            return LocalDecision(move=None, explored=1)
        move = int(np.argmax(np.where(legal, phi[:NUM_MOVES], -np.inf)))
        nxt = (ctx.position[0] + int(MOVES[move, 0]), ctx.position[1] + int(MOVES[move, 1]))
        return LocalDecision(move=move, explored=1, plan=(ctx.position, nxt))


@dataclass(frozen=True, kw_only=True)
class STAPNetPlanner(OnlinePlanner):
    """STAPNet alone, closed loop, under the ``fov x fov`` view (registry name ``stapnet``).

    The network is loaded once, when the planner is built (a bad checkpoint fails here with a
    :class:`~imipath.errors.CheckpointError`), and reused by every episode; a copy sent to a
    worker process reloads it there once.

    Attributes:
        fov: window size the agent sees, odd, >= 3 (the paper: 11).
        memory: knowledge mode, ``"none"`` (the paper, and what the shipped model was trained
            and DAgger-corrected under) or ``"seen"``.
        max_steps: move budget per episode; ``None`` = ``H * W``.
        corner_cutting: allow diagonal moves past one blocked corner (default off).
        model: ``None`` or ``"default"`` for the shipped model, a checkpoint path, or a
            :class:`~imipath.prior.Prior` object (used as is).
    """

    model: str | Prior | None = None

    registry_name: ClassVar[str] = "stapnet"

    def __post_init__(self) -> None:
        super().__post_init__()
        self.prior()

    def prior(self) -> Prior:
        """The decision prior, loaded on first use and cached on this object."""
        cached = self.__dict__.get("_prior")
        if cached is None:
            if self.model is None or isinstance(self.model, str):
                cached = resolve(self.model)
            elif isinstance(self.model, Prior):
                cached = self.model
            else:
                raise ConfigError(
                    f"model must be None, 'default', a checkpoint path or a Prior; "
                    f"got {self.model!r}"
                )
            object.__setattr__(self, "_prior", cached)
        return cached

    def options(self) -> dict[str, Any]:
        """Options as a JSON-ready dict, the model by name (:func:`model_label`)."""
        return {**super().options(), "model": model_label(self.model)}

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state.pop("_prior", None)  # reloaded in the receiving process
        return state

    def make_local(self) -> LocalPlanner:
        """A fresh per-episode decision maker sharing the cached network."""
        return STAPNetLocalPlanner(self.prior())


def learner_episode(
    prior: Prior,
    grid: np.ndarray,
    start: Cell,
    goal: Cell,
    *,
    memory: str = "none",
    max_steps: int | None = None,
    corner_cutting: bool = False,
    record: list[np.ndarray] | None = None,
) -> PlanResult:
    """One episode of the ``stapnet`` decision rule under the prior's own view (``fov`` of its
    encoder): what training runs in closed loop (DAgger rollouts, closed-loop validation; a
    :data:`~imipath.training.episodes.LearnerEpisode`).

    Args:
        prior: the learner.
        grid: ``(H, W)`` bool, True = blocked.
        start: the start cell.
        goal: the goal cell.
        memory: the knowledge mode of :func:`~imipath.planners.engine.online.run_episode`.
        max_steps: move budget (``None``: the loop's default).
        corner_cutting: the diagonal-move rule.
        record: when given, every encoded observation ``(4, W, W)`` is appended to it.
    """
    return run_episode(
        grid,
        start,
        goal,
        STAPNetLocalPlanner(prior, record=record),
        name="stapnet",
        fov=prior.encoder.fov,
        memory=memory,
        max_steps=max_steps,
        corner_cutting=corner_cutting,
    )


__all__ = ["STAPNetLocalPlanner", "STAPNetPlanner", "learner_episode"]
