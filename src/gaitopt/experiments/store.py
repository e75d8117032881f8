"""SQLite storage of runs, episodes, trials and re-evaluated individuals.

One file holds any number of *runs* (one configuration each). Every trial is a row,
committed on its own before its fitness is told to the optimiser, so a crash,
Ctrl-C or ``kill -9`` loses at most trials that were still running. WAL mode lets
``gaitopt status`` read while a run writes. Only the driver process opens the
database; workers never see it.

A store is opened with :func:`gaitopt.experiments.opening.open_store`, which refuses
a file that is no gaitopt database of this schema version
(:mod:`gaitopt.experiments.schema`) before anything is written to it; the values
read and written are those of :mod:`gaitopt.experiments.records`.

This module is long because :class:`Store` is one concept: every query of the
database's tables, each a short method, and the run lock that guards writing them.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import sqlite3
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from gaitopt.columns import OUTCOME_COLUMNS, stored_values
from gaitopt.experiments.config import PHYSICS_KEY, upgrade_identity
from gaitopt.experiments.records import (
    ExtraReeval,
    Individual,
    RunInfo,
    TrialRecord,
    utc_now,
    utc_seconds,
)
from gaitopt.experiments.schema import (
    EXTRA_SCHEMA,
    EXTRA_TABLE,
    FALL_SQL,
    SCHEMA,
    SCHEMA_VERSION,
    SEARCH,
    SEARCH_ONLY_KEY,
)


class StoreError(RuntimeError):
    """The database cannot be used as asked; the message says why. Nothing was written."""


def remove_created(created: Sequence[Path]) -> None:
    """Remove a database this process created (and its side files), then the folders
    made for it (innermost first, only while they are empty)."""
    if not created:
        return
    db, *folders = created
    for suffix in ("", "-wal", "-shm", "-journal", ".lock"):
        with contextlib.suppress(FileNotFoundError):
            db.with_name(db.name + suffix).unlink()
    for folder in folders:
        try:
            folder.rmdir()
        except OSError:
            break


class Store:
    """A connection to one database file; use :func:`open_store`."""

    def __init__(
        self, conn: sqlite3.Connection, path: Path, *, created: Sequence[Path] = ()
    ) -> None:
        self._conn = conn
        self.path = path
        self._created = tuple(created)

    def close(self) -> None:
        self._conn.close()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, exc_type: object, *rest: object) -> None:
        remove = False
        if exc_type is not None and self._created:
            try:  # a new database that holds no run yet: only what this call created
                remove = self._conn.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 0
            except sqlite3.Error:
                remove = False
        self.close()
        if remove:
            remove_created(self._created)

    @contextlib.contextmanager
    def exclusive(self) -> Iterator[None]:
        """Hold the database's run lock: one driver at a time writes trials.

        The lock is an ``flock`` on ``PATH.lock``; the system releases it when the
        process ends in any way, ``kill -9`` included.

        Raises:
            StoreError: another process holds it.
        """
        lock_path = self.path.with_name(self.path.name + ".lock")
        with open(lock_path, "a+") as lock:
            try:
                _flock_briefly_waiting(lock)
            except BlockingIOError:
                lock.seek(0)
                holder = lock.read().strip() or "?"
                raise StoreError(
                    f"{self.path}: another gaitopt process (pid {holder}) is running on this "
                    "database; wait for it or use another --db"
                ) from None
            lock.seek(0)
            lock.truncate()
            lock.write(str(os.getpid()))
            lock.flush()
            try:
                yield
            finally:
                fcntl.flock(lock, fcntl.LOCK_UN)

    def lock_holder(self) -> int | None:
        """The pid of the process that holds :meth:`exclusive` now; None if none does.

        Probes the ``flock`` without blocking and lets go at once (a shared lock, so a
        driver that starts in that instant waits for it in :meth:`exclusive` rather
        than being refused). Reads only; a missing lock file means no holder.
        """
        lock_path = self.path.with_name(self.path.name + ".lock")
        try:
            lock = open(lock_path)  # closed by the with block below
        except OSError:
            return None
        with lock:
            try:
                fcntl.flock(lock, fcntl.LOCK_SH | fcntl.LOCK_NB)
            except BlockingIOError:
                text = lock.read().strip()
                return int(text) if text.isdigit() else -1
            fcntl.flock(lock, fcntl.LOCK_UN)
            return None

    def ensure_schema(self) -> None:
        """Create the tables of schema version 1 (one commit) in a file that has no
        ``meta`` table yet; a file that has one is left as it is."""
        tables = {
            r[0] for r in self._conn.execute("SELECT name FROM sqlite_master WHERE type='table'")
        }
        if "meta" in tables:
            return
        with self._transaction():
            for statement in SCHEMA.split(";"):
                if statement.strip():
                    self._conn.execute(statement)
            self._conn.execute(
                "INSERT INTO meta (key, value) VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),)
            )

    def _transaction(self) -> _Transaction:
        return _Transaction(self._conn)

    @property
    def connection(self) -> sqlite3.Connection:
        """The open connection, for modules with tables of their own (``gaitopt.lab``)."""
        return self._conn

    def transaction(self) -> _Transaction:
        """``with store.transaction():`` one BEGIN IMMEDIATE ... COMMIT (ROLLBACK on error)."""
        return _Transaction(self._conn)

    @contextlib.contextmanager
    def snapshot(self) -> Iterator[None]:
        """``with store.snapshot():`` every read in the block sees one state of the file,
        even while a running experiment writes to it (a deferred read transaction in WAL
        mode); inside a transaction already, that one. Writes nothing."""
        if self._conn.in_transaction:
            yield
            return
        self._conn.execute("BEGIN")
        try:
            yield
        finally:
            self._conn.execute("COMMIT")

    # --- runs ---------------------------------------------------------------------------

    def register_run(
        self,
        name: str,
        configuration: str,
        source: str,
        identity: dict[str, Any],
        identity_hash: str,
        episodes_planned: int,
        *,
        search_only: bool = False,
    ) -> None:
        """Record a run, or check that a run of that name has the same configuration.

        ``search_only``: the command plays the episodes only (``gaitopt optimize``). A
        new run is then marked as planning no re-evaluations (``RunInfo.search_only``);
        a command that plays the protocol (``gaitopt experiment``) takes the mark away.

        Raises:
            StoreError: a run called ``name`` exists with another configuration.
        """
        key = SEARCH_ONLY_KEY + name
        if not self.check_run(name, identity, identity_hash):
            with self._transaction():
                self._conn.execute(
                    "INSERT INTO runs VALUES (?, ?, ?, ?, ?, ?, ?)",
                    (
                        name,
                        configuration,
                        source,
                        json.dumps(identity, sort_keys=True),
                        identity_hash,
                        episodes_planned,
                        utc_now(),
                    ),
                )
                if search_only:
                    self._conn.execute("INSERT OR REPLACE INTO meta VALUES (?, '1')", (key,))
            return
        with self._transaction():
            self._conn.execute(
                "UPDATE runs SET episodes_planned = MAX(episodes_planned, ?) WHERE name=?",
                (episodes_planned, name),
            )
            if not search_only:
                self._conn.execute("DELETE FROM meta WHERE key=?", (key,))

    def check_run(self, name: str, identity: dict[str, Any], identity_hash: str) -> bool:
        """Whether a run called ``name`` is stored; reads only.

        Raises:
            StoreError: it is, with another configuration (the message names the
                changed fields).
        """
        row = self._conn.execute(
            "SELECT identity, identity_hash FROM runs WHERE name=?", (name,)
        ).fetchone()
        if row is None:
            return False
        stored = upgrade_identity(json.loads(row[0]))
        differences = identity_differences(stored, identity)
        if row[1] != identity_hash and differences:
            raise StoreError(
                f"{self.path}: run {name!r} was recorded with a different configuration "
                f"(changed: {', '.join(differences)}){_model_hint(stored, identity)}; "
                "rename the configuration or use another --db"
            )
        return True

    def runs(self) -> list[RunInfo]:
        """Every run with its counts, in the order they were created.

        One grouped pass over each table for all runs together (a query per run would
        scan the trials once per run: the trials have no index by run alone).
        """
        infos: dict[str, RunInfo] = {}
        for name, configuration, source, identity, planned in self._conn.execute(
            "SELECT name, configuration, source, identity, episodes_planned FROM runs "
            "ORDER BY created_utc, rowid"
        ).fetchall():
            identity = upgrade_identity(json.loads(identity))
            infos[name] = RunInfo(name, configuration, source, identity, planned)
        for name, status in self._conn.execute("SELECT run, status FROM episodes"):
            if name in infos:
                infos[name].episodes_started += 1
                infos[name].episodes_done += status == "done"
        for name, phase, episode, count, best in self._conn.execute(
            "SELECT run, phase, episode, COUNT(*), MAX(fitness) FROM trials "
            "GROUP BY run, phase, episode"
        ):
            info = infos.get(name)
            if info is None:
                continue
            if phase == SEARCH:
                info.search_trials += count
                info.episode_trials[episode] = count
                if info.best_search_fitness is None or best > info.best_search_fitness:
                    info.best_search_fitness = best
            else:
                info.reeval_trials += count
        for name, count in self._conn.execute("SELECT run, COUNT(*) FROM individuals GROUP BY run"):
            if name in infos:
                infos[name].individuals = count
        for (key,) in self._conn.execute(
            "SELECT key FROM meta WHERE substr(key, 1, ?) = ?",
            (len(SEARCH_ONLY_KEY), SEARCH_ONLY_KEY),
        ):
            info = infos.get(key[len(SEARCH_ONLY_KEY) :])
            if info is not None:
                info.search_only = True
        if self.has_extra_reevals():
            for name, count in self._conn.execute(
                "SELECT run, COUNT(*) FROM extra_reevals GROUP BY run"
            ):
                if name in infos:
                    infos[name].extra_reevals = count
        return list(infos.values())

    def run_identity(self, name: str) -> dict[str, Any] | None:
        """The identity ``name`` was registered with (upgraded); None if no such run."""
        row = self._conn.execute("SELECT identity FROM runs WHERE name=?", (name,)).fetchone()
        return None if row is None else upgrade_identity(json.loads(row[0]))

    # --- episodes -----------------------------------------------------------------------

    def episode_status(self, run: str) -> dict[int, str]:
        return dict(self._conn.execute("SELECT episode, status FROM episodes WHERE run=?", (run,)))

    def set_episode(
        self,
        run: str,
        episode: int,
        status: str,
        n_trials: int,
        *,
        best_x: Sequence[float] | None = None,
        best_mean: float | None = None,
        best_samples: int | None = None,
        optimizer_state: Any = None,
        individuals: Sequence[Individual] = (),
    ) -> None:
        """Write an episode's state (and, when it is done, its K best) in one commit."""
        with self._transaction():
            self._conn.execute(
                "INSERT OR REPLACE INTO episodes VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (
                    run,
                    episode,
                    status,
                    n_trials,
                    None if best_x is None else json.dumps([float(v) for v in best_x]),
                    best_mean,
                    best_samples,
                    None if optimizer_state is None else json.dumps(optimizer_state),
                    utc_now(),
                ),
            )
            for ind in individuals:
                self._conn.execute(
                    "INSERT INTO individuals VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                    (
                        run,
                        ind.individual,
                        ind.episode,
                        ind.rank,
                        json.dumps(list(ind.x)),
                        None if ind.params is None else json.dumps(ind.params),
                        ind.episode_mean,
                        ind.episode_samples,
                    ),
                )

    def episode_best(self, run: str, episode: int) -> tuple[list[float], float, int] | None:
        row = self._conn.execute(
            "SELECT best_x, best_mean, best_samples FROM episodes WHERE run=? AND episode=?",
            (run, episode),
        ).fetchone()
        if row is None or row[0] is None:
            return None
        return json.loads(row[0]), row[1], row[2]

    def individuals(self, run: str, episode: int | None = None) -> list[Individual]:
        query = (
            "SELECT individual, episode, rank, x, params, episode_mean, episode_samples "
            "FROM individuals WHERE run=?"
        )
        args: tuple[Any, ...] = (run,)
        if episode is not None:
            query += " AND episode=?"
            args = (run, episode)
        return [
            Individual(i, e, r, tuple(json.loads(x)), m, n, None if p is None else json.loads(p))
            for i, e, r, x, p, m, n in self._conn.execute(query + " ORDER BY individual", args)
        ]

    # --- trials -------------------------------------------------------------------------

    def record_trial(self, run: str, trial: TrialRecord) -> None:
        """Store one trial and commit it."""
        o = trial.outcome
        values = stored_values(o)
        with self._transaction():
            self._conn.execute(
                "INSERT INTO trials (run, phase, episode, trial_index, individual, repetition, x, "
                "params, seed, " + ", ".join(OUTCOME_COLUMNS) + ", outcome, duration_s, worker, "
                "finished_utc) VALUES (" + ", ".join("?" * 21) + ")",
                (
                    run,
                    trial.phase,
                    trial.episode,
                    trial.trial_index,
                    trial.individual,
                    trial.repetition,
                    json.dumps([float(v) for v in trial.x]),
                    None if trial.params is None else json.dumps(trial.params),
                    int(trial.seed),
                    *values,
                    json.dumps(o, sort_keys=True, default=_jsonable),
                    trial.duration_s,
                    trial.worker,
                    utc_now(),
                ),
            )

    def search_trials(self, run: str, episode: int) -> dict[int, TrialRecord]:
        """The stored trials of one episode by trial index."""
        rows = self._conn.execute(
            "SELECT trial_index, x, params, seed, outcome, duration_s, worker FROM trials "
            "WHERE run=? AND phase='search' AND episode=? ORDER BY trial_index",
            (run, episode),
        )
        return {
            i: TrialRecord(
                SEARCH,
                episode,
                tuple(json.loads(x)),
                s,
                json.loads(o),
                d,
                w,
                trial_index=i,
                params=None if p is None else json.loads(p),
            )
            for i, x, p, s, o, d, w in rows
        }

    def mean_duration_s(self, run: str, phase: str) -> float | None:
        """The mean wall time of ``run``'s stored trials of ``phase`` (``search`` or
        ``reeval``, the protocol's re-evaluations), in seconds; None without any."""
        row = self._conn.execute(
            "SELECT AVG(duration_s) FROM trials WHERE run=? AND phase=?", (run, phase)
        ).fetchone()
        return None if row is None or row[0] is None else float(row[0])

    def reeval_fitness(self, run: str) -> dict[tuple[int, int], float]:
        """Fitness of the stored re-evaluations by (individual, repetition)."""
        return {
            (i, r): f
            for i, r, f in self._conn.execute(
                "SELECT individual, repetition, fitness FROM trials WHERE run=? AND phase='reeval'",
                (run,),
            )
        }

    def recent_trial_times(self, window_s: float = 600.0, most: int = 5000) -> list[float]:
        """When the latest trials were stored (UTC epoch seconds, newest first): those
        within ``window_s`` of the newest, at most ``most``; [] for a store without trials.

        In the order they were written (rowid), every run together: what a running
        driver's rate is read from (``gaitopt status``).
        """
        times = []
        for (utc,) in self._conn.execute(
            "SELECT finished_utc FROM trials ORDER BY rowid DESC LIMIT ?", (most,)
        ):
            t = utc_seconds(utc)
            if times and times[0] - t > window_s:
                break
            times.append(t)
        return times

    def reeval_falls(self, run: str) -> set[tuple[int, int]]:
        """The stored re-evaluations in which the robot fell (or the simulation became
        unstable), as (individual, repetition)."""
        return {
            (i, r)
            for i, r in self._conn.execute(
                "SELECT individual, repetition FROM trials WHERE run=? AND phase='reeval' "
                f"AND {FALL_SQL}",
                (run,),
            )
        }

    def iter_trials(self, run: str | None = None) -> Iterator[dict[str, Any]]:
        """Every stored trial as a flat dict (for export), ordered by run and position.

        ``run``: that run's trials only.
        """
        yield from self._flat_rows(
            "run, phase, episode, trial_index, individual, repetition, x, params, seed",
            "trials",
            "run, phase DESC, episode, trial_index, individual, repetition",
            run,
        )

    def _flat_rows(
        self, place: str, table: str, order: str, run: str | None
    ) -> Iterator[dict[str, Any]]:
        """The rows of a trial table as dicts: the ``place`` columns, the outcome's, then
        duration, worker and time stamp; of ``run`` only (all: None), ordered by ``order``."""
        where, args = ("", ()) if run is None else ("WHERE run=? ", (run,))
        cursor = self._conn.execute(
            f"SELECT {place}, {', '.join(OUTCOME_COLUMNS)}, duration_s, worker, finished_utc "
            f"FROM {table} {where}ORDER BY {order}",
            args,
        )
        names = [d[0] for d in cursor.description]
        for row in cursor:
            yield dict(zip(names, row, strict=True))

    # --- extra re-evaluations (gaitopt reevaluate) -------------------------------------

    def has_extra_reevals(self) -> bool:
        """Whether the file has the ``extra_reevals`` table (reads only)."""
        row = self._conn.execute(
            "SELECT COUNT(*) FROM sqlite_master WHERE type='table' AND name=?", (EXTRA_TABLE,)
        ).fetchone()
        return bool(row[0])

    def ensure_extra_reevals(self) -> None:
        """Create the ``extra_reevals`` table if the file lacks it (one commit, or part of
        the transaction in progress)."""
        if self.has_extra_reevals():
            return
        if self._conn.in_transaction:
            self._conn.execute(EXTRA_SCHEMA)
            return
        with self._transaction():
            self._conn.execute(EXTRA_SCHEMA)

    def record_extra_reeval(self, run: str, trial: ExtraReeval) -> None:
        """Store one extra re-evaluation and commit it (:meth:`ensure_extra_reevals` first)."""
        o = trial.outcome
        values = stored_values(o)
        columns = (
            "run, kind, at_trials, episode, rank, repetition, x, params, seed, chosen_mean, "
            "chosen_samples, " + ", ".join(OUTCOME_COLUMNS) + ", outcome, "
            "duration_s, worker, finished_utc"
        )
        with self._transaction():
            self._conn.execute(
                f"INSERT INTO extra_reevals ({columns}) VALUES ({', '.join('?' * 23)})",
                (
                    run,
                    trial.kind,
                    trial.at_trials,
                    trial.episode,
                    trial.rank,
                    trial.repetition,
                    json.dumps([float(v) for v in trial.x]),
                    None if trial.params is None else json.dumps(trial.params),
                    int(trial.seed),
                    trial.chosen_mean,
                    trial.chosen_samples,
                    *values,
                    json.dumps(o, sort_keys=True, default=_jsonable),
                    trial.duration_s,
                    trial.worker,
                    utc_now(),
                ),
            )

    def iter_extra_reevals(self, run: str | None = None) -> Iterator[dict[str, Any]]:
        """Every stored extra re-evaluation as a flat dict (for export), ordered by run,
        kind, n, episode, rank and repetition; none in a file without the table.

        ``run``: that run's only.
        """
        if not self.has_extra_reevals():
            return
        yield from self._flat_rows(
            "run, kind, at_trials, episode, rank, repetition, x, params, seed, chosen_mean, "
            "chosen_samples",
            EXTRA_TABLE,
            "run, kind, at_trials, episode, rank, repetition",
            run,
        )

    def extra_reevals(
        self, run: str, kind: str | None = None, at_trials: int | None = None
    ) -> list[ExtraReeval]:
        """The stored extra re-evaluations of ``run`` (of one kind and n, if given), ordered
        by kind, n, episode, rank and repetition; none in a file without the table.

        The protocol's own re-evaluations (top-k at the run's budget) are not in it;
        ``gaitopt.experiments.reevaluate.reevaluated`` reads both.
        """
        if not self.has_extra_reevals():
            return []
        query = (
            "SELECT kind, at_trials, episode, rank, repetition, x, seed, outcome, chosen_mean, "
            "chosen_samples, params, duration_s, worker FROM extra_reevals "
            "WHERE run=?"
        )
        args: list[Any] = [run]
        if kind is not None:
            query += " AND kind=?"
            args.append(kind)
        if at_trials is not None:
            query += " AND at_trials=?"
            args.append(at_trials)
        rows = self._conn.execute(
            query + " ORDER BY kind, at_trials, episode, rank, repetition", args
        )
        return [
            ExtraReeval(
                k,
                n,
                e,
                r,
                rep,
                tuple(json.loads(x)),
                s,
                json.loads(o),
                m,
                c,
                None if p is None else json.loads(p),
                d,
                w,
            )
            for k, n, e, r, rep, x, s, o, m, c, p, d, w in rows
        ]


