"""Equivalence: whether two samples differ by less than a margin a team would not care about.

A U test that finds no difference does not show that there is none: with 10 episodes
against 10 it misses most differences the paper reports (docs/reproduction.md, "How
many episodes each comparison would need"). A claim of "no difference" or "nearly as
good" is tested here the way round that can show it: the two one-sided tests (TOST)
of a location shift, each a one-sided Mann-Whitney U test on shifted values,

- lower: H0 ``shift(A - B) <= -margin`` against ``> -margin``: the U test of
  ``A + margin`` above ``B``;
- upper: H0 ``shift(A - B) >= +margin`` against ``< +margin``: the U test of
  ``B + margin`` above ``A``.

Equivalence within ``margin`` is shown where both reject at the level (p = the larger
of the two one-sided p's; an intersection-union test, so no adjustment between the
halves); "A not worse than B by more than ``margin``" (non-inferiority) where the
lower one does. The same U statistics give the exact confidence interval of the shift
(Moses, :func:`shift_interval`): the TOST at level alpha shows equivalence exactly
where the 1 - 2 alpha interval lies inside (-margin, +margin), so the interval says
which margin these samples could have shown.

Pure numpy and ``math``; the U distribution comes from :mod:`gaitopt.report.stats`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from statistics import NormalDist

import numpy as np

from gaitopt.fitness import V_MAX_MPS
from gaitopt.report import stats
from gaitopt.report.stats import ALPHA

MARGIN_SPEED_MPS = 0.01
"""The smallest difference in walking speed a team would care about (m/s): 1 cm/s,
5 % of the 0.2 m/s the study's gaits walk (episode fitness about 1.4 = 1 + v / v_max),
and less than a quarter of what separates the paper's methods from random search
at 1000 trials (episode medians 1.40 to 1.44 against 1.32, 0.04 to 0.06 m/s)."""

MARGIN_FITNESS = MARGIN_SPEED_MPS / V_MAX_MPS
""":data:`MARGIN_SPEED_MPS` in fitness units (f = 1 + v / v_max for a walk that does not
fall): 0.02."""


@dataclass(frozen=True)
class Equivalence:
    """The two one-sided tests of A against B within ``margin`` (one-sided U tests).

    Attributes:
        a, b: the names of the two samples; n_a, n_b: their sizes.
        margin: the equivalence margin (the samples' units; fitness here).
        shift: the Hodges-Lehmann estimate of shift(A - B), the median of the
            n_a n_b differences a_i - b_j.
        low, high: the exact 1 - 2 alpha confidence interval of the shift (Moses);
            -inf / inf where the samples are too small for one at that level.
        p_lower: p of H0 shift <= -margin (A worse by the margin or more).
        p_upper: p of H0 shift >= +margin (A better by the margin or more).
        one_sided: True for non-inferiority (the lower test alone decides).
        p_holm: :attr:`p_value`, Holm-adjusted over its family.
    """

    a: str
    b: str
    n_a: int
    n_b: int
    margin: float
    shift: float
    low: float
    high: float
    p_lower: float
    p_upper: float
    one_sided: bool
    p_holm: float

    @property
    def p_value(self) -> float:
        """The TOST p (the larger of the two one-sided p's), or the lower test's p for
        non-inferiority."""
        return self.p_lower if self.one_sided else max(self.p_lower, self.p_upper)

    @property
    def smallest_margin(self) -> float:
        """The margin these samples would show at the level (any margin above it): the
        1 - 2 alpha interval's farther end from 0 (its lower end for non-inferiority)."""
        return max(-self.low, 0.0) if self.one_sided else max(-self.low, self.high)


def _checked(a: Sequence[float], b: Sequence[float], margin: float) -> tuple[np.ndarray, ...]:
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if x.size == 0 or y.size == 0:
        raise ValueError("equivalence test: both samples need values")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError("equivalence test: values must be finite")
    if not (math.isfinite(margin) and margin > 0.0):
        raise ValueError(f"equivalence margin must be finite and > 0, got {margin}")
    return x, y


def critical_count(n_a: int, n_b: int, alpha: float = ALPHA) -> int | None:
    """The smallest c with P(U >= c) < ``alpha`` under H0 (no ties), or None where no
    U reaches it; exact up to :data:`~gaitopt.report.stats.EXACT_MAX_PAIRS` pairs, the
    normal approximation (with continuity correction) beyond."""
    pairs = n_a * n_b
    if pairs <= stats.EXACT_MAX_PAIRS:
        tail = np.cumsum(stats.u_null_distribution(n_a, n_b)[::-1])[::-1]  # P(U >= u)
        hits = np.flatnonzero(tail < alpha)
        return int(hits[0]) if hits.size else None
    sd = math.sqrt(pairs * (n_a + n_b + 1) / 12.0)
    c = math.ceil(pairs / 2.0 + 0.5 + NormalDist().inv_cdf(1.0 - alpha) * sd)
    return c if c <= pairs else None


def shift_interval(
    a: Sequence[float], b: Sequence[float], alpha: float = ALPHA
) -> tuple[float, float, float]:
    """(estimate, low, high) of shift(A - B): the Hodges-Lehmann estimate and the
    1 - 2 ``alpha`` interval whose ends are the order statistics of the n_a n_b
    differences a_i - b_j that the one-sided U tests at ``alpha`` use (Moses):
    a margin m > max(-low, high) is exactly one the TOST at ``alpha`` shows."""
    x, y = _checked(a, b, 1.0)
    d = np.sort((x[:, None] - y[None, :]).ravel())
    c = critical_count(x.size, y.size, alpha)
    estimate = float(np.median(d))
    if c is None:
        return estimate, -math.inf, math.inf
    # U(A + m above B) >= c  <=>  at least c differences exceed -m  <=>  d[N - c] > -m
    return estimate, float(d[d.size - c]), float(d[c - 1])


def tost(
    a: Sequence[float],
    b: Sequence[float],
    margin: float = MARGIN_FITNESS,
    *,
    name_a: str = "A",
    name_b: str = "B",
    alpha: float = ALPHA,
    exact: bool = True,
    one_sided: bool = False,
) -> Equivalence:
    """The two one-sided U tests of shift(A - B) within +-``margin`` (``one_sided``:
    non-inferiority, A not worse than B by ``margin`` or more: the lower test decides).

    ``exact``: exact one-sided p's where nothing ties after the shift and the samples
    are small (:func:`gaitopt.report.stats.p_greater`). ``alpha`` only sets the
    interval's level.

    Raises:
        ValueError: a sample is empty or not finite, or ``margin`` is not > 0.
    """
    x, y = _checked(a, b, margin)
    estimate, low, high = shift_interval(x, y, alpha)
    p_lower = stats.p_greater(x + margin, y, exact=exact)
    p_upper = stats.p_greater(y + margin, x, exact=exact)
    return Equivalence(
        name_a,
        name_b,
        x.size,
        y.size,
        margin,
        estimate,
        low,
        high,
        p_lower,
        p_upper,
        one_sided,
        p_lower if one_sided else max(p_lower, p_upper),
    )


def with_holm(test: Equivalence, p_holm: float) -> Equivalence:
    """``test`` with its Holm-adjusted p set to ``p_holm``."""
    return dataclasses.replace(test, p_holm=p_holm)


def shown(test: Equivalence, alpha: float = ALPHA) -> bool:
    """Whether ``test`` shows equivalence (non-inferiority where one-sided) at ``alpha``,
    by its Holm-adjusted p."""
    return test.p_holm < alpha
