"""Decision priors: the protocols, one registry, one :func:`resolve`, the cache and fusion terms.

- :mod:`~imipath.prior.base`: the protocols (:class:`Prior` ``(B, 8)``, :class:`ActionPrior`
  ``(B, 9)``, :class:`Guidance` ``(H, W)``) and the uniform priors;
- :mod:`~imipath.prior.registry`: :data:`KINDS` (what each planner reads), :data:`PRIORS` (named
  priors), :data:`LOADERS` (the model layer's one network loader), :func:`resolve` (a ``model``
  option -> a prior of any kind, TransPath's maps included, loaded once per process, checked
  against the planner) and :func:`model_label` (how results record a
  ``model`` option);
- :mod:`~imipath.prior.cache`: the per-episode memo of the prior term;
- :mod:`~imipath.prior.fusion`: the fusion terms of ImiPath_A*;
- :mod:`~imipath.prior.guidance`: TransPath's guidance maps and their exact targets.

Importing this package never imports torch nor :mod:`imipath.model`.
"""

from imipath.prior.base import ActionPrior, Guidance, Prior, UniformActionPrior, UniformPrior
from imipath.prior.cache import CacheStats, PriorCache
from imipath.prior.registry import (
    DEFAULT_MODEL,
    DYNAMIC_MODEL,
    KINDS,
    LOADERS,
    PRIORS,
    check_model,
    is_registered_prior,
    model_label,
    resolve,
)

__all__ = [
    "DEFAULT_MODEL",
    "DYNAMIC_MODEL",
    "KINDS",
    "LOADERS",
    "PRIORS",
    "ActionPrior",
    "CacheStats",
    "Guidance",
    "Prior",
    "PriorCache",
    "UniformActionPrior",
    "UniformPrior",
    "check_model",
    "is_registered_prior",
    "model_label",
    "resolve",
]