def _flock_briefly_waiting(lock: Any, wait_s: float = 0.5) -> None:
    """Take ``lock`` exclusively; retry for ``wait_s`` (a status probe holds it for
    microseconds), then raise BlockingIOError as a non-blocking ``flock`` does."""
    deadline = time.monotonic() + wait_s
    while True:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return
        except BlockingIOError:
            if time.monotonic() >= deadline:
                raise
            time.sleep(0.02)


class _Transaction:
    """``with`` block around BEGIN IMMEDIATE ... COMMIT (ROLLBACK on error)."""

    def __init__(self, conn: sqlite3.Connection) -> None:
        self._conn = conn

    def __enter__(self) -> None:
        self._conn.execute("BEGIN IMMEDIATE")

    def __exit__(self, exc_type: object, *rest: object) -> None:
        self._conn.execute("ROLLBACK" if exc_type else "COMMIT")


def _jsonable(value: Any) -> Any:
    if hasattr(value, "item"):
        return value.item()
    if hasattr(value, "tolist"):
        return value.tolist()
    return str(value)


def _model_hint(stored: dict[str, Any], new: dict[str, Any]) -> str:
    """What to say when only the physics model differs: how to resume the old run."""
    old_steps = stored.get("trial", {}).get(PHYSICS_KEY)
    if old_steps is None or old_steps == new.get("trial", {}).get(PHYSICS_KEY):
        return ""
    return (
        f" (its trials were simulated with {PHYSICS_KEY} = {old_steps}; to continue it, "
        f"set trial.{PHYSICS_KEY} = {old_steps} in its configuration)"
    )


def identity_differences(old: Any, new: Any, prefix: str = "") -> list[str]:
    """Dotted names of the fields where two identity dicts differ.

    Lists of tables of equal length (a declared space's parameters) are compared entry
    by entry, each named by its ``name``: ``space.parameters.foot_rise.high``.
    """
    if isinstance(old, dict) and isinstance(new, dict):
        out: list[str] = []
        for key in sorted(set(old) | set(new)):
            out += identity_differences(old.get(key), new.get(key), f"{prefix}{key}.")
        return out
    if (
        isinstance(old, list)
        and isinstance(new, list)
        and len(old) == len(new)
        and all(isinstance(v, dict) for v in old + new)
    ):
        out = []
        for i, (a, b) in enumerate(zip(old, new, strict=True)):
            label = a.get("name") if a.get("name") == b.get("name") else None
            out += identity_differences(a, b, f"{prefix}{label or i + 1}.")
        return out
    return [] if old == new else [prefix.rstrip(".")]
