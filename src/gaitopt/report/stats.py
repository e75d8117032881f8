"""Pairwise comparison of configurations: Mann-Whitney U with effect sizes.

"A beats B" becomes numbers: U, a two-sided p-value (normal approximation with tie
and continuity correction, or exact for small samples without ties;
Holm-adjusted over all pairs of one figure) and two effect sizes that do not
depend on the sample size,

- ``p_a_beats_b`` = P(a > b) + P(a = b) / 2 for one draw of each (the common-language
  effect size, U_A / (n_A n_B)): 0.5 is no difference, 1.0 is A always better;
- ``rank_biserial`` = 2 p_a_beats_b - 1 in [-1, 1].

Pure numpy and ``math``; no SciPy needed.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class UTest:
    """One two-sided Mann-Whitney U test of sample A against sample B.

    Attributes:
        a, b: the names of the two samples.
        n_a, n_b: their sizes.
        u_a: U statistic of A (pairs with a > b, ties counted half).
        z: standardised U_A (continuity-corrected; 0 where all values tie).
        p_value: two-sided p from the normal approximation.
        p_holm: p adjusted by Holm's step-down method over the family tested with it.
        p_a_beats_b: U_A / (n_A n_B), the probability that a draw of A exceeds one of B.
        rank_biserial: 2 * p_a_beats_b - 1.
        median_a, median_b: the two medians.
    """

    a: str
    b: str
    n_a: int
    n_b: int
    u_a: float
    z: float
    p_value: float
    p_holm: float
    p_a_beats_b: float
    rank_biserial: float
    median_a: float
    median_b: float


def _ranks(values: np.ndarray) -> tuple[np.ndarray, float]:
    """Mid-ranks (1-based) of ``values``, shape (n,), and the tie term sum(t^3 - t)."""
    order = np.argsort(values, kind="mergesort")
    sorted_values = values[order]
    ranks = np.empty(values.size)
    tie_term = 0.0
    i = 0
    while i < values.size:
        j = i
        while j + 1 < values.size and sorted_values[j + 1] == sorted_values[i]:
            j += 1
        ranks[order[i : j + 1]] = (i + j) / 2.0 + 1.0  # mid-rank of the tied block
        t = j - i + 1
        tie_term += t**3 - t
        i = j + 1
    return ranks, tie_term


def u_null_distribution(n_a: int, n_b: int) -> np.ndarray:
    """P(U_A = u) for u = 0 .. n_a n_b under H0 (no ties, every split of the ranks
    equally likely), shape (n_a n_b + 1,); by the recurrence
    N(n, m, u) = N(n - 1, m, u - m) + N(n, m - 1, u)."""
    return np.asarray(_u_counts(n_a, n_b)) / math.comb(n_a + n_b, n_a)


@functools.lru_cache(maxsize=64)
def _u_counts(n_a: int, n_b: int) -> tuple[int, ...]:
    """The number of splits of the ranks with U_A = u, for u = 0 .. n_a n_b."""
    # counts[m][u]: arrangements of the current n values of A among m values of B
    counts = [[1] + [0] * (n_a * n_b) for _ in range(n_b + 1)]  # n = 0: U = 0 only
    for _ in range(n_a):
        new = [[0] * (n_a * n_b + 1) for _ in range(n_b + 1)]
        new[0] = counts[0][:]  # no B values: U stays 0
        for m in range(1, n_b + 1):
            for u in range(n_a * n_b + 1):
                # the largest value is A's (it beats all m values of B) or B's
                new[m][u] = (counts[m][u - m] if u >= m else 0) + new[m - 1][u]
        counts = new
    return tuple(counts[n_b])


def exact_p_value(u_a: float, n_a: int, n_b: int) -> float:
    """Two-sided exact p of U_A = ``u_a`` for samples of ``n_a`` and ``n_b`` without ties.

    P(|U - n_a n_b / 2| >= |u_a - n_a n_b / 2|) under H0
    (:func:`u_null_distribution`).
    """
    dist = u_null_distribution(n_a, n_b)
    mean = n_a * n_b / 2.0
    u = np.arange(dist.size)
    return float(min(1.0, dist[np.abs(u - mean) >= abs(u_a - mean) - 1e-9].sum()))


def smallest_exact_p(n_a: int, n_b: int) -> float:
    """The smallest two-sided exact p of a U test of ``n_a`` against ``n_b`` values:
    ``2 / C(n_a + n_b, n_a)`` (every value of one sample above every value of the other)."""
    return min(1.0, 2.0 / math.comb(n_a + n_b, n_a))


ALPHA = 0.05
"""Significance level of every test of the report's tables (after Holm's adjustment,
where there is one)."""

EXACT_MAX_PAIRS = 400
"""Exact p where n_A * n_B is at most this and nothing ties (E up to 20 episodes)."""


def mann_whitney_u(
    a: Sequence[float],
    b: Sequence[float],
    *,
    name_a: str = "A",
    name_b: str = "B",
    exact: bool = False,
) -> UTest:
    """Two-sided Mann-Whitney U test of ``a`` against ``b``.

    ``exact``: the exact p where the samples are small (:data:`EXACT_MAX_PAIRS`)
    and no value ties; otherwise, and by default, the normal approximation.

    Raises:
        ValueError: a sample is empty or holds a value that is not finite.
    """
    x = np.asarray(a, dtype=float)
    y = np.asarray(b, dtype=float)
    if x.size == 0 or y.size == 0:
        raise ValueError(f"U test of {name_a} against {name_b}: both samples need values")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError(f"U test of {name_a} against {name_b}: values must be finite")
    n_a, n_b = x.size, y.size
    n = n_a + n_b
    ranks, tie_term = _ranks(np.concatenate([x, y]))
    u_a = float(ranks[:n_a].sum() - n_a * (n_a + 1) / 2.0)  # U_A = R_A - n_A (n_A + 1) / 2
    mean_u = n_a * n_b / 2.0
    # variance of U under H0, corrected for ties
    var_u = n_a * n_b / 12.0 * ((n + 1) - tie_term / (n * (n - 1))) if n > 1 else 0.0
    if var_u > 0.0:
        distance = max(abs(u_a - mean_u) - 0.5, 0.0)  # continuity correction
        z = math.copysign(distance / math.sqrt(var_u), u_a - mean_u)
        p = min(1.0, math.erfc(abs(z) / math.sqrt(2.0)))  # two-sided: 2 (1 - Phi(|z|))
    else:
        z, p = 0.0, 1.0
    if exact and tie_term == 0.0 and n_a * n_b <= EXACT_MAX_PAIRS:
        p = exact_p_value(u_a, n_a, n_b)
    p_beats = u_a / (n_a * n_b)
    return UTest(
        a=name_a,
        b=name_b,
        n_a=n_a,
        n_b=n_b,
        u_a=u_a,
        z=z,
        p_value=p,
        p_holm=p,
        p_a_beats_b=p_beats,
        rank_biserial=2.0 * p_beats - 1.0,
        median_a=float(np.median(x)),
        median_b=float(np.median(y)),
    )


def holm(p_values: Sequence[float]) -> list[float]:
    """Holm's step-down adjustment of a family of p-values, in the given order."""
    m = len(p_values)
    order = sorted(range(m), key=lambda i: p_values[i])
    adjusted = [0.0] * m
    running = 0.0
    for k, i in enumerate(order):
        running = max(running, min(1.0, (m - k) * p_values[i]))  # monotone step-down
        adjusted[i] = running
    return adjusted


