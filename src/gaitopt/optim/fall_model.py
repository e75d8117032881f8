"""The expected fitness of one vector from its trials, with falls modelled apart.

A trial of the paper's fitness either reaches d_exp (``f = 1 + v / v_max >= 1``) or
does not (a fall or a timeout, ``f = v / v_max * d / d_exp < 1``). A fall is not a
small speed: one fall among walks moves the mean by far more than the walking
noise, and three walks do not prove a gait never falls. So a vector's trials are
split at ``fall_below`` into walks W and falls F and its expected fitness is

    p     = (|F| + 1/2) / (n + 1)                  (Jeffreys posterior mean of P(fall))
    E[f]  = (1 - p) * mu_W + p * mu_F
    Var   = (mu_W - mu_F)^2 p (1 - p) / (n + 2)    (the fall probability's part)
          + (1 - p)^2 s_W^2 / max(|W|, 1) + p^2 s_F^2 / max(|F|, 1)

with mu_W, mu_F the means of the walks and the falls. What a vector lacks is
borrowed from the whole run (:class:`Pooled`): the walking and falling noise
``s_W``, ``s_F`` are pooled within-vector standard deviations (one vector's two or
three samples say little about its spread), and ``mu_F`` of a vector that never
fell is the mean of every fall the run has seen (a fall costs about the same
wherever it happens near the search). A vector that never walked has ``E = mu_F``.
Until the run has seen its first fall there is nothing to model (no evidence that
falls exist, nor of what one costs) and ``E`` is the plain mean.

``fall_below = None`` turns the model off: ``E`` is the plain mean and the
standard error uses the pooled standard deviation of all trials. When every
trial lies on one side of ``fall_below`` (a fitness on another scale), the model
reduces to the same plain mean: it cannot do harm, only nothing.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Estimate:
    """The estimated expected fitness of one vector.

    Attributes:
        value: the estimate of E[f] (fitness units).
        std_error: its standard error (fitness units).
        n_samples: trials it rests on.
        p_fall: estimated fall probability (NaN without a fall model).
    """

    value: float
    std_error: float
    n_samples: int
    p_fall: float


@dataclass(frozen=True)
class Pooled:
    """What vectors borrow from the whole run (fitness units).

    Attributes:
        sd_walk: pooled within-vector standard deviation of walks (or of all trials
            without a fall model).
        sd_fall: pooled within-vector standard deviation of falls.
        mean_fall: mean of every fall seen, the stand-in for a vector that never
            fell; NaN while the run has seen no fall.
    """

    sd_walk: float
    sd_fall: float
    mean_fall: float


def split(values: Sequence[float], fall_below: float | None) -> tuple[np.ndarray, np.ndarray]:
    """(walks, falls) of one vector's trial values; without a model all are walks."""
    v = np.asarray(values, dtype=float)
    if fall_below is None:
        return v, v[:0]
    return v[v >= fall_below], v[v < fall_below]


def _pooled_sd(groups: Iterable[np.ndarray]) -> float:
    """sqrt(sum_i sum_j (y_ij - mean_i)^2 / sum_i (n_i - 1)); NaN without any pair."""
    ss = 0.0
    dof = 0
    for g in groups:
        if g.size >= 2:
            ss += float(np.sum((g - g.mean()) ** 2))
            dof += g.size - 1
    return math.sqrt(ss / dof) if dof else math.nan


