"""Action priors phi(a | state) over the nine actions of dynamic scenes (moves, then STOP).

An action prior maps observations ``(B, 4, W, W)`` float32 (``M_O`` holds the static window with
the seen obstacles' current cells blocked) to probabilities ``(B, 9)`` in the order of
:data:`~imipath.grid.moves.MOVES` followed by STOP. ``"uniform"`` gives 1/9 everywhere; any other
name or path goes to :data:`ACTION_LOADER` (``"imipath.model.dynamic:load_action_prior"``: the
shipped ``dynamic`` model through ONNX Runtime, a checkpoint through torch), named as a string so
this package never imports :mod:`imipath.model`.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from imipath.errors import ConfigError
from imipath.observe.encode import ObservationEncoder
from imipath.planners.dynamic.spacetime import ACTIONS
from imipath.registry import Entry

DYNAMIC_MODEL = "dynamic"
"""Name of the shipped 9-action model (the default of the learned dynamic planners)."""

ACTION_LOADER = Entry(
    "action_network",
    "imipath.model.dynamic:load_action_prior",
    description="a shipped 9-action model by name, or a model file (.onnx, .safetensors)",
)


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


@dataclass(frozen=True)
class UniformActionPrior:
    """phi = 1/9 for every action (the learned term is then one constant)."""

    encoder: ObservationEncoder = field(default_factory=ObservationEncoder)

    def action_probs(self, obs: np.ndarray) -> np.ndarray:
        """``(B, 9)`` array of 1/9."""
        return np.full((obs.shape[0], ACTIONS), 1.0 / ACTIONS, dtype=np.float32)


def resolve_action_prior(model: str = DYNAMIC_MODEL, fov: int = 11) -> ActionPrior:
    """The action prior named by ``model`` (``"uniform"``, a shipped name or a model path) for
    a planner with window ``fov``.

    Raises:
        CheckpointError: a missing or mismatched model file (e.g. one with 8 outputs).
        ConfigError: a network trained on another window size.
    """
    if model == "uniform":
        return UniformActionPrior(ObservationEncoder(fov=fov))
    prior = _load(model)
    if prior.encoder.fov != fov:
        raise ConfigError(
            f"model {model!r} reads {prior.encoder.fov}x{prior.encoder.fov} windows; "
            f"the planner's fov is {fov}"
        )
    return prior


@functools.lru_cache(maxsize=4)
def _load(model: str) -> ActionPrior:
    """Load a network prior once per process (a failed load raises and is not cached)."""
    loader: Callable[[str], ActionPrior] = ACTION_LOADER.load()
    return loader(model)
