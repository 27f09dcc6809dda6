"""Decision priors phi(a | state) as planners see them, without importing torch.

A prior maps a batch of observations ``(B, 4, W, W)`` float32 (encoded by its own
:class:`~imipath.observe.encode.ObservationEncoder`, whose settings must match what it was trained
on) to move probabilities ``(B, 8)`` in the order of :data:`imipath.grid.moves.MOVES`.

:class:`UniformPrior` gives 1/8 everywhere (the prior-guided planners then reduce to their
classical base). :func:`resolve_prior` turns a model name into a prior through the loaders
registered by name (:func:`register_prior_loader`): ``"uniform"`` here, and the network loader
``"imipath.model.loading:load_prior"`` (shipped models through ONNX Runtime, checkpoints through
torch), named as a string and imported on first use, so this package never imports
:mod:`imipath.model`.
"""

from __future__ import annotations

import functools
import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from imipath.errors import ConfigError, ImipathError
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


PriorLoader = Callable[[str], Prior]
"""A prior loader: the model name (or path) in, the prior out."""

NETWORK_LOADER = "network"
"""The loader of every model name that has no loader of its own (shipped names, file paths)."""

_LOADERS: dict[str, PriorLoader | str] = {
    "uniform": lambda name: UniformPrior(),
    NETWORK_LOADER: "imipath.model.loading:load_prior",
}
"""name -> loader, or the ``"package.module:function"`` path of one (imported on first use)."""


def register_prior_loader(name: str, loader: PriorLoader | str) -> None:
    """Make ``resolve_prior(name)`` call ``loader(name)``.

    Args:
        name: the model name planners are given (their ``model`` option).
        loader: a callable, or ``"package.module:function"`` naming one (imported on first use).
    """
    _LOADERS[name] = loader
    _load.cache_clear()


def prior_loader_names() -> list[str]:
    """The model names with a loader of their own, sorted (``"uniform"``, ...)."""
    return sorted(name for name in _LOADERS if name != NETWORK_LOADER)


def _loader(name: str) -> PriorLoader:
    """The loader registered for ``name``, else the network loader, imported if named by path.

    Raises:
        ConfigError: a ``"module:function"`` path that does not import.
    """
    entry = _LOADERS.get(name, _LOADERS[NETWORK_LOADER])
    if callable(entry):
        return entry
    module, _, attr = entry.partition(":")
    try:
        found: PriorLoader = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as exc:
        if isinstance(exc, ImipathError):
            raise
        raise ConfigError(f"prior loader {entry!r} for {name!r} cannot be imported: {exc}") from exc
    return found


def resolve_prior(model: str | None = None) -> Prior:
    """The prior named by ``model``; each name is loaded once per process and then shared.

    Args:
        model: ``"uniform"`` or another name with a registered loader; ``None`` or
            ``"default"`` for the model shipped with the package; another shipped name; or the
            path of a model file (``.onnx``, or ``.safetensors`` with ``imipath[train]``).

    Raises:
        CheckpointError: the model file is missing, corrupt or does not match the encoding.
        MissingExtraError: a ``.safetensors`` checkpoint without torch installed.
    """
    return _load(DEFAULT_MODEL if model is None else model)


@functools.lru_cache(maxsize=8)
def _load(model: str) -> Prior:
    """Load a prior by name (a failed load raises and is not cached)."""
    return _loader(model)(model)