def pool(
    per_vector: Iterable[Sequence[float]],
    fall_below: float | None,
    all_values: Sequence[float],
) -> Pooled:
    """The run-wide quantities of :class:`Pooled`.

    Args:
        per_vector: the trial values of each vector evaluated more than once or
            once (the spreads use those with two or more).
        fall_below: the fall threshold, or None.
        all_values: every trial value of the run (for the mean fall, and the
            fallback spread when no vector has two samples yet).
    """
    groups = [split(v, fall_below) for v in per_vector]
    every = np.asarray(all_values, dtype=float)
    walks_all, falls_all = split(every, fall_below)
    sd_walk = _pooled_sd(w for w, _ in groups)
    sd_fall = _pooled_sd(f for _, f in groups)
    if not math.isfinite(sd_walk):
        sd_walk = float(np.std(walks_all)) if walks_all.size >= 2 else 0.0
    if not math.isfinite(sd_fall):
        sd_fall = float(np.std(falls_all)) if falls_all.size >= 2 else 0.0
    mean_fall = float(falls_all.mean()) if falls_all.size else math.nan
    return Pooled(sd_walk, sd_fall, mean_fall)


def estimate(values: Sequence[float], fall_below: float | None, pooled: Pooled) -> Estimate:
    """The :class:`Estimate` of one vector from its trial ``values`` (see the module doc)."""
    n = len(values)
    if n == 0:
        return Estimate(math.nan, math.inf, 0, math.nan)
    walks, falls = split(values, fall_below)
    if fall_below is None or not math.isfinite(pooled.mean_fall):
        walks = np.asarray(values, dtype=float)
        return Estimate(float(walks.mean()), pooled.sd_walk / math.sqrt(n), n, math.nan)
    p = (falls.size + 0.5) / (n + 1.0)
    mu_f = float(falls.mean()) if falls.size else pooled.mean_fall
    if walks.size == 0:
        se = pooled.sd_fall / math.sqrt(falls.size)
        return Estimate(mu_f, se, n, p)
    mu_w = float(walks.mean())
    var = (
        (mu_w - mu_f) ** 2 * p * (1.0 - p) / (n + 2.0)
        + (1.0 - p) ** 2 * pooled.sd_walk**2 / walks.size
        + p**2 * pooled.sd_fall**2 / max(falls.size, 1)
    )
    return Estimate((1.0 - p) * mu_w + p * mu_f, math.sqrt(var), n, p)


def fit_fall_logit(
    z: np.ndarray, fell: np.ndarray, ridge: float = 1.0, iterations: int = 20
) -> np.ndarray:
    """Logistic regression P(fall | z) = 1 / (1 + exp(-(c0 + c^T z))), ridge on c.

    Args:
        z: trial positions, shape (n, N), in the search distribution's own
            coordinates ((x - m) / sigma), so that ``ridge`` is scale-free.
        fell: shape (n,), 1.0 for a fall, 0.0 for a walk.
        ridge: L2 penalty on c (not on the intercept c0); also keeps the fit
            finite when walks and falls are separable.
        iterations: Newton steps (IRLS).

    Returns:
        (c0, c_1 .. c_N), shape (N + 1,). The intercept alone starts at the
        Jeffreys log-odds of the fall rate.
    """
    n, d = z.shape
    a = np.hstack([np.ones((n, 1)), z])
    rate = (float(fell.sum()) + 0.5) / (n + 1.0)
    coef = np.zeros(d + 1)
    coef[0] = math.log(rate / (1.0 - rate))
    penalty = np.full(d + 1, ridge)
    penalty[0] = 0.0
    for _ in range(iterations):
        p = 1.0 / (1.0 + np.exp(-np.clip(a @ coef, -30.0, 30.0)))
        grad = a.T @ (p - fell) + penalty * coef
        hess = (a.T * (p * (1.0 - p))) @ a + np.diag(penalty + 1e-9)
        step = np.linalg.solve(hess, grad)
        coef = coef - step
        if float(np.max(np.abs(step))) < 1e-8:
            break
    return coef


def fall_probability(coef: np.ndarray, z: np.ndarray) -> np.ndarray:
    """P(fall) at positions ``z`` (n, N) under :func:`fit_fall_logit`'s ``coef``; shape (n,)."""
    return 1.0 / (1.0 + np.exp(-np.clip(coef[0] + z @ coef[1:], -30.0, 30.0)))
