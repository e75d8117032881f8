"""Seeds of every trial, derived from where the trial sits in an experiment.

A trial's seed is a pure function of (experiment seed, configuration name, stream,
two indices), hashed with :class:`numpy.random.SeedSequence`:

- search trials: ``(configuration, episode, trial index)``;
- re-evaluations: ``(configuration, individual, repetition)``;
- the optimiser of an episode: ``(configuration, episode)``;
- extra re-evaluations (``gaitopt reevaluate``): ``(configuration, kind, n, episode,
  rank, repetition)``;
- the start gait's trials after ``gaitopt optimize`` (not stored): ``(configuration,
  repetition)``.

So the numbers of an experiment do not depend on the number of workers, on the
order in which results arrive, or on how often the run was interrupted. The
configuration name enters through SHA-256 (stable across processes and Python
versions), never through ``hash()``, which is salted per process.
"""

from __future__ import annotations

import functools
import hashlib

import numpy as np

SEARCH_STREAM = 0
"""Stream of the trials an optimiser asks for during an episode."""
REEVAL_STREAM = 1
"""Stream of the re-evaluations of the best individuals (fresh seeds)."""
OPTIMIZER_STREAM = 2
"""Stream of the optimisers' own random generators."""
EXTRA_STREAM = 3
"""Stream of the extra re-evaluations after a run (``gaitopt reevaluate``)."""
START_STREAM = 4
"""Stream of the start gait's trials that ``gaitopt optimize`` compares its result with."""
EXTRA_KINDS = ("recommended", "top-k", "own", "common")
"""What ``gaitopt reevaluate`` re-evaluates; the position is the kind's index in a seed
(new kinds are appended, so the seeds of the others stay)."""


@functools.lru_cache(maxsize=1024)
def name_words(name: str) -> tuple[int, ...]:
    """The configuration name as eight 32-bit words of its SHA-256 digest (cached: a run
    derives a seed per trial from the same name)."""
    digest = hashlib.sha256(name.encode("utf-8")).digest()
    return tuple(int.from_bytes(digest[i : i + 4], "little") for i in range(0, 32, 4))


def derive_seed(base_seed: int, name: str, stream: int, *indices: int) -> int:
    """A 63-bit seed for one (configuration, stream, indices) position.

    Args:
        base_seed: the experiment's seed (``--seed``), >= 0.
        name: the configuration name.
        stream: one of the ``*_STREAM`` constants.
        indices: non-negative integers, e.g. (episode, trial index).
    """
    if base_seed < 0 or any(i < 0 for i in indices):
        raise ValueError(f"seeds and indices must be >= 0, got {base_seed}, {indices}")
    entropy = [int(base_seed), *name_words(name), int(stream), *(int(i) for i in indices)]
    words = np.random.SeedSequence(entropy).generate_state(2, dtype=np.uint32)
    return (int(words[0]) | (int(words[1]) << 32)) >> 1


def trial_seed(base_seed: int, name: str, episode: int, trial_index: int) -> int:
    """Seed of trial ``trial_index`` of episode ``episode``."""
    return derive_seed(base_seed, name, SEARCH_STREAM, episode, trial_index)


def reeval_seed(base_seed: int, name: str, individual: int, repetition: int) -> int:
    """Seed of re-evaluation ``repetition`` of individual ``individual``."""
    return derive_seed(base_seed, name, REEVAL_STREAM, individual, repetition)


def start_seed(base_seed: int, name: str, repetition: int) -> int:
    """Seed of trial ``repetition`` of the start gait (``gaitopt optimize``'s comparison)."""
    return derive_seed(base_seed, name, START_STREAM, repetition)


def optimizer_seed(base_seed: int, name: str, episode: int) -> int:
    """Seed of the optimiser of episode ``episode``."""
    return derive_seed(base_seed, name, OPTIMIZER_STREAM, episode)


def extra_reeval_seed(
    base_seed: int,
    name: str,
    kind: str,
    at_trials: int,
    episode: int,
    rank: int,
    repetition: int,
) -> int:
    """Seed of repetition ``repetition`` of the ``rank``-th vector of kind ``kind``
    (one of :data:`EXTRA_KINDS`) chosen from episode ``episode`` after ``at_trials``
    search trials."""
    if kind not in EXTRA_KINDS:
        raise ValueError(f"kind must be one of {EXTRA_KINDS}, got {kind!r}")
    return derive_seed(
        base_seed,
        name,
        EXTRA_STREAM,
        EXTRA_KINDS.index(kind),
        at_trials,
        episode,
        rank,
        repetition,
    )
