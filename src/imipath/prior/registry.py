"""Priors by name: one registry of priors, one of network loaders, one :func:`resolve`.

:func:`resolve` turns a planner's ``model`` option into a prior of the kind the planner reads
(:data:`KINDS`): a prior object is used as is; a name in :data:`PRIORS` (``"uniform"``, or what a
third-party package registers, also through the entry-point group ``imipath.priors``) is made
from its entry; any other name or path goes to the kind's network loader in :data:`LOADERS`.
Each name is loaded once per process; the prior's window must be the planner's ``fov``.

The loaders are the model layer's: :mod:`imipath.model` registers them into :data:`LOADERS` when
it is imported (``network``: move priors, shipped models through ONNX Runtime, checkpoints through
torch; ``action_network``: the 9-action priors of dynamic scenes; ``guidance``: TransPath's maps).
This layer names none of them: :func:`network_loader` imports :data:`LOADER_PROVIDER` on the first
loader it does not hold, so nothing below the model imports it (nor torch) until a network is
asked for. Another package may register a loader of its own the same way.
"""

from __future__ import annotations

import functools
import importlib
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from imipath.errors import ConfigError
from imipath.observe.encode import ObservationEncoder
from imipath.prior.base import Prior, UniformActionPrior, UniformPrior
from imipath.prior.field import UniformFieldPrior
from imipath.prior.occupancy import OCCUPANCY_MODEL, FreespaceOccupancy
from imipath.registry import SPEC_SEPARATOR, Registry, parse_spec

logger = logging.getLogger(__name__)

DEFAULT_MODEL = "default"
"""Name of the move prior shipped inside the package (the default of every learned planner)."""

DYNAMIC_MODEL = "dynamic"
"""Name of the shipped 9-action model (the default of the learned dynamic planners)."""

UNIFORM = "uniform"
"""The prior of no preference, in every kind."""

FIELD_MODEL = "plus"
"""Name of the shipped field prior (ImiPath+, :mod:`imipath.prior.field`)."""


def uniform_prior(fov: int = 11) -> UniformPrior:
    """phi = 1/8 on ``fov x fov`` windows."""
    return UniformPrior(encoder=ObservationEncoder(fov=fov))


PRIORS: Registry[Prior] = Registry("prior", group="imipath.priors")
"""Move priors by name (the ``model`` option of every prior-guided planner); specs allowed."""
PRIORS.register(UNIFORM, uniform_prior, description="phi = 1/8 for every move")

LOADERS: Registry[Any] = Registry("prior loader")
"""Network loaders by name: ``loader(name_or_path) -> prior`` (registered by the model layer)."""

LOADER_PROVIDER = "imipath.model"
"""The package whose import registers the network loaders."""


def network_loader(name: str) -> Any:
    """The loader ``name`` of :data:`LOADERS`; the first miss imports :data:`LOADER_PROVIDER`,
    which registers its loaders.

    Raises:
        ConfigError: no such loader, even after the model layer registered its own.
    """
    if name not in LOADERS:
        importlib.import_module("imipath.model")
    return LOADERS[name]


@dataclass(frozen=True)
class Kind:
    """What a planner reads from its ``model`` option.

    Attributes:
        default: the model of ``model=None``.
        loader: the :data:`LOADERS` entry of every name that is not registered.
    """

    default: str
    loader: str


KINDS: dict[str, Kind] = {
    "move": Kind(DEFAULT_MODEL, "network"),
    "action": Kind(DYNAMIC_MODEL, "action_network"),
    "field": Kind(FIELD_MODEL, "field_network"),
    "occupancy": Kind(OCCUPANCY_MODEL, "occupancy_network"),
}
"""Prior kinds by name: ``move`` (``(B, 8)`` move probabilities), ``action`` (``(B, 9)``),
``field`` (``(H, W, 8)``: phi at every cell of a seen map) and ``occupancy`` (``(H, W)``:
P(blocked) at every cell of a seen map)."""


def is_registered_prior(model: str) -> bool:
    """Whether ``model`` names an entry of :data:`PRIORS` (not a network loader)."""
    return model.partition(SPEC_SEPARATOR)[0] in PRIORS.names()


