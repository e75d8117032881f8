"""The records the store writes and reads back: trials, the individuals chosen for
re-evaluation, extra re-evaluations, a run's counts, and the time stamps they carry.

Plain frozen values (:class:`RunInfo`, filled in by
:meth:`gaitopt.experiments.store.Store.runs`, is the one mutable one); no SQL here.
"""

from __future__ import annotations

import datetime
import time
from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class TrialRecord:
    """One stored trial.

    Attributes:
        phase: ``search`` (asked by the optimiser) or ``reeval`` (protocol).
        episode: the episode (for re-evaluations: the individual's episode).
        trial_index: position in the episode, 0..budget-1 (search only).
        individual, repetition: which individual and which of its R trials (reeval only).
        x: the normalised vector, shape (N,).
        params: physical values of all gait parameters (None for synthetic problems).
        seed: the trial's seed.
        outcome: the trial function's dict (``fitness`` at least).
        duration_s: wall time of the trial on its worker.
        worker: where it ran (``host:pid``).
    """

    phase: str
    episode: int
    x: tuple[float, ...]
    seed: int
    outcome: dict[str, Any]
    duration_s: float = 0.0
    worker: str = ""
    trial_index: int | None = None
    individual: int | None = None
    repetition: int | None = None
    params: dict[str, float] | None = None

    @property
    def fitness(self) -> float:
        return float(self.outcome["fitness"])


@dataclass(frozen=True)
class Individual:
    """One of the K best of an episode, chosen for re-evaluation."""

    individual: int
    episode: int
    rank: int
    x: tuple[float, ...]
    episode_mean: float
    episode_samples: int
    params: dict[str, float] | None = None


@dataclass(frozen=True)
class ExtraReeval:
    """One extra re-evaluation (``gaitopt reevaluate``) of a vector chosen from an episode.

    Attributes:
        kind: ``recommended`` (the optimiser's recommendation) or ``top-k`` (one of the
            protocol's K best by mean fitness), chosen after ``at_trials`` search trials.
        at_trials: n, the search trials of the episode the choice may use.
        episode: the episode it was chosen from.
        rank: 0 for the recommendation; the rank among the K best for ``top-k``.
        repetition: which of its R trials, 0..R-1.
        x: the normalised vector, shape (N,).
        seed: the trial's seed (``seeds.extra_reeval_seed``).
        outcome: the trial function's dict (``fitness`` at least).
        chosen_mean: the chooser's own estimate (the recommendation's mean, the mean of
            the vector's search trials), None where there is none.
        chosen_samples: the trials that estimate rests on.
        params: physical values of all gait parameters (None for synthetic problems).
        duration_s, worker: wall time and where it ran.
    """

    kind: str
    at_trials: int
    episode: int
    rank: int
    repetition: int
    x: tuple[float, ...]
    seed: int
    outcome: dict[str, Any]
    chosen_mean: float | None
    chosen_samples: int
    params: dict[str, float] | None = None
    duration_s: float = 0.0
    worker: str = ""

    @property
    def fitness(self) -> float:
        return float(self.outcome["fitness"])

    @property
    def key(self) -> tuple[str, int, int, int, int]:
        """(kind, at_trials, episode, rank, repetition): its place, unique within a run."""
        return (self.kind, self.at_trials, self.episode, self.rank, self.repetition)


@dataclass
class RunInfo:
    """What :meth:`Store.runs` reports about one run (``search_only``: made by
    ``gaitopt optimize``, it plans no re-evaluations)."""

    name: str
    configuration: str
    source: str
    identity: dict[str, Any]
    episodes_planned: int = 0
    episodes_done: int = 0
    episodes_started: int = 0
    search_trials: int = 0
    reeval_trials: int = 0
    individuals: int = 0
    best_search_fitness: float | None = None
    episode_trials: dict[int, int] = field(default_factory=dict)
    extra_reevals: int = 0
    search_only: bool = False


def utc_now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


def utc_seconds(utc: str) -> float:
    """A time as the store writes it (``2026-12-17T18:27:46Z``) in UTC epoch seconds."""
    return datetime.datetime.fromisoformat(utc).timestamp()
