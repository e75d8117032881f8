"""The U test against hand-worked cases (and SciPy where it is installed)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitopt.report import stats
from gaitopt.report.stats import holm, mann_whitney_u, pairwise


def test_u_counts_the_pairs_a_wins_with_ties_half():
    # pairs (a, b): 3>1, 3>2, 3=3 (half), 5>1, 5>2, 5>3 -> U_A = 5.5 of 6
    t = mann_whitney_u([3.0, 5.0], [1.0, 2.0, 3.0])
    assert t.u_a == 5.5
    assert t.p_a_beats_b == pytest.approx(5.5 / 6)
    assert t.rank_biserial == pytest.approx(2 * 5.5 / 6 - 1)


def test_separated_samples_are_significant_and_symmetric():
    a = np.linspace(1.2, 1.3, 20)
    b = np.linspace(0.2, 0.3, 20)
    ab, ba = mann_whitney_u(a, b), mann_whitney_u(b, a)
    assert ab.p_a_beats_b == 1.0 and ba.p_a_beats_b == 0.0
    assert ab.p_value < 1e-6 and ab.p_value == pytest.approx(ba.p_value)
    assert ab.z == pytest.approx(-ba.z)


def test_identical_samples_give_p_one():
    t = mann_whitney_u([1.0, 1.0, 1.0], [1.0, 1.0])
    assert t.z == 0.0 and t.p_value == 1.0 and t.p_a_beats_b == 0.5


def test_matches_scipy_with_ties():
    scipy_stats = pytest.importorskip("scipy.stats")
    rng = np.random.default_rng(3)
    a = np.round(rng.normal(1.0, 0.2, 17), 1)  # rounded: many ties
    b = np.round(rng.normal(1.1, 0.2, 23), 1)
    ours = mann_whitney_u(a, b)
    ref = scipy_stats.mannwhitneyu(a, b, alternative="two-sided", method="asymptotic")
    assert ours.u_a == pytest.approx(ref.statistic)
    assert ours.p_value == pytest.approx(ref.pvalue, rel=1e-9)


def test_bad_samples_are_refused():
    with pytest.raises(ValueError, match="both samples"):
        mann_whitney_u([], [1.0])
    with pytest.raises(ValueError, match="finite"):
        mann_whitney_u([math.nan], [1.0])


def test_holm_is_step_down_and_monotone():
    assert holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert holm([]) == []


def test_pairwise_skips_empty_samples_and_adjusts():
    tests = pairwise({"A": [1.0, 2.0, 3.0], "B": [], "C": [4.0, 5.0, 6.0], "D": [0.0, 0.5]})
    assert [(t.a, t.b) for t in tests] == [("A", "C"), ("A", "D"), ("C", "D")]
    assert all(t.p_holm >= t.p_value for t in tests)


def test_exact_p_matches_brute_force_over_every_split():
    import itertools

    from gaitopt.report.stats import exact_p_value

    rng = np.random.default_rng(3)
    for n_a, n_b in [(3, 4), (5, 5), (2, 6)]:
        values = rng.permutation(n_a + n_b).astype(float)  # no ties
        a, b = values[:n_a], values[n_a:]
        u = mann_whitney_u(a, b).u_a
        mean = n_a * n_b / 2
        splits = list(itertools.combinations(range(n_a + n_b), n_a))
        extreme = 0
        for idx in splits:
            rest = [i for i in range(n_a + n_b) if i not in idx]
            u_split = sum(values[i] > values[j] for i in idx for j in rest)
            extreme += abs(u_split - mean) >= abs(u - mean)
        assert exact_p_value(u, n_a, n_b) == pytest.approx(extreme / len(splits))


def test_exact_tests_for_few_episodes_and_the_normal_approximation_otherwise():
    a, b = [5.0, 6.0, 7.0, 8.0, 9.0], [0.0, 1.0, 2.0, 3.0, 4.0]
    assert mann_whitney_u(a, b, exact=True).p_value == pytest.approx(2 / 252)
    assert mann_whitney_u(a, b).p_value > 2 / 252  # the approximation is not exact here
    tied = [5.0, 5.0, 7.0, 8.0, 9.0]  # ties: the exact recurrence does not apply
    assert mann_whitney_u(tied, b, exact=True).p_value == mann_whitney_u(tied, b).p_value


def test_format_p_keeps_two_significant_digits_and_goes_exponential_below_1e_4():
    assert stats.format_p(0.012345) == "0.012"
    assert stats.format_p(1.0) == "1"
    assert stats.format_p(3.21e-5) == "3.2e-05"
    assert stats.format_p(None) == "–"


def test_with_holm_changes_only_the_adjusted_p():
    test = stats.mann_whitney_u([1.0, 2.0, 3.0], [4.0, 5.0, 6.0], exact=True)
    adjusted = stats.with_holm(test, 0.5)
    assert adjusted.p_holm == 0.5
    assert adjusted.p_value == test.p_value and adjusted.u_a == test.u_a


def test_episodes_for_power_is_noethers_formula_and_symmetric():
    from statistics import NormalDist

    z = NormalDist().inv_cdf(0.975) + NormalDist().inv_cdf(0.8)
    for p in (0.6, 0.73, 0.9):
        n = stats.episodes_for_power(p)
        assert n == math.ceil(z * z / (6 * (p - 0.5) ** 2))
        assert stats.episodes_for_power(1 - p) == n
    assert stats.episodes_for_power(0.9) < stats.episodes_for_power(0.6)
    assert stats.episodes_for_power(0.5) is None
    with pytest.raises(ValueError):
        stats.episodes_for_power(1.2)


def test_that_many_episodes_do_find_the_effect_about_four_times_in_five():
    # P(A > B) = Phi(shift / sqrt 2) for two normal samples one shift apart
    from statistics import NormalDist

    shift = 2**0.5 * NormalDist().inv_cdf(0.8)  # P(A > B) = 0.8
    n = stats.episodes_for_power(0.8)
    rng = np.random.default_rng(0)
    found = [
        mann_whitney_u(rng.normal(shift, 1, n), rng.normal(0, 1, n)).p_value < 0.05
        for _ in range(2000)
    ]
    assert 0.75 < np.mean(found) < 0.9
