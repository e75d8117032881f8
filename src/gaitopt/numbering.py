"""One numbering for everything a person reads: trials, episodes, individuals from 1.

The database keeps its indices from 0 (``trials.episode``, ``trial_index``,
``individual``, ``repetition``; the seeds derive from them, so they never change).
What gaitopt prints or writes for a person or a script (terminal lines, ``--json``,
the CSV/Parquet export, the report's pages, the real-robot request file) counts from
1. These two functions are the only place that converts; an option that takes a
number from the user (``gaitopt walk --run NAME --episode N``) takes it from 1.
"""

from __future__ import annotations

FIRST = 1
"""The number a person reads for stored index 0."""


def shown(index: int) -> int:
    """Stored index (from 0) -> the number a person reads (from 1)."""
    return int(index) + FIRST


def stored(number: int) -> int:
    """The number a person gave (from 1) -> the stored index (from 0)."""
    return int(number) - FIRST
