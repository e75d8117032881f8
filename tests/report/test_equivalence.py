"""The two one-sided tests (TOST) against worked examples computed by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitopt.report import equivalence, stats

# n = 4 against 4 without ties: the 70 splits of the ranks give U = 0 .. 16 with
# counts 1 1 2 3 5 5 7 7 8 7 7 5 5 3 2 1 1 (so P(U >= 15) = 2/70, P(U >= 13) = 7/70).
COUNTS_4_4 = [1, 1, 2, 3, 5, 5, 7, 7, 8, 7, 7, 5, 5, 3, 2, 1, 1]
A4 = [0.0, 1.0, 2.0, 3.0]
B4 = [0.25, 1.25, 2.25, 3.25]  # A4 shifted up by 0.25


def test_the_null_distribution_of_u_is_the_counted_one():
    assert np.allclose(stats.u_null_distribution(4, 4) * 70, COUNTS_4_4)
    assert stats.exact_p_value(16, 4, 4) == pytest.approx(2 / 70)


def test_one_sided_p_counts_the_upper_tail():
    # A + 2.3 = [2.3, 3.3, 4.3, 5.3] beats B4's values 3 + 4 + 4 + 4 = 15 times
    assert stats.p_greater(np.add(A4, 2.3), B4) == pytest.approx(2 / 70)
    # all of A below all of B: U = 0, P(U >= 0) = 1
    assert stats.p_greater(A4, np.add(A4, 10)) == pytest.approx(1.0)


def test_tost_of_a_worked_example_within_and_outside_its_smallest_margin():
    # differences a_i - b_j = k - 0.25, k = -3..3 with multiplicities 1 2 3 4 3 2 1;
    # c = 15 at alpha 0.05, so the 90 % interval is the 2nd smallest and 2nd largest
    # difference, [-2.25, 1.75], and the Hodges-Lehmann estimate is -0.25
    estimate, low, high = equivalence.shift_interval(A4, B4)
    assert (estimate, low, high) == (-0.25, -2.25, 1.75)
    inside = equivalence.tost(A4, B4, margin=2.3)
    # lower: U(A + 2.3 > B) = 15; upper: U(B + 2.3 > A) = 3 + 4 + 4 + 4 = 15
    assert inside.p_lower == pytest.approx(2 / 70) and inside.p_upper == pytest.approx(2 / 70)
    assert equivalence.shown(inside) and inside.smallest_margin == 2.25
    outside = equivalence.tost(A4, B4, margin=2.2)
    # lower: A + 2.2 beats B 2 + 3 + 4 + 4 = 13 times, P(U >= 13) = 7/70
    assert outside.p_lower == pytest.approx(7 / 70) and outside.p_upper == pytest.approx(2 / 70)
    assert outside.p_value == pytest.approx(0.1) and not equivalence.shown(outside)
    # non-inferiority asks the lower test only: A is not 2.2 worse than B? not shown
    one = equivalence.tost(A4, B4, margin=2.2, one_sided=True)
    assert one.p_value == pytest.approx(7 / 70) and one.smallest_margin == 2.25


def test_three_against_three_cannot_show_equivalence_at_five_percent():
    # the smallest one-sided p of 3 against 3 is 1/20 = ALPHA: no margin is shown
    a, b = [0.0, 1.0, 2.0], [0.5, 1.5, 2.5]
    wide = equivalence.tost(a, b, margin=10.0)
    assert wide.p_lower == pytest.approx(0.05) and not equivalence.shown(wide)
    assert equivalence.shift_interval(a, b)[1:] == (-math.inf, math.inf)
    # margin 0.6: U(A + 0.6 > B) = 1 + 2 + 3 = 6, P(U >= 6) = 7/20;
    # U(B + 0.6 > A) = 2 + 3 + 3 = 8, P(U >= 8) = 2/20
    narrow = equivalence.tost(a, b, margin=0.6)
    assert (narrow.p_lower, narrow.p_upper) == pytest.approx((0.35, 0.1))


def test_tost_agrees_with_scipys_one_sided_exact_u_tests():
    scipy_stats = pytest.importorskip("scipy.stats")
    rng = np.random.default_rng(7)
    for _ in range(5):
        a, b = rng.normal(1.40, 0.03, 10), rng.normal(1.41, 0.03, 10)
        got = equivalence.tost(a, b, margin=0.02)
        low = scipy_stats.mannwhitneyu(a + 0.02, b, alternative="greater", method="exact")
        high = scipy_stats.mannwhitneyu(b + 0.02, a, alternative="greater", method="exact")
        assert got.p_lower == pytest.approx(low.pvalue)
        assert got.p_upper == pytest.approx(high.pvalue)


def test_equivalence_is_shown_exactly_where_the_interval_lies_inside_the_margin():
    rng = np.random.default_rng(11)
    for _ in range(40):
        a, b = rng.normal(0.0, 1.0, 10), rng.normal(rng.normal(0, 0.5), 1.0, 10)
        margin = float(rng.uniform(0.1, 3.0))
        test = equivalence.tost(a, b, margin=margin)
        assert equivalence.shown(test) == (margin > test.smallest_margin)


def test_the_margin_is_one_centimetre_per_second_in_fitness_units():
    assert equivalence.MARGIN_FITNESS == pytest.approx(0.02)


@pytest.mark.parametrize(
    ("a", "b", "margin"),
    [([], [1.0], 0.1), ([1.0], [math.nan], 0.1), ([1.0], [1.0], 0.0), ([1.0], [1.0], math.inf)],
)
def test_bad_samples_or_margins_are_refused(a, b, margin):
    with pytest.raises(ValueError):
        equivalence.tost(a, b, margin=margin)