@functools.lru_cache(maxsize=16)
def load_network(loader: str, model: str) -> Any:
    """The network ``model`` through :data:`LOADERS` ``[loader]``, once per process (a failed load
    raises and is not cached)."""
    logger.debug("%s %s", loader, model)
    return network_loader(loader)(model)


@functools.lru_cache(maxsize=16)
def _named(kind: str, model: str, fov: int | None) -> Any:
    if kind == "action" and model == UNIFORM:
        return UniformActionPrior(ObservationEncoder(fov=11 if fov is None else fov))
    if kind == "field" and model == UNIFORM:
        return UniformFieldPrior()
    if kind == "occupancy" and model == UNIFORM:
        return FreespaceOccupancy()
    if kind == "move" and is_registered_prior(model):
        pass_fov = "fov" in (PRIORS.options(model) or {}) and "fov" not in parse_spec(model)[1]
        return PRIORS.make(model, fov=fov if pass_fov else None)
    return load_network(KINDS[kind].loader, model)


def resolve(spec: str | Any | None = None, fov: int | None = None, *, kind: str = "move") -> Any:
    """The prior a planner's ``model`` option names, checked against the planner's window.

    Args:
        spec: a prior object (used as is); ``None`` for the kind's shipped model (for a field
            prior ``"default"`` too, which names the move prior elsewhere); a spec of
            :data:`PRIORS` (``"uniform"``, ...); another shipped name; or the path of a model
            file (``.onnx``, or ``.safetensors`` with ``imipath[train]``).
        fov: the planner's window size; the prior's encoder must have the same (``None``: no
            check, and ``"uniform"`` reads the default 11x11 window).
        kind: a key of :data:`KINDS`.

    Raises:
        ConfigError: an unknown kind, a registered prior that cannot be made, or a prior trained
            for another window size.
        CheckpointError: the model file is missing, corrupt or does not match the encoding.
        MissingExtraError: a ``.safetensors`` checkpoint without torch installed.
    """
    if kind not in KINDS:
        raise ConfigError(f"unknown prior kind {kind!r}; choose one of: {', '.join(KINDS)}")
    if spec is None or isinstance(spec, str):
        default = spec is None or (spec == DEFAULT_MODEL and kind in ("field", "occupancy"))
        prior = _named(kind, KINDS[kind].default if default else spec, fov)
    else:
        prior = spec
    if kind in ("field", "occupancy"):
        return prior
    enc_fov = int(prior.encoder.fov)
    if fov is not None and enc_fov != fov:
        raise ConfigError(
            f"the prior expects {enc_fov}x{enc_fov} observations but the planner's fov is {fov}; "
            f"use fov={enc_fov} or a model trained for {fov}x{fov}"
        )
    return prior


def check_model(model: object) -> None:
    """Validate a ``model`` option without loading it.

    A bare name (no path separator, no suffix) may name a shipped model; the network loader
    checks it when the prior is first loaded (a :class:`~imipath.errors.CheckpointError` listing
    the shipped names).

    Raises:
        ConfigError: not ``None``, a string, or a prior; or a model path that does not exist.
    """
    if model is None or model == DEFAULT_MODEL:
        return
    if isinstance(model, str):
        if is_registered_prior(model) or Path(model).name == model and "." not in model:
            return
        if not Path(model).is_file():
            raise ConfigError(
                f"model {model!r} is neither 'default', a registered prior "
                f"({', '.join(PRIORS.names())}) nor an existing model file"
            )
        return
    if not (
        hasattr(model, "probs")
        and hasattr(model, "encoder")
        or hasattr(model, "field")
        or hasattr(model, "occupancy")
    ):
        raise ConfigError(
            f"model must be None, 'uniform', 'default', a checkpoint path, a Prior or a "
            f"FieldPrior; got {model!r}"
        )


def model_label(model: object) -> str:
    """How results record a ``model`` option: ``None`` as the shipped model's name, a name or
    path as given, a prior object by its type name."""
    if model is None:
        return DEFAULT_MODEL
    return model if isinstance(model, str) else type(model).__name__
