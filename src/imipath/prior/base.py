"""Decision priors as planners see them: the protocols and the uniform priors, without torch.

A move prior maps a batch of observations ``(B, 4, W, W)`` float32 (encoded by its own
:class:`~imipath.observe.encode.ObservationEncoder`, whose settings must match what it was trained
on) to move probabilities ``(B, 8)`` in the order of :data:`imipath.grid.moves.MOVES`. An action
prior (dynamic scenes) gives ``(B, 9)``: the eight moves, then STOP. A guidance map (TransPath)
gives one value per cell of a whole map, ``(H, W)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from imipath.grid.core import Cell
from imipath.grid.moves import NUM_MOVES
from imipath.observe.encode import ObservationEncoder
from imipath.search.spacetime import ACTIONS


@runtime_checkable
class Prior(Protocol):
    """A decision prior: observations in, move probabilities out."""

    @property
    def encoder(self) -> ObservationEncoder:
        """The encoder whose observations this prior expects (fov, gamma, projection)."""
        ...

    def probs(self, obs: np.ndarray) -> np.ndarray:
        """Move probabilities ``(B, 8)`` float32, rows summing to 1, for ``(B, 4, W, W)`` input."""
        ...


@runtime_checkable
class ActionPrior(Protocol):
    """Observations in, probabilities over the nine actions out."""

    @property
    def encoder(self) -> ObservationEncoder:
        """The encoder whose observations this prior expects."""
        ...

    def action_probs(self, obs: np.ndarray) -> np.ndarray:
        """``(B, 9)`` float32, rows summing to 1, for ``(B, 4, W, W)`` observations."""
        ...


@runtime_checkable
class Guidance(Protocol):
    """A per-cell guidance map for one query: the CF or the PPM."""

    @property
    def kind(self) -> str:
        """``"cf"`` or ``"ppm"``."""
        ...

    def predict(self, grid: np.ndarray, start: Cell, goal: Cell) -> np.ndarray:
        """The map ``(H, W)`` float32 for the query on ``grid`` ``(H, W)`` bool (True = blocked)."""
        ...


@dataclass(frozen=True)
class UniformPrior:
    """phi = 1/8 for every move: no preference."""

    encoder: ObservationEncoder = field(default_factory=ObservationEncoder)

    def probs(self, obs: np.ndarray) -> np.ndarray:
        """``(B, 8)`` array of 1/8."""
        return np.full((obs.shape[0], NUM_MOVES), 1.0 / NUM_MOVES, dtype=np.float32)


@dataclass(frozen=True)
class UniformActionPrior:
    """phi = 1/9 for every action (the learned term is then one constant)."""

    encoder: ObservationEncoder = field(default_factory=ObservationEncoder)

    def action_probs(self, obs: np.ndarray) -> np.ndarray:
        """``(B, 9)`` array of 1/9."""
        return np.full((obs.shape[0], ACTIONS), 1.0 / ACTIONS, dtype=np.float32)
