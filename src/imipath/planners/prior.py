"""Decision priors phi(a | state) as planners see them, without importing torch.

A prior maps a batch of observations ``(B, 4, W, W)`` float32 (encoded by its own
:class:`~imipath.observe.encode.ObservationEncoder`, whose settings must match what it was trained
on) to move probabilities ``(B, 8)`` in the order of :data:`imipath.grid.moves.MOVES`.

:class:`UniformPrior` gives 1/8 everywhere (the prior-guided planners then reduce to their
classical base). :func:`resolve_prior` turns a planner's ``model`` option into a prior: a name in
:data:`PRIORS` (``"uniform"``, or what a third-party package registers, also through the
entry-point group ``imipath.priors``) is made from its entry; any other name or path goes to the
network loader :data:`NETWORK_LOADER` (``"imipath.model.loading:load_prior"``: shipped models
through ONNX Runtime, checkpoints through torch), named as a string and imported on first use,
so this package never imports :mod:`imipath.model`.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from imipath.grid.moves import NUM_MOVES
from imipath.observe.encode import ObservationEncoder
from imipath.registry import SPEC_SEPARATOR, Entry, Registry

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


PRIORS: Registry[Prior] = Registry("prior", group="imipath.priors")
"""Priors by name (the ``model`` option of every prior-guided planner); specs allowed."""
PRIORS.register("uniform", UniformPrior, description="phi = 1/8 for every move")

NETWORK_LOADER = Entry(
    "network",
    "imipath.model.loading:load_prior",
    description="a shipped model by name, or a model file (.onnx, .safetensors)",
)
"""Loads every model name that is not in :data:`PRIORS`: ``loader(name_or_path) -> Prior``."""


def model_label(model: object) -> str:
    """How results record a ``model`` option: ``None`` as the shipped model's name, a name or
    path as given, a prior object by its type name."""
    if model is None:
        return DEFAULT_MODEL
    return model if isinstance(model, str) else type(model).__name__


def resolve_prior(model: str | None = None) -> Prior:
    """The prior named by ``model``; each name is loaded once per process and then shared.

    Args:
        model: a spec of :data:`PRIORS` (``"uniform"``, ...); ``None`` or ``"default"`` for the
            model shipped with the package; another shipped name; or the path of a model file
            (``.onnx``, or ``.safetensors`` with ``imipath[train]``).

    Raises:
        ConfigError: a registered prior that cannot be made.
        CheckpointError: the model file is missing, corrupt or does not match the encoding.
        MissingExtraError: a ``.safetensors`` checkpoint without torch installed.
    """
    return _load(DEFAULT_MODEL if model is None else model)


def is_registered_prior(model: str) -> bool:
    """Whether ``model`` names an entry of :data:`PRIORS` (not the network loader)."""
    return model.partition(SPEC_SEPARATOR)[0] in PRIORS.names()


@functools.lru_cache(maxsize=8)
def _load(model: str) -> Prior:
    """Load a prior by name (a failed load raises and is not cached)."""
    if is_registered_prior(model):
        return PRIORS.make(model)
    loader: Callable[[str], Prior] = NETWORK_LOADER.load()
    return loader(model)
