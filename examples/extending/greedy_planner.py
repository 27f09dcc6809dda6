"""Weighted A*_Local: A* inside the window with f = g + weight * h (octile h), one move per step.

weight = 1 is A* inside the window; a large weight makes it greedy best-first toward g_local.
"""

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from imipath.errors import ConfigError
from imipath.grid.core import Cell
from imipath.planners.engine.online import (
    LocalContext,
    LocalDecision,
    OnlinePlanner,
    first_move_decision,
)
from imipath.search.astar import astar


class GreedyStep:
    """The per-step decision (a ``LocalPlanner``): it sees the window, never the map."""

    def __init__(self, weight: float) -> None:
        self.weight = weight

    def reset(
        self, shape: tuple[int, int], start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> None:
        """No state between steps."""

    def decide(self, ctx: LocalContext) -> LocalDecision:
        """Search the window from the agent (its centre) to g_local; take the first move."""
        src, dst = ctx.center, ctx.to_window(ctx.g_local)
        if src == dst:  # the agent is the reachable cell closest to the goal cue: stuck
            return LocalDecision(move=None)
        found = astar(ctx.window, src, dst, weight=self.weight, corner_cutting=ctx.corner_cutting)
        return first_move_decision(ctx, found.found, found.path, found.explored)


@dataclass(frozen=True, kw_only=True)
class GreedyLocal(OnlinePlanner):
    """fov, memory, max_steps, corner_cutting come from OnlinePlanner; weight >= 1 on h."""

    weight: float = 5.0

    registry_name: ClassVar[str] = "greedy_local"

    def __post_init__(self) -> None:
        super().__post_init__()
        if not isinstance(self.weight, int | float) or not 1 <= self.weight < float("inf"):
            raise ConfigError(f"weight must be a number >= 1, got {self.weight!r}")

    def make_local(self) -> GreedyStep:
        """A fresh per-step decision maker for one episode."""
        return GreedyStep(float(self.weight))
