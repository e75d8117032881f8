"""The lab's own tables in the experiment store: issued requests, discards, tracks.

The trials themselves are rows of the store's ``trials`` table like any other run's
(phase ``search``, episode 0), so ``gaitopt status`` and ``gaitopt export`` see them.
Next to them the lab keeps, in the same file:

- ``lab_issued``: each request when it was first handed out (``gaitopt robot next``),
  committed before the request file is written. A record needs an issued request.
- ``lab_discards``: the trials dropped with a reason (``gaitopt robot discard``); they
  are logged, not told to the optimiser, and the same request is issued again.
- ``lab_tracks``: the tracker's rows of each recorded trial (JSON arrays), the raw
  evidence behind its distance and time.

The tables are created on demand with ``CREATE TABLE IF NOT EXISTS`` by
``gaitopt robot start``; they only add to schema version 1, whose readers ignore them.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass

from gaitopt.experiments.store import Store
from gaitopt.lab.track import Track

_SCHEMA = """
CREATE TABLE IF NOT EXISTS lab_issued (
    run TEXT NOT NULL REFERENCES runs(name),
    trial_index INTEGER NOT NULL,
    x TEXT NOT NULL,
    params TEXT NOT NULL,
    seed INTEGER NOT NULL,
    issued_unix_s REAL NOT NULL,
    issued_utc TEXT NOT NULL,
    PRIMARY KEY (run, trial_index)
);
CREATE TABLE IF NOT EXISTS lab_discards (
    run TEXT NOT NULL REFERENCES runs(name),
    trial_index INTEGER NOT NULL,
    attempt INTEGER NOT NULL,
    why TEXT NOT NULL,
    discarded_utc TEXT NOT NULL,
    PRIMARY KEY (run, trial_index, attempt)
);
CREATE TABLE IF NOT EXISTS lab_tracks (
    run TEXT NOT NULL REFERENCES runs(name),
    trial_index INTEGER NOT NULL,
    heading_deg REAL NOT NULL,
    time_s TEXT NOT NULL,
    x_m TEXT NOT NULL,
    y_m TEXT NOT NULL,
    PRIMARY KEY (run, trial_index)
)
"""


@dataclass(frozen=True)
class Issued:
    """A request as first handed out."""

    trial_index: int
    x: tuple[float, ...]
    params: dict[str, float]
    seed: int
    issued_unix_s: float
    issued_utc: str


@dataclass(frozen=True)
class Discard:
    """A dropped attempt at a trial."""

    trial_index: int
    attempt: int
    why: str
    discarded_utc: str


def utc_now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


def has_tables(store: Store) -> bool:
    row = store.connection.execute(
        "SELECT COUNT(*) FROM sqlite_master WHERE type='table' AND name='lab_issued'"
    ).fetchone()
    return bool(row[0])


def ensure_tables(store: Store) -> None:
    """Create the lab's tables if the file has none yet (one commit)."""
    if has_tables(store):
        return
    with store.transaction():
        for statement in _SCHEMA.split(";"):
            if statement.strip():
                store.connection.execute(statement)


def issue(store: Store, run: str, issued: Issued) -> None:
    """Commit a request as handed out."""
    with store.transaction():
        store.connection.execute(
            "INSERT INTO lab_issued VALUES (?, ?, ?, ?, ?, ?, ?)",
            (
                run,
                issued.trial_index,
                json.dumps(list(issued.x)),
                json.dumps(issued.params),
                issued.seed,
                issued.issued_unix_s,
                issued.issued_utc,
            ),
        )


def issued(store: Store, run: str, trial_index: int) -> Issued | None:
    row = store.connection.execute(
        "SELECT trial_index, x, params, seed, issued_unix_s, issued_utc FROM lab_issued "
        "WHERE run=? AND trial_index=?",
        (run, trial_index),
    ).fetchone()
    if row is None:
        return None
    i, x, params, seed, unix_s, utc = row
    return Issued(i, tuple(json.loads(x)), json.loads(params), seed, unix_s, utc)


def last_issued_index(store: Store, run: str) -> int | None:
    row = store.connection.execute(
        "SELECT MAX(trial_index) FROM lab_issued WHERE run=?", (run,)
    ).fetchone()
    return row[0]


def add_discard(store: Store, run: str, trial_index: int, why: str) -> int:
    """Log a discarded attempt; return its attempt number (1 for the first)."""
    with store.transaction():
        (count,) = store.connection.execute(
            "SELECT COUNT(*) FROM lab_discards WHERE run=? AND trial_index=?", (run, trial_index)
        ).fetchone()
        store.connection.execute(
            "INSERT INTO lab_discards VALUES (?, ?, ?, ?, ?)",
            (run, trial_index, count + 1, why, utc_now()),
        )
    return count + 1


def discards(store: Store, run: str) -> list[Discard]:
    return [
        Discard(*row)
        for row in store.connection.execute(
            "SELECT trial_index, attempt, why, discarded_utc FROM lab_discards WHERE run=? "
            "ORDER BY trial_index, attempt",
            (run,),
        )
    ]


def discard_count(store: Store, run: str, trial_index: int) -> int:
    (count,) = store.connection.execute(
        "SELECT COUNT(*) FROM lab_discards WHERE run=? AND trial_index=?", (run, trial_index)
    ).fetchone()
    return int(count)


def save_track(store: Store, run: str, trial_index: int, track: Track, heading_deg: float) -> None:
    """Keep a trial's track (replacing one left by an interrupted record)."""
    with store.transaction():
        store.connection.execute(
            "INSERT OR REPLACE INTO lab_tracks VALUES (?, ?, ?, ?, ?, ?)",
            (
                run,
                trial_index,
                heading_deg,
                *(json.dumps([float(v) for v in a]) for a in (track.time_s, track.x_m, track.y_m)),
            ),
        )


def load_track(store: Store, run: str, trial_index: int) -> Track | None:
    import numpy as np

    row = store.connection.execute(
        "SELECT time_s, x_m, y_m FROM lab_tracks WHERE run=? AND trial_index=?",
        (run, trial_index),
    ).fetchone()
    if row is None:
        return None
    t, x, y = (np.array(json.loads(a), dtype=float) for a in row)
    return Track(t, x, y)
