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
