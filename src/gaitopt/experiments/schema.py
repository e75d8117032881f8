"""The schema of a gaitopt database: its version, its tables and their columns.

What :mod:`gaitopt.experiments.opening` creates in a new file and checks an existing
one against, and what :class:`gaitopt.experiments.store.Store` reads and writes: the
SQL of schema version 1 (tables ``meta``, ``runs``, ``episodes``, ``trials``,
``individuals``), the names of a trial's two phases, the ``meta`` keys, and what a
stored trial counting as a fall means, in Python and in SQL.

The table ``extra_reevals`` (``gaitopt reevaluate``, :data:`EXTRA_SCHEMA`) is created
on demand, by the first command that writes to it
(:meth:`gaitopt.experiments.store.Store.ensure_extra_reevals`); it only adds to schema
version 1, and a file without it reads as one without extra re-evaluations.
"""

from __future__ import annotations

from typing import Any

from gaitopt.columns import outcome_sql

SCHEMA_VERSION = 1
SEARCH = "search"
REEVAL = "reeval"
SEARCH_ONLY_KEY = "search_only:"
"""``meta`` key prefix: ``search_only:RUN`` marks a run that ``gaitopt optimize`` made
(its episodes only; it plans no re-evaluations until ``gaitopt experiment`` plays it)."""


def counts_as_fall(fell: Any, reason: Any) -> bool:
    """Whether a stored trial counts as a fall: the robot fell, or the simulation became
    unstable (stores written before the trial function set ``fell`` for it say so only
    in ``reason``). ``FALL_SQL`` is the same test in SQL."""
    return bool(fell) or reason == "unstable"


FALL_SQL = "(fell=1 OR reason='unstable')"

SCHEMA = (
    """
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE runs (
    name TEXT PRIMARY KEY,
    configuration TEXT NOT NULL,
    source TEXT NOT NULL,
    identity TEXT NOT NULL,
    identity_hash TEXT NOT NULL,
    episodes_planned INTEGER NOT NULL,
    created_utc TEXT NOT NULL
);
CREATE TABLE episodes (
    run TEXT NOT NULL REFERENCES runs(name),
    episode INTEGER NOT NULL,
    status TEXT NOT NULL,
    n_trials INTEGER NOT NULL,
    best_x TEXT,
    best_mean REAL,
    best_samples INTEGER,
    optimizer_state TEXT,
    updated_utc TEXT NOT NULL,
    PRIMARY KEY (run, episode)
);
CREATE TABLE trials (
    run TEXT NOT NULL REFERENCES runs(name),
    phase TEXT NOT NULL,
    episode INTEGER NOT NULL,
    trial_index INTEGER,
    individual INTEGER,
    repetition INTEGER,
    x TEXT NOT NULL,
    params TEXT,
    seed INTEGER NOT NULL,
"""
    + outcome_sql()
    + """    outcome TEXT NOT NULL,
    duration_s REAL NOT NULL,
    worker TEXT NOT NULL,
    finished_utc TEXT NOT NULL
);
CREATE UNIQUE INDEX trials_search ON trials (run, episode, trial_index) WHERE phase = 'search';
CREATE UNIQUE INDEX trials_reeval ON trials (run, individual, repetition) WHERE phase = 'reeval';
CREATE TABLE individuals (
    run TEXT NOT NULL REFERENCES runs(name),
    individual INTEGER NOT NULL,
    episode INTEGER NOT NULL,
    rank INTEGER NOT NULL,
    x TEXT NOT NULL,
    params TEXT,
    episode_mean REAL NOT NULL,
    episode_samples INTEGER NOT NULL,
    PRIMARY KEY (run, individual)
);
"""
)

EXTRA_TABLE = "extra_reevals"
EXTRA_SCHEMA = (
    """
CREATE TABLE IF NOT EXISTS extra_reevals (
    run TEXT NOT NULL REFERENCES runs(name),
    kind TEXT NOT NULL,
    at_trials INTEGER NOT NULL,
    episode INTEGER NOT NULL,
    rank INTEGER NOT NULL,
    repetition INTEGER NOT NULL,
    x TEXT NOT NULL,
    params TEXT,
    seed INTEGER NOT NULL,
    chosen_mean REAL,
    chosen_samples INTEGER NOT NULL,
"""
    + outcome_sql()
    + """    outcome TEXT NOT NULL,
    duration_s REAL NOT NULL,
    worker TEXT NOT NULL,
    finished_utc TEXT NOT NULL,
    PRIMARY KEY (run, kind, at_trials, episode, rank, repetition)
)
"""
)
