"""Priors by name: one table of prior kinds, one registry of priors, one :func:`resolve`.

:func:`resolve` turns a planner's ``model`` option into a prior of the kind the planner reads
(:data:`KINDS`): a prior object is used as is; the kind's built-in name (``"uniform"``, TransPath's
``"oracle"``) makes the network-free prior; a name in :data:`PRIORS` (move priors: ``"uniform"``,
or what a third-party package registers, also through the entry-point group ``imipath.priors``)
is made from its entry; any other name or path goes to the network loader. Each name is loaded
once per process; a windowed prior's window must be the planner's ``fov``.

The network loader is the model layer's: :mod:`imipath.model` registers it into :data:`LOADERS`
when it is imported (``network``: ``loader(name_or_path, kind) -> prior``, one table of network
kinds keyed by the kind each model file records, :mod:`imipath.model.registry`). This layer
names no module of it: :func:`network_loader` imports :data:`LOADER_PROVIDER` on the first miss,
so nothing below the model imports it (nor torch) until a network is asked for.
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
from imipath.prior.guidance import DEFAULT_MODELS, ORACLE, OracleGuidance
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
"""The network loader, ``network``: ``loader(name_or_path, kind) -> prior`` (registered by the
model layer)."""

LOADER_PROVIDER = "imipath.model"
"""The package whose import registers the network loader."""

NETWORK_LOADER = "network"
"""The :data:`LOADERS` entry every name of no built-in or registered prior goes to."""


def network_loader(name: str = NETWORK_LOADER) -> Any:
    """The loader ``name`` of :data:`LOADERS`; the first miss imports :data:`LOADER_PROVIDER`,
    which registers its loader.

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
        label: what its models are, for messages (``"move prior"``).
        planners: the planners whose ``model`` option takes it, in words.
        default: the model of ``model=None``.
        builtin: the name of its network-free prior (``"uniform"``, or ``"oracle"``).
        windowed: whether the prior reads ``(fov, fov)`` windows (its ``encoder.fov`` is checked
            against the planner's).
    """

    label: str
    planners: str
    default: str
    builtin: str = UNIFORM
    windowed: bool = False


KINDS: dict[str, Kind] = {
    "move": Kind(
        "move prior",
        "imipath_astar_local, imipath_astar_global (and their variants), the imipath_<colony> "
        "planners and stapnet",
        DEFAULT_MODEL,
        windowed=True,
    ),
    "action": Kind(
        "9-action prior",
        "dynamic_imipath_astar_local and dynamic_stapnet",
        DYNAMIC_MODEL,
        windowed=True,
    ),
    "field": Kind(
        "field prior", "imipath_astar_local_plus@prior=moves and imipath_pfaco_plus", FIELD_MODEL
    ),
    "occupancy": Kind(
        "occupancy prior", "imipath_astar_local_plus (its default prior=occupancy)", OCCUPANCY_MODEL
    ),
    "cf": Kind("TransPath model", "wastar_cf", DEFAULT_MODELS["cf"], builtin=ORACLE),
    "ppm": Kind("TransPath model", "fs_ppm", DEFAULT_MODELS["ppm"], builtin=ORACLE),
}
"""Prior kinds by name, in the order the help lists them: ``move`` (``(B, 8)`` move
probabilities), ``action`` (``(B, 9)``), ``field`` (``(H, W, 8)``: phi at every cell of a seen
map), ``occupancy`` (``(H, W)``: P(blocked) at every cell of a seen map), and TransPath's
guidance maps ``cf`` and ``ppm`` (``(H, W)``, :mod:`imipath.prior.guidance`)."""


def is_registered_prior(model: str) -> bool:
    """Whether ``model`` names an entry of :data:`PRIORS` (not a network)."""
    return model.partition(SPEC_SEPARATOR)[0] in PRIORS.names()


@functools.lru_cache(maxsize=16)
def load_network(kind: str, model: str) -> Any:
    """The network prior of ``kind`` behind ``model`` through the network loader, once per
    process (a failed load raises and is not cached)."""
    logger.debug("%s network %s", kind, model)
    return network_loader()(model, kind)


def _builtin(kind: str, fov: int | None, corner_cutting: bool) -> Any:
    """The network-free prior of ``kind`` (:attr:`Kind.builtin`; the move kind's is in
    :data:`PRIORS`)."""
    if kind == "action":
        return UniformActionPrior(ObservationEncoder(fov=11 if fov is None else fov))
    if kind == "field":
        return UniformFieldPrior()
    if kind == "occupancy":
        return FreespaceOccupancy()
    return OracleGuidance(kind, corner_cutting)


@functools.lru_cache(maxsize=16)
def _named(kind: str, model: str, fov: int | None, corner_cutting: bool) -> Any:
    if kind == "move" and is_registered_prior(model):
        pass_fov = "fov" in (PRIORS.options(model) or {}) and "fov" not in parse_spec(model)[1]
        return PRIORS.make(model, fov=fov if pass_fov else None)
    if model == KINDS[kind].builtin:
        return _builtin(kind, fov, corner_cutting)
    return load_network(kind, model)


def resolve(
    spec: str | Any | None = None,
    fov: int | None = None,
    *,
    kind: str = "move",
    corner_cutting: bool = False,
) -> Any:
    """The prior a planner's ``model`` option names, checked against the planner.

    Args:
        spec: a prior object (used as is); ``None`` for the kind's shipped model (for a field or
            occupancy prior ``"default"`` too, which names the move prior elsewhere); the kind's
            built-in name; a spec of :data:`PRIORS` (``"uniform"``, ...); another shipped name;
            or the path of a model file (``.onnx``, or ``.safetensors`` with ``imipath[train]``).
        fov: the planner's window size; a windowed prior's encoder must have the same (``None``:
            no check, and ``"uniform"`` reads the default 11x11 window).
        kind: a key of :data:`KINDS`.
        corner_cutting: the corner rule of TransPath's exact guidance (``"oracle"``).

    Raises:
        ConfigError: an unknown kind, a registered prior that cannot be made, a prior trained
            for another window size, or a guidance map of the other kind.
        CheckpointError: the model file is missing, corrupt, of another kind or does not match
            the encoding.
        MissingExtraError: a ``.safetensors`` checkpoint without torch installed.
    """
    if kind not in KINDS:
        raise ConfigError(f"unknown prior kind {kind!r}; choose one of: {', '.join(KINDS)}")
    if spec is None or isinstance(spec, str):
        default = spec is None or (spec == DEFAULT_MODEL and kind in ("field", "occupancy"))
        prior = _named(kind, KINDS[kind].default if default else spec, fov, corner_cutting)
    elif kind in DEFAULT_MODELS and not hasattr(spec, "predict"):
        raise ConfigError(f"model must be a name, a path or a guidance object, got {spec!r}")
    else:
        prior = spec
    if kind in DEFAULT_MODELS and prior.kind != kind:
        raise ConfigError(f"the planner needs a {kind.upper()} model, got a {prior.kind} model")
    if not KINDS[kind].windowed:
        return prior
    enc_fov = int(prior.encoder.fov)
    if fov is not None and enc_fov != fov:
        raise ConfigError(
            f"the prior expects {enc_fov}x{enc_fov} observations but the planner's fov is {fov}; "
            f"use fov={enc_fov} or a model trained for {fov}x{fov}"
        )
    return prior


WINDOWED_METHODS = ("probs", "action_probs")
MAP_METHODS = ("field", "occupancy", "predict")
"""The method that makes an object a prior of some kind (:mod:`imipath.prior.base`): a windowed
prior also has an ``encoder``."""


def check_model(model: object) -> None:
    """Validate a ``model`` option without loading it: the one check of every planner.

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
    windowed = hasattr(model, "encoder") and any(hasattr(model, m) for m in WINDOWED_METHODS)
    if not (windowed or any(hasattr(model, m) for m in MAP_METHODS)):
        raise ConfigError(
            f"model must be None, 'uniform', 'default', a checkpoint path, a Prior, a FieldPrior, "
            f"an OccupancyPrior or a Guidance; got {model!r}"
        )


def model_label(model: object) -> str:
    """How results record a ``model`` option: ``None`` as the shipped model's name, a name or
    path as given, a prior object by its type name."""
    if model is None:
        return DEFAULT_MODEL
    return model if isinstance(model, str) else type(model).__name__
