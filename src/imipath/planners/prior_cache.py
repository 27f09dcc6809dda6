"""Per-episode memo of decision-prior evaluations, and the process-wide prior loader.

A prior-guided search asks for ``phi(. | state_m)`` once per expanded node. Within one search a
state is never asked twice (each node is expanded once), but across the replans of an episode the
same state comes back: after the agent takes the first move of its plan, the next search reaches
the same cells by the same history (executed trajectory + tree path is the same sequence of
cells), and when the belief around them did not change, the observation is identical. The cache
therefore keys on the observation's bytes (``(4, W, W)`` float32, 1,936 bytes for W = 11): exact,
and valid whatever changed (belief, history, cues). ``benchmarks/imipath_astar_overhead.py``
measures its hit rate.

The values stored are not ``phi`` itself but a per-move row computed from it once (the fusion
term of the planner), as a tuple of Python floats, which is what the search loop indexes.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from imipath.errors import ConfigError
from imipath.observe.encode import ObservationEncoder
from imipath.planners.prior import DEFAULT_MODEL, Prior, UniformPrior, resolve_prior

logger = logging.getLogger(__name__)

"""Priors loaded in this process, by model name (a network is loaded once per worker)."""


@dataclass(frozen=True, kw_only=True, slots=True)
class CacheStats:
    """Counters of one :class:`PriorCache`.

    Attributes:
        lookups: states asked for (one per expanded node that generated a child).
        hits: lookups answered from the cache.
        network_calls: calls of ``prior.probs`` (each on a batch of one or more states).
        evaluated: states sent to the prior in total (``>= lookups - hits`` with look-ahead).
    """

    lookups: int
    hits: int
    network_calls: int
    evaluated: int

    @property
    def hit_rate(self) -> float:
        """``hits / lookups`` (0 when nothing was looked up)."""
        return self.hits / self.lookups if self.lookups else 0.0

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready counters (and the hit rate)."""
        return {
            "lookups": self.lookups,
            "hits": self.hits,
            "network_calls": self.network_calls,
            "evaluated": self.evaluated,
            "hit_rate": self.hit_rate,
        }


class PriorCache:
    """Memo of ``transform(phi(. | obs))`` keyed on the observation bytes.

    Args:
        prior: the decision prior.
        transform: ``(B, 8)`` float32 probabilities -> ``(B, 8)`` float64 rows to store (e.g. the
            fusion term ``-mu * log(phi + eps)``).
        enabled: when False every lookup goes to the prior (for measuring the cache's worth).
    """

    def __init__(
        self,
        prior: Prior,
        transform: Callable[[np.ndarray], np.ndarray],
        *,
        enabled: bool = True,
    ) -> None:
        self.prior = prior
        self.transform = transform
        self.enabled = enabled
        self._rows: dict[bytes, tuple[float, ...]] = {}
        self._lookups = self._hits = self._calls = self._evaluated = 0

    def get(self, obs: np.ndarray) -> tuple[float, ...] | None:
        """The stored row of ``obs`` ``(4, W, W)``, or ``None`` (counted as a lookup)."""
        self._lookups += 1
        if not self.enabled:
            return None
        row = self._rows.get(obs.tobytes())
        if row is not None:
            self._hits += 1
        return row

    def peek(self, obs: np.ndarray) -> bool:
        """Whether ``obs`` is stored (not counted)."""
        return self.enabled and obs.tobytes() in self._rows

    def evaluate(self, batch: Sequence[np.ndarray]) -> list[tuple[float, ...]]:
        """Evaluate the observations of ``batch`` in one prior call, store and return their rows."""
        obs = np.stack(batch) if len(batch) > 1 else batch[0][None]
        phi = np.asarray(self.prior.probs(obs))
        if phi.shape != (len(batch), 8):
            raise ConfigError(
                f"the prior returned shape {phi.shape} for {len(batch)} observations; "
                "it must return (B, 8) move probabilities"
            )
        rows = [tuple(r) for r in np.asarray(self.transform(phi), dtype=np.float64).tolist()]
        self._calls += 1
        self._evaluated += len(batch)
        if self.enabled:
            for o, row in zip(batch, rows, strict=True):
                self._rows[o.tobytes()] = row
        return rows

    def stats(self) -> CacheStats:
        """The counters so far."""
        return CacheStats(
            lookups=self._lookups,
            hits=self._hits,
            network_calls=self._calls,
            evaluated=self._evaluated,
        )


def load_prior(model: str | Prior | None, fov: int) -> Prior:
    """The prior a planner option names, loaded once per process.

    Args:
        model: ``None`` or ``"default"`` (the model shipped with the package), ``"uniform"``,
            the path of a ``.safetensors`` checkpoint, or a :class:`Prior` object (used as is).
        fov: the planner's window size; the prior's encoder must have the same.

    Raises:
        ConfigError: the model cannot be loaded, or was trained for another window size.
    """
    if model is not None and not isinstance(model, str):
        prior = model
    elif model == "uniform":
        prior = UniformPrior(encoder=ObservationEncoder(fov=fov))
    else:
        prior = _load_network(DEFAULT_MODEL if model is None else model)
    enc_fov = int(prior.encoder.fov)
    if enc_fov != fov:
        raise ConfigError(
            f"the prior expects {enc_fov}x{enc_fov} observations but the planner's fov is {fov}; "
            f"use fov={enc_fov} or a model trained for {fov}x{fov}"
        )
    return prior


def check_model(model: object) -> None:
    """Validate a ``model`` option without loading it.

    Raises:
        ConfigError: not ``None``, a string, or a prior; or a string that is neither a shipped
            model's name nor an existing checkpoint path.
    """
    if model is None or model in ("uniform", DEFAULT_MODEL):
        return
    if isinstance(model, str):
        from imipath.model.prior import pretrained_names

        shipped = pretrained_names()
        if model not in shipped and not Path(model).is_file():
            raise ConfigError(
                f"model {model!r} is neither 'uniform', a shipped model "
                f"({', '.join(shipped)}) nor an existing checkpoint file"
            )
        return
    if not (hasattr(model, "probs") and hasattr(model, "encoder")):
        raise ConfigError(
            f"model must be None, 'uniform', 'default', a checkpoint path or a Prior; got {model!r}"
        )


def _load_network(name: str) -> Prior:
    logger.debug("decision prior %s", name)
    try:
        return resolve_prior(name)
    except ImportError as exc:  # torch missing, or the network prior not installed
        raise ConfigError(
            f"cannot load the network prior {name!r} ({exc}); install imipath with its "
            "dependencies (torch, safetensors), or pass model='uniform'"
        ) from exc
