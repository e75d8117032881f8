"""The evaluation protocol of Sec. VIII, as pure functions on stored trials.

Per configuration: E episodes; from each, the K best individuals by their mean
fitness within the episode; each re-evaluated R times with fresh seeds. The
E*K*R values are the configuration's distribution, summarised by median,
quartiles and the notch interval of a notched box plot,
``median +- 1.57 * IQR / sqrt(n)`` (McGill, Tukey and Larsen 1978).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from gaitopt.experiments.records import Individual, TrialRecord


@dataclass(frozen=True)
class Candidate:
    """A distinct vector of an episode with the mean of its trials there."""

    x: tuple[float, ...]
    mean_fitness: float
    n_samples: int
    first_index: int


def candidates(trials: Iterable[TrialRecord]) -> list[Candidate]:
    """Group an episode's trials by identical vector, best mean first.

    Ties are broken by more samples, then by the earlier first trial, so the
    order is fully determined by the trials.
    """
    groups: dict[tuple[float, ...], list[tuple[int, float]]] = {}
    for t in sorted(trials, key=lambda t: t.trial_index or 0):
        groups.setdefault(tuple(t.x), []).append((t.trial_index or 0, t.fitness))
    found = [
        Candidate(x, float(np.mean([f for _, f in v])), len(v), v[0][0]) for x, v in groups.items()
    ]
    return sorted(found, key=lambda c: (-c.mean_fitness, -c.n_samples, c.first_index))


def top_individuals(episode: int, trials: Iterable[TrialRecord], top_k: int) -> list[Individual]:
    """The K best distinct vectors of episode ``episode`` (fewer if it has fewer).

    Individual numbers are ``episode * K + rank``, so they do not depend on
    which episodes finished first.
    """
    best = candidates(trials)[:top_k]
    return [
        Individual(episode * top_k + rank, episode, rank, c.x, c.mean_fitness, c.n_samples)
        for rank, c in enumerate(best)
    ]


@dataclass(frozen=True)
class Shrunken:
    """The common rule's pick of an episode (:func:`shrunken_best`).

    Attributes:
        candidate: the chosen vector with the plain mean and count of its trials.
        shrunken_mean: its estimate, the plain mean pulled towards ``prior_mean``.
        prior_mean: the mean of the episode's distinct vectors' means.
        between_var: the spread of the vectors' true values (tau^2), estimated.
        noise_var: the variance of one trial around its vector's value (sigma^2), pooled.
    """

    candidate: Candidate
    shrunken_mean: float
    prior_mean: float
    between_var: float
    noise_var: float


SHRINK_FLOOR = 1e-12
"""The smallest between-vector variance :func:`shrunken_best` uses (where the estimate
is not positive the pick ranks by ``n_i * (mean_i - prior)``, the limit)."""


def shrunken_best(trials: Iterable[TrialRecord]) -> Shrunken | None:
    """The common way of choosing a gait from an episode's trials, whatever made them.

    Every distinct vector's plain mean ``m_i`` of its ``n_i`` trials is shrunk towards
    the mean ``mu`` of the vectors' means, as the normal-normal model does,
    ``mu + w_i (m_i - mu)`` with ``w_i = tau^2 / (tau^2 + sigma^2 / n_i)``:

    - sigma^2, one trial's noise: the within-vector variance pooled over the vectors
      with two trials or more (0 where none has: then every ``w_i`` is 1);
    - tau^2, the spread of the vectors' true values: the variance of the ``m_i``
      (ddof 1) less the mean of ``sigma^2 / n_i``, at least :data:`SHRINK_FLOOR`.

    The vector of highest shrunken mean is chosen (ties: more samples, then the earlier
    first trial). A vector sampled often keeps its mean; one lucky trial, or three, is
    pulled back by as much as the episode's noise says it may be luck. It spends no
    trial: only those the search made. None for no trials.
    """
    trials = list(trials)
    found = candidates(trials)
    if not found:
        return None
    groups: dict[tuple[float, ...], list[float]] = {}
    for t in trials:
        groups.setdefault(tuple(t.x), []).append(t.fitness)
    sq = sum(float(np.sum((np.asarray(v) - np.mean(v)) ** 2)) for v in groups.values())
    dof = sum(len(v) - 1 for v in groups.values())
    noise = sq / dof if dof > 0 else 0.0
    means = np.array([c.mean_fitness for c in found])
    counts = np.array([c.n_samples for c in found], dtype=float)
    prior = float(np.mean(means))
    spread = float(np.var(means, ddof=1)) if len(found) > 1 else 0.0
    between = max(spread - float(np.mean(noise / counts)), SHRINK_FLOOR)
    weights = between / (between + noise / counts)
    shrunk = prior + weights * (means - prior)
    # candidates() sorts by mean, then more samples, then the earlier first trial
    best = min(
        range(len(found)),
        key=lambda i: (-shrunk[i], -found[i].n_samples, found[i].first_index),
    )
    return Shrunken(found[best], float(shrunk[best]), prior, between, noise)


@dataclass(frozen=True)
class Summary:
    """The distribution of one configuration's re-evaluated fitness values."""

    n: int
    median: float
    q1: float
    q3: float
    notch_low: float
    notch_high: float
    mean: float
    minimum: float
    maximum: float

    def as_dict(self) -> dict[str, float]:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def summarize(values: Sequence[float]) -> Summary | None:
    """Median, quartiles, notch interval, mean and range; None for no values."""
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return None
    q1, median, q3 = (float(q) for q in np.percentile(v, [25, 50, 75]))
    half = 1.57 * (q3 - q1) / math.sqrt(v.size)
    return Summary(
        int(v.size),
        median,
        q1,
        q3,
        median - half,
        median + half,
        float(v.mean()),
        float(v.min()),
        float(v.max()),
    )
