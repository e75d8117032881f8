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
- ``lab_voids``: recorded trials taken back with a reason (``gaitopt robot void``):
  the whole trial row, its issued request and its track, as JSON, so nothing is
  lost; the trial itself leaves ``trials`` (and ``lab_issued``, ``lab_tracks``), so
  the optimiser, rebuilt by replay, never hears of it and the trial is issued again.

The tables are created on demand with ``CREATE TABLE IF NOT EXISTS`` by
``gaitopt robot start`` (``lab_voids`` by the first ``void``); they only add to
schema version 1, whose readers ignore them. Importing this module declares them to
the archive (:func:`gaitopt.experiments.archive.declare`), so that ``gaitopt export``
carries a robot run whole and ``gaitopt import`` creates them where it brings rows.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from typing import Any

from gaitopt.experiments import archive
from gaitopt.experiments.store import Store
from gaitopt.lab.track import Track

TABLES = ("lab_issued", "lab_discards", "lab_tracks", "lab_voids")
"""The lab's tables, in the order an archive writes them."""

# The lab's tables; ``open_store(path, tables=SCHEMA)`` checks those a file has against them.
SCHEMA = """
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
);
CREATE TABLE IF NOT EXISTS lab_voids (
    run TEXT NOT NULL REFERENCES runs(name),
    trial_index INTEGER NOT NULL,
    void INTEGER NOT NULL,
    why TEXT NOT NULL,
    voided_utc TEXT NOT NULL,
    trial TEXT NOT NULL,
    issued TEXT,
    track TEXT,
    PRIMARY KEY (run, trial_index, void)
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


def _has_table(store: Store, name: str) -> bool:
    row = store.connection.execute(
        "SELECT COUNT(*) FROM sqlite_master WHERE type='table' AND name=?", (name,)
    ).fetchone()
    return bool(row[0])


def has_tables(store: Store) -> bool:
    """Whether the file holds robot runs (``lab_issued``, made by ``robot start``)."""
    return _has_table(store, "lab_issued")


def ensure_tables(store: Store) -> None:
    """Create the lab's tables the file lacks (one commit; nothing if it has all)."""
    if all(_has_table(store, t) for t in TABLES):
        return
    with store.transaction():
        for statement in SCHEMA.split(";"):
            if statement.strip():
                store.connection.execute(statement)


archive.declare(archive.TableGroup(TABLES, ensure_tables))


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


# --- voids ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Void:
    """A recorded trial taken back (its ``void``-th time), with the reason and the trial."""

    trial_index: int
    void: int
    why: str
    voided_utc: str
    trial: dict[str, Any]


def void_count(store: Store, run: str, trial_index: int) -> int:
    """How often trial ``trial_index`` was voided (0 in a file without ``lab_voids``)."""
    if not _has_table(store, "lab_voids"):
        return 0
    (count,) = store.connection.execute(
        "SELECT COUNT(*) FROM lab_voids WHERE run=? AND trial_index=?", (run, trial_index)
    ).fetchone()
    return int(count)


def voids(store: Store, run: str) -> list[Void]:
    """Every void of ``run``, in trial order."""
    if not _has_table(store, "lab_voids"):
        return []
    return [
        Void(i, n, why, utc, json.loads(trial))
        for i, n, why, utc, trial in store.connection.execute(
            "SELECT trial_index, void, why, voided_utc, trial FROM lab_voids WHERE run=? "
            "ORDER BY trial_index, void",
            (run,),
        )
    ]


def _row(store: Store, query: str, args: tuple[Any, ...]) -> dict[str, Any] | None:
    cursor = store.connection.execute(query, args)
    row = cursor.fetchone()
    if row is None:
        return None
    return dict(zip([d[0] for d in cursor.description], row, strict=True))


def void_trials(store: Store, run: str, episode: int, reasons: dict[int, str]) -> None:
    """Take the recorded trials ``reasons`` names (index -> why) back, in one commit.

    Each trial's row, issued request and track move into ``lab_voids``; if its
    episode was done, it is open again (its K best are chosen again when it ends).
    """
    ensure_tables(store)
    conn = store.connection
    with store.transaction():
        for index, why in sorted(reasons.items()):
            where = (run, episode, index)
            trial = _row(
                store,
                "SELECT * FROM trials WHERE run=? AND phase='search' AND episode=? "
                "AND trial_index=?",
                where,
            )
            if trial is None:
                raise ValueError(f"trial index {index} of run {run!r} is not recorded")
            issued_row = _row(
                store, "SELECT * FROM lab_issued WHERE run=? AND trial_index=?", (run, index)
            )
            track_row = _row(
                store, "SELECT * FROM lab_tracks WHERE run=? AND trial_index=?", (run, index)
            )
            (count,) = conn.execute(
                "SELECT COUNT(*) FROM lab_voids WHERE run=? AND trial_index=?", (run, index)
            ).fetchone()
            conn.execute(
                "INSERT INTO lab_voids VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                (
                    run,
                    index,
                    count + 1,
                    why,
                    utc_now(),
                    json.dumps(trial),
                    None if issued_row is None else json.dumps(issued_row),
                    None if track_row is None else json.dumps(track_row),
                ),
            )
            conn.execute(
                "DELETE FROM trials WHERE run=? AND phase='search' AND episode=? AND trial_index=?",
                where,
            )
            conn.execute("DELETE FROM lab_issued WHERE run=? AND trial_index=?", (run, index))
            conn.execute("DELETE FROM lab_tracks WHERE run=? AND trial_index=?", (run, index))
        conn.execute(
            "UPDATE episodes SET status='running', best_x=NULL, best_mean=NULL, "
            "best_samples=NULL WHERE run=? AND episode=? AND status='done'",
            (run, episode),
        )
        conn.execute("DELETE FROM individuals WHERE run=? AND episode=?", (run, episode))
