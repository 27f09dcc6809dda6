"""The options of every planner under the view, and the base of the static online planners."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from imipath.errors import ConfigError
from imipath.grid.core import CONNECTIVITIES, Cell
from imipath.observe.window import MEMORY_MODES, Knowledge, check_fov
from imipath.options import option, validate
from imipath.planners.engine.online.context import LocalPlanner
from imipath.planners.engine.online.loop import run_episode
from imipath.planners.engine.result import PlanResult
from imipath.registry import Registered

FOUR_CONNECTED: tuple[str, ...] = (
    "astar_global",
    "astar_local",
    "astar_replan",
    "dstar_lite",
    "imipath_astar_local_plus@prior=occupancy",
    "pfaco and the other classical colonies",
)
"""The planners that run at ``connectivity=4`` (named in the refusal of the others)."""


@dataclass(frozen=True, kw_only=True)
class ViewOptions(Registered):
    """The options of every planner under the ``fov x fov`` view, static or dynamic scenes.

    Attributes:
        fov: window size, odd, 3..2047 (the paper: 11).
        memory: knowledge mode, ``"none"`` (the paper: current window + own trajectory) or
            ``"seen"`` (every cell ever seen; unknown = free).
        max_steps: step budget per episode; ``None`` = ``H * W``.
    """

    fov: int = 11
    memory: str = option("none", choices=MEMORY_MODES)
    max_steps: int | None = option(None, ge=0)

    registry_name: ClassVar[str] = "online"
    episode_keys: ClassVar[tuple[str, ...]] = ("fov", "memory", "max_steps")
    """The options an episode of this planner runs under (:meth:`episode_options`)."""

    def __post_init__(self) -> None:
        validate(self)
        check_fov(self.fov)

    def episode_options(self) -> dict[str, Any]:
        """The keywords of :data:`episode_keys` with this planner's values: what its episodes
        pass to :func:`run_episode` (or a dynamic episode) and to an ``Episode``."""
        return {k: getattr(self, k) for k in self.episode_keys}

    def options(self) -> dict[str, Any]:
        """This planner's options as a JSON-ready dict (recorded in ``PlanResult.info``)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


@dataclass(frozen=True, kw_only=True)
class OnlinePlanner(ViewOptions):
    """Base of every registered planner under partial observability.

    Subclasses add their own option fields, set :attr:`registry_name`, and implement
    :meth:`make_local`; :meth:`plan` runs :func:`run_episode` with a fresh local planner. A
    subclass whose decisions hold at 4-connectivity lists 4 in :attr:`connectivities`; the others
    (move priors with 8 outputs, colonies over 8 moves) refuse ``connectivity=4``.

    Attributes:
        corner_cutting: allow diagonal moves past one blocked corner (default off).
        connectivity: the world's moves, 8 (default) or 4 (straight moves only, POGEMA's world).

    Raises:
        ConfigError: ``connectivity=4`` for a planner that cannot run there.
    """

    corner_cutting: bool = False
    connectivity: int = option(8, choices=CONNECTIVITIES)

    connectivities: ClassVar[tuple[int, ...]] = (8,)
    """The connectivities this planner runs at."""
    episode_keys: ClassVar[tuple[str, ...]] = (
        *ViewOptions.episode_keys,
        "corner_cutting",
        "connectivity",
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.runs_at(self.connectivity):
            raise ConfigError(
                f"{self.name} runs at connectivity=8 only (its decision rule or move "
                f"prior has 8 moves); at connectivity=4 use one of: {', '.join(FOUR_CONNECTED)}"
            )

    def runs_at(self, connectivity: int) -> bool:
        """Whether this planner, with its options, runs at ``connectivity``."""
        return connectivity in self.connectivities

    def make_local(self) -> LocalPlanner:
        """A fresh local planner for one episode."""
        raise NotImplementedError

    def plan(
        self, grid: np.ndarray, start: Cell, goal: Cell, *, rng: np.random.Generator | None = None
    ) -> PlanResult:
        """Run one episode from ``start`` to ``goal`` under the view (see :func:`run_episode`)."""
        return self.run_local(self.make_local(), grid, start, goal, rng=rng)

    def run_local(
        self,
        local: LocalPlanner,
        grid: np.ndarray,
        start: Cell,
        goal: Cell,
        *,
        rng: np.random.Generator | None = None,
    ) -> PlanResult:
        """:func:`run_episode` with ``local`` and this planner's options (name, view, budget).

        For subclasses that read the local planner's state after the episode.
        """
        return run_episode(
            grid,
            start,
            goal,
            local,
            name=self.name,
            rng=rng,
            info={"options": self.options()},
            **self.episode_options(),
        )


def require_seen(knowledge: Knowledge, name: str) -> None:
    """Refuse a knowledge that forgets cells: ``name`` plans on a persistent belief.

    Raises:
        ConfigError: when ``knowledge.memory`` is not ``"seen"``.
    """
    if knowledge.memory != "seen":
        raise ConfigError(
            f"{name} needs memory='seen' (a persistent belief), got {knowledge.memory!r}"
        )


@dataclass(frozen=True, kw_only=True)
class SeenMapPlanner(OnlinePlanner):
    """Base of the online planners that plan on the belief of every cell ever seen (unknown =
    free): their ``memory`` is always ``"seen"``; a search on the belief runs at 4 or 8
    connectivity.

    Attributes:
        fov: window size, odd, 3..2047 (the paper's view: 11).
        memory: always ``"seen"`` (the belief of every cell ever seen, unknown = free).
        max_steps: move budget per episode; ``None`` = ``H * W``.
        corner_cutting: allow diagonal moves past one blocked corner (default off).

    Raises:
        ConfigError: for a bad ``fov`` or ``max_steps``, or ``memory`` other than ``"seen"``.
    """

    memory: str = "seen"

    connectivities: ClassVar[tuple[int, ...]] = (4, 8)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.memory != "seen":
            raise ConfigError(
                f"{self.registry_name} always uses memory='seen' (a persistent belief), got "
                f"{self.memory!r}"
            )
