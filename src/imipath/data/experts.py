"""Expert planners that produce demonstrations on the full map.

An expert reads the whole true map and returns one trajectory ``p_0..p_n`` (start to goal).
:data:`EXPERTS` is a :class:`~imipath.registry.Registry` like the planners': an entry point is a
class or ``"package.module:Name"`` (imported on first use), experts are made from specs
(``pfaco@budget=light``), and other packages add experts with ``EXPERTS.register`` or through the
``imipath.experts`` entry-point group. Each expert takes ``corner_cutting`` as a keyword.

Experts are deterministic given their ``rng`` (A* ignores it).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from imipath.errors import ConfigError
from imipath.grid.core import Cell, validate_grid, validate_query
from imipath.options import option, validate
from imipath.registry import Registry, parse_spec, registered_name
from imipath.search.colony_rules import VARIANTS


@runtime_checkable
class Expert(Protocol):
    """A planner on the full map that demonstrates one path per query."""

    @property
    def name(self) -> str:
        """The registry name."""
        ...

    def trajectory(
        self, grid: np.ndarray, start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> list[Cell] | None:
        """The expert's path from ``start`` to ``goal``.

        Args:
            grid: ``(H, W)`` bool, True = blocked, C-contiguous.
            start: free cell ``(row, col)``.
            goal: free cell ``(row, col)``, different from ``start``.
            rng: the random source of stochastic experts.

        Returns:
            Cells ``p_0 = start .. p_n = goal``, each step one legal 8-connected move, or None
            when the expert found no path.
        """
        ...


@dataclass(frozen=True, kw_only=True)
class AStarExpert:
    """A*_Global (octile heuristic, optimal) as an expert.

    Attributes:
        corner_cutting: the diagonal-move rule (default False: no corner cutting).
    """

    corner_cutting: bool = False

    @property
    def name(self) -> str:
        """The spec this expert was made from (default ``"astar"``)."""
        return registered_name(self, "astar")

    def trajectory(
        self, grid: np.ndarray, start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> list[Cell] | None:
        """An optimal path by A* with the octile heuristic (``rng`` unused)."""
        from imipath.search.astar import astar

        del rng
        result = astar(grid, start, goal, corner_cutting=self.corner_cutting)
        return list(result.path) if result.found else None


@dataclass(frozen=True, kw_only=True)
class ColonyExpert:
    """An ant colony (full budget) on the full map as a demonstration expert: ``--expert pfaco``
    (the paper's), ``--expert as`` (Ant System, the weak expert of the expert-quality ablation).

    The colony is the one the planner ``pfaco_global`` runs (:func:`imipath.search.colony.
    map_colony`: the variant's own rules, the default heuristic, the full budget), so the same
    ``rng`` gives the same path.

    Attributes:
        variant: the colony, one of :data:`~imipath.search.colony_rules.VARIANTS`.
        corner_cutting: the diagonal-move rule (default False: no corner cutting).
    """

    variant: str = option("pfaco", choices=VARIANTS)
    corner_cutting: bool = False

    def __post_init__(self) -> None:
        validate(self)

    @property
    def name(self) -> str:
        """The spec this expert was made from (default: the variant)."""
        return registered_name(self, self.variant)

    def trajectory(
        self, grid: np.ndarray, start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> list[Cell] | None:
        """The colony's best path from ``start`` to ``goal`` (its evaporation drawn from ``rng``
        where the variant draws it), or None when no ant got there.

        Raises:
            MapError, QueryError: bad map or query.
        """
        from imipath.search.colony import map_colony

        arr = validate_grid(grid)
        start, goal = validate_query(arr, start, goal)
        result = map_colony(
            arr, start, goal, variant=self.variant, corner_cutting=self.corner_cutting, rng=rng
        )
        return list(result.path) if result.found else None


EXPERTS: Registry[Expert] = Registry("expert", group="imipath.experts")
"""Every expert by name."""
EXPERTS.register(
    "as", ColonyExpert, description="Ant System colony (the weak expert)", variant="as"
)
EXPERTS.register("astar", AStarExpert, description="A*_Global, optimal")
EXPERTS.register("pfaco", ColonyExpert, description="PFACO colony")


def available_experts() -> list[str]:
    """Names of the registered experts, sorted."""
    return EXPERTS.names()


def check_expert(name: object) -> str:
    """Validate an expert spec (``NAME`` or ``NAME@key=value``).

    Raises:
        ConfigError: when the name is not registered (the message lists the known experts).
    """
    if not isinstance(name, str):
        raise ConfigError(f"an expert is named by a string, got {name!r}")
    EXPERTS.entry(parse_spec(name)[0])
    return name


def make_expert(name: str, *, corner_cutting: bool = False) -> Expert:
    """Build the expert a spec names; its ``name`` is the spec.

    Raises:
        ConfigError: unknown name or option.
    """
    return EXPERTS.make(check_expert(name), corner_cutting=corner_cutting)


__all__ = [
    "EXPERTS",
    "AStarExpert",
    "ColonyExpert",
    "Expert",
    "available_experts",
    "check_expert",
    "make_expert",
]
