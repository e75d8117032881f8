"""How faithfully a cheaper model reproduces the fitness landscape of a reference model.

Small pure functions on paired samples: the same gaits, run at the same seeds under a
candidate model and under the reference (today's model), and under the reference at
another seed (the trial's own noise floor). ``bench/timestep_fidelity.py`` runs the
trials and prints the table of docs/robot.md from these functions.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


def ranks(values: Sequence[float]) -> np.ndarray:
    """Ranks 1..n of ``values``, shape (n,), ties given their mean rank."""
    v = np.asarray(values, dtype=float)
    order = np.argsort(v, kind="stable")
    sorted_v = v[order]
    r = np.empty(len(v))
    i = 0
    while i < len(v):
        j = i
        while j + 1 < len(v) and sorted_v[j + 1] == sorted_v[i]:
            j += 1
        r[order[i : j + 1]] = 0.5 * (i + j) + 1.0
        i = j + 1
    return r


def pearson(a: Sequence[float], b: Sequence[float]) -> float:
    """Pearson's correlation of two samples of equal length (NaN if one is constant)."""
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if x.shape != y.shape or x.size < 2:
        raise ValueError(f"need two samples of equal length >= 2, got {x.shape} and {y.shape}")
    dx, dy = x - x.mean(), y - y.mean()
    denominator = math.sqrt(float(dx @ dx) * float(dy @ dy))
    return float(dx @ dy) / denominator if denominator > 0 else math.nan


def spearman(a: Sequence[float], b: Sequence[float]) -> float:
    """Spearman's rank correlation: Pearson's on the ranks (ties at their mean rank)."""
    return pearson(ranks(a), ranks(b))


def mcnemar_exact_p(a: Sequence[bool], b: Sequence[bool]) -> float:
    """Two-sided exact McNemar test of paired binary outcomes (e.g. fell / did not).

    Only the discordant pairs count: under the null hypothesis that both models make
    a gait fall equally often, the pairs where only ``a`` is true are binomial(n, 1/2)
    among the n discordant pairs. Returns 1.0 when there are none.
    """
    x, y = np.asarray(a, dtype=bool), np.asarray(b, dtype=bool)
    if x.shape != y.shape:
        raise ValueError(f"paired outcomes of unequal length: {x.shape} and {y.shape}")
    only_a = int(np.sum(x & ~y))
    n = only_a + int(np.sum(~x & y))
    if n == 0:
        return 1.0
    k = min(only_a, n - only_a)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2.0**n
    return min(1.0, 2.0 * tail)


@dataclass(frozen=True)
class Agreement:
    """How two paired fitness samples agree (one per gait, the same gaits in order).

    Attributes:
        n: number of gaits.
        pearson, spearman: correlations of the two samples.
        mean_abs_diff: mean of |a - b| (fitness units).
        falls_a, falls_b: how many trials fell (``unstable`` counts as a fall).
        timeouts_a, timeouts_b: how many trials ran out of time.
        unstable_a, unstable_b: how many simulations blew up.
        falls_p: exact McNemar p-value of the paired falls.
        timeouts_p: exact McNemar p-value of the paired time-outs.
    """

    n: int
    pearson: float
    spearman: float
    mean_abs_diff: float
    falls_a: int
    falls_b: int
    timeouts_a: int
    timeouts_b: int
    unstable_a: int
    unstable_b: int
    falls_p: float
    timeouts_p: float


def agreement(
    fitness_a: Sequence[float],
    fitness_b: Sequence[float],
    reasons_a: Sequence[str],
    reasons_b: Sequence[str],
) -> Agreement:
    """Compare two paired samples of trials: their fitness and their endings.

    ``reasons_*`` are ``TrialOutcome.reason`` values ("reached", "fell", "timeout",
    "unstable", "invalid").
    """
    a, b = np.asarray(fitness_a, dtype=float), np.asarray(fitness_b, dtype=float)
    ra, rb = np.asarray(reasons_a), np.asarray(reasons_b)
    if not (a.shape == b.shape == ra.shape == rb.shape):
        raise ValueError("the four samples must have one entry per gait")
    fell_a = np.isin(ra, ("fell", "unstable"))
    fell_b = np.isin(rb, ("fell", "unstable"))
    out_a, out_b = ra == "timeout", rb == "timeout"
    return Agreement(
        n=int(a.size),
        pearson=pearson(a, b),
        spearman=spearman(a, b),
        mean_abs_diff=float(np.mean(np.abs(a - b))),
        falls_a=int(fell_a.sum()),
        falls_b=int(fell_b.sum()),
        timeouts_a=int(out_a.sum()),
        timeouts_b=int(out_b.sum()),
        unstable_a=int(np.sum(ra == "unstable")),
        unstable_b=int(np.sum(rb == "unstable")),
        falls_p=mcnemar_exact_p(fell_a, fell_b),
        timeouts_p=mcnemar_exact_p(out_a, out_b),
    )


def is_faithful(candidate: Agreement, noise_floor: Agreement, alpha: float = 0.05) -> bool:
    """The test of a faster model: a candidate model keeps the landscape the optimisers see.

    Its same-seed agreement with the reference is better than the reference's with
    itself across seeds (both correlations), its falls and time-outs do not differ
    from the reference's (exact McNemar at ``alpha``), and it is not unstable more
    often than the reference.
    """
    return (
        candidate.pearson > noise_floor.pearson
        and candidate.spearman > noise_floor.spearman
        and candidate.falls_p >= alpha
        and candidate.timeouts_p >= alpha
        and candidate.unstable_b <= candidate.unstable_a
    )
