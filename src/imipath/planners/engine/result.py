"""The one result type every planner returns (global searches and online episodes alike)."""

from __future__ import annotations

import enum
import warnings
from dataclasses import dataclass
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


EXPANSIONS_RENAMED = "`expansions` is now called `explored` (the paper's explored nodes)"


class ExploredAlias:
    """The attribute ``expansions``, the old name of ``explored``, kept for one release (0.2)
    with a :class:`DeprecationWarning`."""

    explored: int

    @property
    def expansions(self) -> int:
        """Deprecated: read :attr:`explored`."""
        warnings.warn(EXPANSIONS_RENAMED, DeprecationWarning, stacklevel=2)
        return self.explored


@dataclass(frozen=True, init=False)
class PlanResult(ExploredAlias):
    """The outcome of one query.

    Attributes:
        status: how it ended.
        path: cells ``(row, col)`` from the start; for online planners the executed trajectory.
        length: sum of step costs along ``path`` (1 straight, sqrt(2) diagonal).
        explored: the explored nodes: node expansions (pops that are expanded), summed over
            every replan. ``expansions=``, its old name, is still accepted (deprecated).
        steps: moves executed (``len(path) - 1``).
        replans: local searches run (0 for a global search).
        time_s: wall time of the query in seconds (network inference included).
        planner: the planner's registry name.
        info: planner-specific extras (JSON-serialisable).
    """

    status: Status
    path: tuple[Cell, ...]
    length: float
    explored: int
    steps: int
    time_s: float
    planner: str
    replans: int
    info: dict[str, Any]

    def __init__(
        self,
        *,
        status: Status,
        path: tuple[Cell, ...],
        length: float,
        steps: int,
        time_s: float,
        planner: str,
        explored: int | None = None,
        replans: int = 0,
        info: dict[str, Any] | None = None,
        expansions: int | None = None,
    ) -> None:
        if expansions is not None:
            warnings.warn(EXPANSIONS_RENAMED, DeprecationWarning, stacklevel=2)
            explored = expansions if explored is None else explored
        if explored is None:
            raise TypeError("PlanResult() needs explored=, the number of explored nodes")
        values = dict(status=status, path=path, length=length, explored=explored, steps=steps)
        values.update(
            time_s=time_s, planner=planner, replans=replans, info={} if info is None else info
        )
        for name, value in values.items():
            object.__setattr__(self, name, value)

    @property
    def solved(self) -> bool:
        """True when the goal was reached."""
        return self.status is Status.SOLVED

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (the CLI's ``--json`` output)."""
        return {
            "status": self.status.value,
            "path": [[r, c] for r, c in self.path],
            "length": self.length,
            "explored": self.explored,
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
    "ExploredAlias",
    "PlanResult",
    "Status",
    "gave_up",
]
