"""The win ratio of a policy against the reference, its confidence interval, and the paired
comparison of two planners on the same instances: wins, ties and losses, and the sign test."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from imipath.errors import ConfigError
from imipath.evaluation.ablation.protocol import ALPHA, CONFIDENCE, TIE_TOL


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


def compare(a: Outcome, b: Outcome) -> int:
    """``+1`` when ``a`` beats ``b`` (only ``a`` reaches the goal, or both do and ``a``'s path
    is shorter by more than :data:`TIE_TOL`), ``-1`` when ``b`` beats ``a``, ``0`` for a tie
    (both reach the goal with equal paths, or both fail)."""
    if a.solved != b.solved:
        return 1 if a.solved else -1
    if not a.solved or abs(a.length - b.length) <= TIE_TOL:
        return 0
    return 1 if a.length < b.length else -1


@dataclass(frozen=True)
class Paired:
    """Planner ``a`` against planner ``b`` over paired instances (:func:`paired`).

    Attributes:
        wins: pairs ``a`` won (reached the goal alone, or with a shorter path).
        ties: pairs tied (equal paths, or both failed); left out of the test.
        losses: pairs ``b`` won.
        p: two-sided exact sign test (binomial, 1/2) of ``wins`` against ``losses``; 1.0 when
            every pair is a tie.
    """

    wins: int
    ties: int
    losses: int
    p: float

    def significant(self, alpha: float = ALPHA) -> int:
        """``+1`` when ``a`` wins significantly more pairs than it loses (``p < alpha``),
        ``-1`` when it loses significantly more, else 0."""
        if self.p >= alpha or self.wins == self.losses:
            return 0
        return 1 if self.wins > self.losses else -1

    def text(self) -> str:
        """``"W/T/L 16/72/12, sign test p = 0.56"``."""
        return f"W/T/L {self.wins}/{self.ties}/{self.losses}, sign test p = {self.p:.3g}"


def paired(a: Sequence[Outcome], b: Sequence[Outcome]) -> Paired:
    """Wins, ties and losses of ``a`` against ``b``, paired by position (instances, and
    seeds when the caller pools them), and the sign test on wins against losses.

    Raises:
        ConfigError: different lengths or no pairs.
    """
    from scipy import stats

    if len(a) != len(b) or not a:
        raise ConfigError(f"a paired comparison needs paired outcomes, got {len(a)} and {len(b)}")
    signs = [compare(x, y) for x, y in zip(a, b, strict=True)]
    wins, losses = signs.count(1), signs.count(-1)
    n = wins + losses
    p = float(stats.binomtest(wins, n, 0.5).pvalue) if n else 1.0
    return Paired(wins=wins, ties=len(signs) - n, losses=losses, p=p)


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
