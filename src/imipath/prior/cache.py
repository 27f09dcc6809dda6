"""Per-episode memo of decision-prior evaluations: the prior term a search reads per node.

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

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from imipath.errors import ConfigError
from imipath.grid.moves import NUM_MOVES
from imipath.prior.base import Prior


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
        return {**asdict(self), "hit_rate": self.hit_rate}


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
        if phi.shape != (len(batch), NUM_MOVES):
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
