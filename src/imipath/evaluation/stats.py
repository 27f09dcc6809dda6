"""Significance marks of the paper's tables: Wilcoxon signed-rank on paired path lengths.

Rule: pair the path lengths of the instances that both the row's method (the baseline) and the
reference (ImiPath) solved, and test them with :func:`scipy.stats.wilcoxon` (two-sided,
``alpha = 0.05``). The mark says how the row's paths compare with the reference's, so it reads
like the number beside it:

- ``▼`` when the row's paths are significantly shorter (the paper's ``+``: baseline better);
- ``▲`` when they are significantly longer (the paper's ``-``: ImiPath better);
- ``≈`` when the difference is not significant, and also when every paired difference is zero
  (or there are no pairs);
- ``×`` when either method's success rate is at most 95% (not tested; the paper marks its
  STAPNet row at 95% ``×``);
- the reference's own row has an empty mark.

The paper's own marks (``+``, ``-``, ``approx``, ``x``) are read into the same glyphs
(:func:`paper_mark`), so every table shows one set, and :func:`mark_legend` is the line printed
under each of them. The direction of a significant result is read from the signed ranks: the
side with the larger rank sum is the longer one. Differences below ``1e-9`` cells are float noise
and count as zero.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping

import numpy as np
from scipy import stats

from imipath.errors import ConfigError

ALPHA = 0.05
"""Significance level of the test."""

MAX_UNRELIABLE_SR_PCT = 95.0
"""At or below this success rate (%) a comparison is marked ``×`` (the paper's rule)."""

ZERO_TOL = 1e-9
"""Paired differences smaller than this (cells) are treated as ties."""


class Mark(enum.StrEnum):
    """The APL_p column of the tables: the row's paths against the reference's."""

    BASELINE_SHORTER = "▼"
    REFERENCE_SHORTER = "▲"
    NO_DIFFERENCE = "≈"
    UNRELIABLE = "×"
    REFERENCE = ""


PAPER_MARKS: dict[str, Mark] = {
    "+": Mark.BASELINE_SHORTER,
    "-": Mark.REFERENCE_SHORTER,
    "approx": Mark.NO_DIFFERENCE,
    "x": Mark.UNRELIABLE,
    "": Mark.REFERENCE,
}
"""The paper's marks (as transcribed in ``paper_results.csv``) -> ours."""


def paper_mark(text: str) -> Mark:
    """The paper's APL_p mark ``text`` as a :class:`Mark`.

    Raises:
        ConfigError: a mark the paper does not use.
    """
    try:
        return PAPER_MARKS[text.strip()]
    except KeyError:
        raise ConfigError(
            f"unknown paper mark {text!r}; one of {', '.join(map(repr, PAPER_MARKS))}"
        ) from None


def mark_legend(against: str = "the reference", *, column: str = "APL_p", row: str = "row") -> str:
    """The line under every table with a mark column: what each glyph means.

    Args:
        against: whom the marks compare with (``"`imipath_astar_local`"``).
        column: the column's name.
        row: whose paths the mark describes.
    """
    return (
        f"{column}: the {row}'s paths against those of {against}, paired Wilcoxon test at "
        f"{ALPHA:g}: "
        f"{Mark.BASELINE_SHORTER.value} significantly shorter, "
        f"{Mark.REFERENCE_SHORTER.value} significantly longer, "
        f"{Mark.NO_DIFFERENCE.value} no significant difference, "
        f"{Mark.UNRELIABLE.value} not tested (a success rate at most "
        f"{MAX_UNRELIABLE_SR_PCT:g}%); blank: the reference itself."
    )


def paired_differences(baseline: Mapping[int, float], reference: Mapping[int, float]) -> np.ndarray:
    """``baseline - reference`` path lengths over the instances both solved, shape ``(n,)``.

    Args:
        baseline: instance index -> path length, solved instances only.
        reference: the same for the reference method.
    """
    common = sorted(set(baseline) & set(reference))
    d = np.array([baseline[i] - reference[i] for i in common], dtype=np.float64)
    d[np.abs(d) < ZERO_TOL] = 0.0
    return d


def significance_mark(
    baseline: Mapping[int, float],
    reference: Mapping[int, float],
    *,
    baseline_sr_pct: float,
    reference_sr_pct: float,
    alpha: float = ALPHA,
) -> Mark:
    """The APL_p mark of a baseline against the reference (rules in the module docstring).

    Args:
        baseline: instance index -> path length of the baseline's solved instances.
        reference: instance index -> path length of the reference's solved instances.
        baseline_sr_pct: the baseline's success rate (%).
        reference_sr_pct: the reference's success rate (%).
        alpha: significance level.
    """
    if min(baseline_sr_pct, reference_sr_pct) <= MAX_UNRELIABLE_SR_PCT:
        return Mark.UNRELIABLE
    d = paired_differences(baseline, reference)
    nonzero = d[d != 0.0]
    if nonzero.size == 0:
        return Mark.NO_DIFFERENCE
    p_value = float(stats.wilcoxon(d, zero_method="wilcox").pvalue)
    if not p_value < alpha:
        return Mark.NO_DIFFERENCE
    ranks = stats.rankdata(np.abs(nonzero))
    longer_baseline = float(ranks[nonzero > 0].sum())
    longer_reference = float(ranks[nonzero < 0].sum())
    if longer_baseline < longer_reference:
        return Mark.BASELINE_SHORTER
    return Mark.REFERENCE_SHORTER


BOOTSTRAP_SAMPLES = 2000
"""Resamples of :func:`ratio_band`."""


def ratio_band(
    num: np.ndarray, den: np.ndarray, rng: np.random.Generator, *, level: float = 0.95
) -> tuple[float, float]:
    """The ``level`` percentile bootstrap band of ``sum(num) / sum(den)`` over paired instances.

    Args:
        num: ``(n,)`` the ImiPath side's values (path lengths, nodes, seconds) per instance.
        den: ``(n,)`` the baseline's, on the same instances.
        rng: the resampling's generator.
        level: the band's coverage.

    Returns:
        ``(low, high)``; NaNs when there are no instances.
    """
    n = len(num)
    if n == 0:
        return float("nan"), float("nan")
    picks = rng.integers(0, n, size=(BOOTSTRAP_SAMPLES, n))
    sums = np.asarray(den, dtype=np.float64)[picks].sum(axis=1)
    ratios = np.asarray(num, dtype=np.float64)[picks].sum(axis=1) / np.where(sums > 0, sums, np.nan)
    tail = 100.0 * (1.0 - level) / 2.0
    low, high = np.nanpercentile(ratios, [tail, 100.0 - tail])
    return float(low), float(high)
