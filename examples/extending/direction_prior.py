"""A goal-direction prior: phi(a) proportional to exp(kappa * cos(angle(move a, goal cue))).

A decision prior maps observations (B, 4, W, W) float32 to move probabilities (B, 8) in the order
of imipath.grid.moves.MOVES; this one reads only the goal-cue channel M_G.
"""

from dataclasses import dataclass

import numpy as np

from imipath.errors import ConfigError
from imipath.grid.moves import MOVES
from imipath.observe.encode import CH_GOAL, ObservationEncoder

UNIT_MOVES = MOVES / np.linalg.norm(MOVES, axis=1, keepdims=True)  # (8, 2) unit (drow, dcol)


@dataclass(frozen=True)
class GoalDirectionPrior:
    """fov: the window the observations have; kappa >= 0: how sharply phi points at the cue."""

    fov: int = 11
    kappa: float = 2.0

    def __post_init__(self) -> None:
        if not isinstance(self.kappa, int | float) or not 0 <= self.kappa < float("inf"):
            raise ConfigError(f"kappa must be a number >= 0, got {self.kappa!r}")

    @property
    def encoder(self) -> ObservationEncoder:
        """The observations this prior reads (the planner checks that its fov matches)."""
        return ObservationEncoder(fov=self.fov)

    def probs(self, obs: np.ndarray) -> np.ndarray:
        """(B, 8) float32, rows summing to 1; uniform where the cue is the agent's own cell."""
        b, _, w, _ = obs.shape
        cue = np.stack(np.divmod(obs[:, CH_GOAL].reshape(b, -1).argmax(axis=1), w), axis=1)
        offset = cue - (w - 1) // 2  # (B, 2) goal cue relative to the agent, cells
        direction = offset / np.maximum(np.linalg.norm(offset, axis=1, keepdims=True), 1.0)
        z = np.exp(self.kappa * direction @ UNIT_MOVES.T)  # (B, 8)
        return (z / z.sum(axis=1, keepdims=True)).astype(np.float32)
