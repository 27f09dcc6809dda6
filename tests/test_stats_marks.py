"""The paired statistics (imipath.evaluation.stats) on hand-worked cases: exact Wilcoxon p-values
of small all-one-sided samples (2 / 2**n, two-sided), the success-rate and tie boundaries, and
bootstrap bands whose resampled ratios take a few values that can be listed by hand."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from imipath.errors import ConfigError
from imipath.evaluation.stats import (
    Mark,
    mark_legend,
    paired_differences,
    paper_mark,
    ratio_band,
    significance_mark,
)

REF = {i: 10.0 + i for i in range(8)}
SURE = {"baseline_sr_pct": 100.0, "reference_sr_pct": 100.0}


def _shifted(deltas: list[float]) -> dict[int, float]:
    return {i: REF[i] + d for i, d in enumerate(deltas)}


def test_paper_marks_and_the_legend() -> None:
    assert paper_mark(" + ") is Mark.BASELINE_SHORTER
    assert paper_mark("-") is Mark.REFERENCE_SHORTER
    assert paper_mark("approx\n") is Mark.NO_DIFFERENCE
    assert paper_mark("x") is Mark.UNRELIABLE
    assert paper_mark("  ") is Mark.REFERENCE
    with pytest.raises(ConfigError) as err:
        paper_mark("?")
    assert str(err.value) == "unknown paper mark '?'; one of '+', '-', 'approx', 'x', ''"
    assert mark_legend() == (
        "APL_p: the row's paths against those of the reference, paired Wilcoxon test at 0.05: "
        "▼ significantly shorter, ▲ significantly longer, ≈ no significant difference, "
        "× not tested (a success rate at most 95%); blank: the reference itself."
    )
    assert mark_legend("`A`", column="m", row="planner").startswith(
        "m: the planner's paths against those of `A`, paired"
    )


def test_paired_differences_keep_the_common_instances_in_order() -> None:
    d = paired_differences({3: 5.0, 1: 2.0, 7: 1.0}, {1: 1.5, 3: 6.0, 9: 0.0})
    np.testing.assert_array_equal(d, [0.5, -1.0])  # instances 1 and 3, baseline - reference
    assert d.dtype == np.float64
    assert paired_differences({}, {1: 1.0}).shape == (0,)
    ints = paired_differences({0: 3, 1: 2}, {0: 1, 1: 2})  # integer lengths still give floats
    assert ints.dtype == np.float64 and ints.tolist() == [2.0, 0.0]
    # float noise below 1e-9 is a tie; 1e-9 itself is not
    d = paired_differences({0: 1e-9, 1: 5e-10, 2: -5e-10, 3: -1e-9}, {i: 0.0 for i in range(4)})
    np.testing.assert_array_equal(d, [1e-9, 0.0, 0.0, -1e-9])


def test_exact_p_values_decide_the_mark() -> None:
    # n one-sided pairs: exact two-sided p = 2 / 2**n; 6 pairs give 0.03125 < 0.05, 5 give 0.0625
    six = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    assert significance_mark(_shifted(six), REF, **SURE) is Mark.REFERENCE_SHORTER
    assert significance_mark(_shifted([-x for x in six]), REF, **SURE) is Mark.BASELINE_SHORTER
    assert significance_mark(_shifted(six[:5]), REF, **SURE) is Mark.NO_DIFFERENCE
    # alpha is a strict bound: p = 0.03125 is not below itself
    assert significance_mark(_shifted(six), REF, alpha=0.03125, **SURE) is Mark.NO_DIFFERENCE
    assert significance_mark(_shifted(six), REF, alpha=0.0313, **SURE) is Mark.REFERENCE_SHORTER
    # ties (zero differences) are dropped: 6 nonzero + 2 zero pairs still give p = 0.03125
    assert (
        significance_mark(_shifted([*six, 0.0, 0.0]), REF, alpha=0.0313, **SURE)
        is Mark.REFERENCE_SHORTER
    )
    # six equal differences of one cell are six nonzero pairs
    assert significance_mark(_shifted([1.0] * 6), REF, **SURE) is Mark.REFERENCE_SHORTER
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # decided before any test runs: no warning from scipy
        assert significance_mark(REF, REF, **SURE) is Mark.NO_DIFFERENCE  # every difference 0
        assert significance_mark({}, {}, **SURE) is Mark.NO_DIFFERENCE  # no pairs


def test_the_direction_follows_the_larger_rank_sum() -> None:
    # 7 negative differences and one small positive one: ranks of |d| give the negatives 2..8
    # (sum 35) against 1; exact p = 2 * 1 / 256 < 0.05, and the baseline is shorter
    deltas = [-2.0, -3.0, -4.0, -5.0, -6.0, -7.0, -8.0, 1.0]
    assert significance_mark(_shifted(deltas), REF, **SURE) is Mark.BASELINE_SHORTER
    flipped = [-x for x in deltas]
    assert significance_mark(_shifted(flipped), REF, **SURE) is Mark.REFERENCE_SHORTER
    # the same with differences below one cell: 7 positive (ranks 2..8) against one negative
    small = [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, -0.1]
    assert significance_mark(_shifted(small), REF, **SURE) is Mark.REFERENCE_SHORTER
    assert significance_mark(_shifted([-x for x in small]), REF, **SURE) is Mark.BASELINE_SHORTER


def test_a_success_rate_at_most_95_is_not_tested() -> None:
    six = _shifted([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    for base, ref in [(95.0, 100.0), (100.0, 95.0), (50.0, 100.0), (100.0, 0.0)]:
        mark = significance_mark(six, REF, baseline_sr_pct=base, reference_sr_pct=ref)
        assert mark is Mark.UNRELIABLE, (base, ref)
    mark = significance_mark(six, REF, baseline_sr_pct=95.5, reference_sr_pct=95.5)
    assert mark is Mark.REFERENCE_SHORTER


def test_ratio_band_of_two_instances_lists_its_three_ratios() -> None:
    # num [1, 0] over den [1, 1]: a resample of 2 takes ratio 1 (p 1/4), 1/2 (1/2) or 0 (1/4)
    num, den = np.array([1.0, 0.0]), np.array([1.0, 1.0])
    assert ratio_band(num, den, np.random.default_rng(0)) == (0.0, 1.0)
    assert ratio_band(num, den, np.random.default_rng(0), level=0.4) == (0.5, 0.5)
    # a constant ratio is its own band; one instance too
    assert ratio_band(
        np.array([2.0, 4.0, 6.0]), np.array([1.0, 2.0, 3.0]), np.random.default_rng(1)
    ) == (
        pytest.approx(2.0),
        pytest.approx(2.0),
    )
    assert ratio_band(np.array([3.0]), np.array([4.0]), np.random.default_rng(2)) == (0.75, 0.75)
    low, high = ratio_band(num[:0], den[:0], np.random.default_rng(0))
    assert math.isnan(low) and math.isnan(high)
    # level 1: the band runs from the smallest to the largest resampled ratio
    assert ratio_band(num, den, np.random.default_rng(0), level=1.0) == (0.0, 1.0)


def test_a_zero_level_band_is_the_bootstrap_median() -> None:
    rng = np.random.default_rng(5)
    num, den = rng.random(30) + 0.5, rng.random(30) + 0.5  # nearly every resample distinct
    low, high = ratio_band(num, den, np.random.default_rng(0), level=0.0)
    assert low == high
    wide = ratio_band(num, den, np.random.default_rng(0), level=0.9)
    assert wide[0] < low < wide[1]


def test_ratio_band_skips_resamples_whose_denominator_is_zero() -> None:
    # den [0, 1]: the resample (0, 0) has no denominator and is dropped (not inf); the others
    # give 2/1 = 2 (mixed) or 2/2 = 1 (both the second instance)
    low, high = ratio_band(np.array([1.0, 1.0]), np.array([0.0, 1.0]), np.random.default_rng(0))
    assert (low, high) == (1.0, 2.0)
    # a denominator between 0 and 1 still counts
    low, high = ratio_band(np.array([1.0, 1.0]), np.array([0.5, 0.5]), np.random.default_rng(0))
    assert (low, high) == (2.0, 2.0)
