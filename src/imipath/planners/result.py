"""The one result type every planner returns (global searches and online episodes alike)."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from imipath.grid.core import Cell


class Status(enum.StrEnum):
    """How a planning query ended."""

    SOLVED = "solved"
    """The goal was reached."""
    NO_PATH = "no_path"
    """No path joins the start and the goal: a complete search proved it, or an agent that
    gave up stood in another component of the true map than the goal."""
    STALLED = "stalled"
    """The planner's rule left it without a move although a path to the goal exists (the
    paper's ImiPath_A*_Local, with no recovery, stalls so on some solvable maps)."""
    MAX_STEPS = "max_steps"
    """The step budget ran out before the goal (a truncation, not a proof)."""
    COLLISION = "collision"
    """The agent moved into an obstacle (possible only in dynamic scenes or with bad policies)."""


@dataclass(frozen=True, kw_only=True)
class PlanResult:
    """The outcome of one query.

    Attributes:
        status: how it ended.
        path: cells ``(row, col)`` from the start; for online planners the executed trajectory.
        length: sum of step costs along ``path`` (1 straight, sqrt(2) diagonal).
        expansions: node expansions (pops that are expanded), summed over every replan.
        steps: moves executed (``len(path) - 1``).
        replans: local searches run (0 for a global search).
        time_s: wall time of the query in seconds (network inference included).
        planner: the planner's registry name.
        info: planner-specific extras (JSON-serialisable).
    """

    status: Status
    path: tuple[Cell, ...]
    length: float
    expansions: int
    steps: int
    time_s: float
    planner: str
    replans: int = 0
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def solved(self) -> bool:
        """True when the goal was reached."""
        return self.status is Status.SOLVED

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (the CLI's ``--json`` output; ``explored`` holds
        :attr:`expansions`, the explored nodes)."""
        return {
            "status": self.status.value,
            "path": [[r, c] for r, c in self.path],
            "length": self.length,
            "explored": self.expansions,
            "steps": self.steps,
            "replans": self.replans,
            "time_s": self.time_s,
            "planner": self.planner,
            "info": self.info,
        }


def gave_up(grid: np.ndarray, cell: Cell, goal: Cell) -> Status:
    """The status of a planner that gave up at ``cell``: ``NO_PATH`` when no path joins it to
    ``goal`` on the true map ``grid``, else ``STALLED``.

    Judged by the evaluator after the planner has given up: the planner never sees ``grid``.
    """
    from imipath.grid.sampling import connected_components

    labels = connected_components(grid)
    return Status.STALLED if labels[cell] == labels[goal] else Status.NO_PATH


__all__ = [
    "PlanResult",
    "Status",
    "gave_up",
]
