"""Expert planners that produce demonstrations on the full map.

An expert reads the whole true map and returns one trajectory ``p_0..p_n`` (start to goal). The
registry maps a name to a factory, imported lazily, so adding PFACO later is one line in
:data:`EXPERTS`:

    "pfaco": ("imipath.data.experts_pfaco", "PFACOExpert"),

Experts are deterministic given their ``rng`` (A* ignores it).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from imipath.errors import ConfigError
from imipath.grid.core import Cell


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
        """The registry name."""
        return "astar"

    def trajectory(
        self, grid: np.ndarray, start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> list[Cell] | None:
        """An optimal path by A* with the octile heuristic (``rng`` unused)."""
        from imipath.planners.astar import astar

        del rng
        result = astar(grid, start, goal, corner_cutting=self.corner_cutting)
        return list(result.path) if result.found else None


@dataclass(frozen=True, kw_only=True)
class ASExpert:
    """Ant System (full budget, the supplement's parameters, evaporation drawn from ``rng``) on
    the full map as an expert: the weak expert of the expert-quality ablation.

    Attributes:
        corner_cutting: the diagonal-move rule (default False: no corner cutting).
    """

    corner_cutting: bool = False

    @property
    def name(self) -> str:
        """The registry name."""
        return "as"

    def trajectory(
        self, grid: np.ndarray, start: Cell, goal: Cell, *, rng: np.random.Generator
    ) -> list[Cell] | None:
        """The colony's best path from ``start`` to ``goal``, or None when no ant got there."""
        from imipath.planners.aco.planners import ACOGlobal

        result = ACOGlobal(variant="as", corner_cutting=self.corner_cutting).plan(
            grid, start, goal, rng=rng
        )
        return list(result.path) if result.solved else None


EXPERTS: dict[str, tuple[str, str]] = {
    "as": ("imipath.data.experts", "ASExpert"),
    "astar": ("imipath.data.experts", "AStarExpert"),
    "pfaco": ("imipath.planners.aco.planners", "PFACOExpert"),
}
"""Expert name -> (module, class); each class takes ``corner_cutting`` as a keyword."""


def available_experts() -> list[str]:
    """Names of the registered experts, sorted."""
    return sorted(EXPERTS)


def check_expert(name: object) -> str:
    """Validate an expert name.

    Raises:
        ConfigError: when ``name`` is not registered (the message lists the known experts).
    """
    if not isinstance(name, str) or name not in EXPERTS:
        raise ConfigError(
            f"unknown expert {name!r}; available experts: {', '.join(available_experts())}"
        )
    return name


def make_expert(name: str, *, corner_cutting: bool = False) -> Expert:
    """Build the expert registered as ``name``.

    Raises:
        ConfigError: unknown name.
    """
    module, cls = EXPERTS[check_expert(name)]
    expert: Expert = getattr(importlib.import_module(module), cls)(corner_cutting=corner_cutting)
    return expert


__all__ = [
    "EXPERTS",
    "ASExpert",
    "AStarExpert",
    "Expert",
    "available_experts",
    "check_expert",
    "make_expert",
]
