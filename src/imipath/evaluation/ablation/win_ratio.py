"""The win ratio of a policy against the reference, and its confidence interval."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from imipath.errors import ConfigError
from imipath.evaluation.ablation.protocol import CONFIDENCE, TIE_TOL


@dataclass(frozen=True)
class Outcome:
    """A closed-loop rollout's result: reached the goal, and the executed path length (cells)."""

    solved: bool
    length: float


def is_win(policy: Outcome, reference: Outcome) -> bool:
    """The WR rule: the policy reaches the goal, and the reference fails or its path is not
    shorter than the policy's (a tie, within :data:`TIE_TOL`, is a win)."""
    if not policy.solved:
        return False
    return not reference.solved or policy.length <= reference.length + TIE_TOL


def win_ratio(policy: Sequence[Outcome], reference: Sequence[Outcome]) -> float:
    """Share of instances won, in [0, 1]; paired by position.

    Raises:
        ConfigError: different lengths or no instances.
    """
    if len(policy) != len(reference) or not policy:
        raise ConfigError(
            f"win_ratio needs paired outcomes, got {len(policy)} and {len(reference)}"
        )
    return sum(is_win(p, r) for p, r in zip(policy, reference, strict=True)) / len(policy)


def t_interval(
    values: Sequence[float], confidence: float = CONFIDENCE
) -> tuple[float, float, float]:
    """``(mean, low, high)``: the two-sided t interval of the mean (SD with ``ddof = 1``).

    One value gives ``(value, nan, nan)``; identical values a zero-width interval.
    """
    from scipy import stats

    x = np.asarray(values, dtype=np.float64)
    if x.size == 0:
        raise ConfigError("t_interval needs at least one value")
    mean = float(x.mean())
    if x.size < 2:
        return mean, math.nan, math.nan
    half = float(stats.t.ppf(0.5 + confidence / 2, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size))
    return mean, mean - half, mean + half