def pairwise(samples: Mapping[str, Sequence[float]], *, exact: bool = False) -> list[UTest]:
    """U tests of every pair of non-empty samples, in the mapping's order, Holm-adjusted.

    For samples ``{A, B, C}`` the pairs are (A, B), (A, C), (B, C). ``exact``: as
    :func:`mann_whitney_u`.
    """
    names = [name for name, values in samples.items() if len(values) > 0]
    tests = [
        mann_whitney_u(samples[a], samples[b], name_a=a, name_b=b, exact=exact)
        for a, b in itertools.combinations(names, 2)
    ]
    adjusted = holm([t.p_value for t in tests])
    return [dataclasses.replace(t, p_holm=p) for t, p in zip(tests, adjusted, strict=True)]


def with_holm(test: UTest, p_holm: float) -> UTest:
    """``test`` with its Holm-adjusted p set to ``p_holm``."""
    return dataclasses.replace(test, p_holm=p_holm)


def format_p(value: float | None) -> str:
    """A p-value as the report prints it: two significant digits, or ``1.2e-05``."""
    if value is None:
        return "–"
    return f"{value:.2g}" if value >= 1e-4 else f"{value:.1e}"


def episodes_for_power(
    p_a_beats_b: float, *, alpha: float = ALPHA, power: float = 0.8
) -> int | None:
    """Samples per side a two-sided U test needs to find an effect of ``p_a_beats_b``
    (P(A > B), 0.5: none) at level ``alpha`` with probability ``power``: Noether's
    approximation n = (z_(1 - alpha/2) + z_power)^2 / (6 (P - 1/2)^2), rounded up;
    None where P = 1/2 (no effect: no sample size finds it)."""
    from statistics import NormalDist

    if not 0.0 <= p_a_beats_b <= 1.0:
        raise ValueError(f"P(A > B) must lie in [0, 1], got {p_a_beats_b}")
    gap = abs(p_a_beats_b - 0.5)
    if gap == 0.0:
        return None
    z = NormalDist().inv_cdf(1.0 - alpha / 2.0) + NormalDist().inv_cdf(power)
    return math.ceil(z * z / (6.0 * gap * gap))


def p_greater(a: Sequence[float], b: Sequence[float], *, exact: bool = True) -> float:
    """One-sided Mann-Whitney p that ``a`` lies above ``b``: P(U >= U_A) under H0.

    ``exact``: from :func:`u_null_distribution` where no value ties and
    n_a n_b <= :data:`EXACT_MAX_PAIRS`; otherwise the normal approximation with tie and
    continuity correction.

    Raises:
        ValueError: a sample is empty or holds a value that is not finite.
    """
    x = np.asarray(a, dtype=float)
    y = np.asarray(b, dtype=float)
    if x.size == 0 or y.size == 0 or not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError("one-sided U test: both samples need finite values")
    n_a, n_b = x.size, y.size
    n = n_a + n_b
    ranks, tie_term = _ranks(np.concatenate([x, y]))
    u_a = float(ranks[:n_a].sum() - n_a * (n_a + 1) / 2.0)
    if exact and tie_term == 0.0 and n_a * n_b <= EXACT_MAX_PAIRS:
        dist = u_null_distribution(n_a, n_b)
        return float(min(1.0, dist[np.arange(dist.size) >= u_a - 1e-9].sum()))
    var_u = n_a * n_b / 12.0 * ((n + 1) - tie_term / (n * (n - 1))) if n > 1 else 0.0
    if var_u <= 0.0:
        return 1.0
    z = (u_a - n_a * n_b / 2.0 - 0.5) / math.sqrt(var_u)
    return float(0.5 * math.erfc(z / math.sqrt(2.0)))  # 1 - Phi(z)
