"""Decision priors phi(a | state) as planners see them, without importing torch.

A prior maps a batch of observations ``(B, 4, W, W)`` float32 (encoded by its own
:class:`~imipath.observe.encode.ObservationEncoder`, whose settings must match what it was trained
on) to move probabilities ``(B, 8)`` in the order of :data:`imipath.grid.moves.MOVES`.

:class:`UniformPrior` gives 1/8 everywhere (the prior-guided planners then reduce to their
classical base). The network prior (STAPNet) lives in :mod:`imipath.model.prior`; obtain either
through :func:`resolve_prior`, which imports torch only when a network is asked for.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from imipath.grid.moves import NUM_MOVES
from imipath.observe.encode import ObservationEncoder

DEFAULT_MODEL = "default"
"""Name of the model shipped inside the package (the default of every learned planner)."""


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


@dataclass(frozen=True)
class UniformPrior:
    """phi = 1/8 for every move: no preference."""

    encoder: ObservationEncoder = field(default_factory=ObservationEncoder)

    def probs(self, obs: np.ndarray) -> np.ndarray:
        """``(B, 8)`` array of 1/8."""
        return np.full((obs.shape[0], NUM_MOVES), 1.0 / NUM_MOVES, dtype=np.float32)


def resolve_prior(model: str | None = None) -> Prior:
    """The prior named by ``model``; a network is loaded once per process and then shared.

    Args:
        model: ``"uniform"``; ``None`` or ``"default"`` for the model shipped with the package; or
            the path of a checkpoint file (``.safetensors``).

    Raises:
        CheckpointError: the checkpoint is missing, corrupt or does not match the encoding.
    """
    if model == "uniform":
        return UniformPrior()
    return _network_prior(DEFAULT_MODEL if model is None else model)


@functools.lru_cache(maxsize=8)
def _network_prior(model: str) -> Prior:
    """Load a network prior (a failed load raises and is not cached)."""
    from imipath.model.prior import NetworkPrior

    return NetworkPrior.load(model)
