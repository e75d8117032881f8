"""SQLite storage of runs, episodes, trials and re-evaluated individuals.

One file holds any number of *runs* (one configuration each). Every trial is a row,
committed on its own before its fitness is told to the optimiser, so a crash,
Ctrl-C or ``kill -9`` loses at most trials that were still running. WAL mode lets
``gaitopt status`` read while a run writes. Only the driver process opens the
database; workers never see it.

A file of another schema version (or not a gaitopt database at all: an empty file, a
file whose tables lack a column or have others) is refused by :func:`open_store`
before anything is written to it.

The table ``extra_reevals`` (``gaitopt reevaluate``) is created on demand, by the
first command that writes to it (:meth:`Store.ensure_extra_reevals`); it only adds to
schema version 1, and a file without it reads as one without extra re-evaluations.
"""

from __future__ import annotations

import contextlib
import datetime
import fcntl
import functools
import json
import os
import sqlite3
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gaitopt.columns import OUTCOME_COLUMNS, outcome_sql, stored_values
from gaitopt.experiments.config import PHYSICS_KEY, upgrade_identity

SCHEMA_VERSION = 1
SEARCH = "search"
REEVAL = "reeval"
SEARCH_ONLY_KEY = "search_only:"
"""``meta`` key prefix: ``search_only:RUN`` marks a run that ``gaitopt optimize`` made
(its episodes only; it plans no re-evaluations until ``gaitopt experiment`` plays it)."""


def counts_as_fall(fell: Any, reason: Any) -> bool:
    """Whether a stored trial counts as a fall: the robot fell, or the simulation became
    unstable (stores written before the trial function set ``fell`` for it say so only
    in ``reason``). ``_FALL_SQL`` is the same test in SQL."""
    return bool(fell) or reason == "unstable"


_FALL_SQL = "(fell=1 OR reason='unstable')"

_SCHEMA = (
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
_EXTRA_SCHEMA = (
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


class StoreError(RuntimeError):
    """The database cannot be used as asked; the message says why. Nothing was written."""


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


def _utc() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


def utc_seconds(utc: str) -> float:
    """A time as the store writes it (``2026-12-17T18:27:46Z``) in UTC epoch seconds."""
    return datetime.datetime.fromisoformat(utc).timestamp()


def _connect_read_only(path: Path) -> sqlite3.Connection:
    """A connection that can neither write ``path`` nor leave files beside it.

    Without a ``-wal`` (or ``-journal``) file beside it every commit is in the file
    itself, and ``immutable`` reads it without creating the ``-wal`` and ``-shm``
    files a plain read-only reader of a WAL database leaves behind. With one (a run
    in progress, or one that was killed) the reader must see it, so it reads as
    WAL readers do.
    """
    uri = path.resolve().as_uri() + "?mode=ro"
    if not any(path.with_name(path.name + s).exists() for s in ("-wal", "-journal")):
        uri += "&immutable=1"
    return sqlite3.connect(uri, uri=True, isolation_level=None)


def _read_version(path: Path, tables: str = "") -> int | None:
    """Schema version of an existing file, read without writing to it; None for a file
    without tables. Its tables are checked against this gaitopt's (:func:`_check_tables`).
    """
    try:
        conn = _connect_read_only(path)
    except sqlite3.Error as exc:
        raise StoreError(f"{path}: cannot open: {exc}") from None
    try:
        names = {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        if not names:
            return None
        _check_intact(conn, path)
        if "meta" not in names:
            raise StoreError(f"{path}: not a gaitopt database (no schema version); left untouched")
        row = conn.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone()
        if row is None:
            raise StoreError(f"{path}: not a gaitopt database (no schema version); left untouched")
        version = int(row[0])
        if version == SCHEMA_VERSION:
            _check_tables(conn, path, names, tables)
        return version
    except sqlite3.DatabaseError as exc:
        raise StoreError(f"{path}: not an SQLite database ({exc}); left untouched") from None
    finally:
        conn.close()


_CORE_TABLES = ("meta", "runs", "episodes", "trials", "individuals")


@functools.lru_cache(maxsize=8)
def _reference_columns(schema: str) -> dict[str, tuple[tuple[Any, ...], ...]]:
    """Every table ``schema`` (CREATE TABLE statements) creates -> its ``PRAGMA
    table_info`` rows (position, name, type, not null, default, primary key)."""
    conn = sqlite3.connect(":memory:")
    try:
        for statement in schema.split(";"):
            if statement.strip():
                conn.execute(statement)
        names = [r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type='table'")]
        return {n: tuple(conn.execute(f"PRAGMA table_info('{n}')").fetchall()) for n in names}
    finally:
        conn.close()


def _check_tables(conn: sqlite3.Connection, path: Path, names: set[str], tables: str) -> None:
    """Raise StoreError unless the file has every table of schema version 1 with exactly
    its columns, and those of ``extra_reevals`` and of ``tables`` (a module's own, the
    lab's) that it has, too. A damage found here is found before anything is written
    (before a first trial, a first walk of the robot). Tables of other names are ignored.
    """
    missing = [n for n in _CORE_TABLES if n not in names]
    if missing:
        raise StoreError(
            f"{path}: damaged database (no table {', '.join(missing)}); left untouched "
            "(restore a copy, or use another --db)"
        )
    reference = _reference_columns(_SCHEMA + ";" + _EXTRA_SCHEMA + ";" + tables)
    for name, expected in reference.items():
        if name not in names:
            continue
        found = tuple(conn.execute(f"PRAGMA table_info('{name}')").fetchall())
        if found == expected:
            continue
        want, have = [c[1] for c in expected], [c[1] for c in found]
        if want == have:
            detail = "its columns have other types or constraints"
        else:
            lost = [c for c in want if c not in have]
            added = [c for c in have if c not in want]
            detail = "; ".join(
                part
                for part in (
                    f"no column {', '.join(lost)}" if lost else "",
                    f"unknown column {', '.join(added)}" if added else "",
                    "its columns in another order" if not lost and not added else "",
                )
                if part
            )
        raise StoreError(
            f"{path}: damaged database (table {name}: {detail}); left untouched "
            "(restore a copy, or use another --db)"
        )


def _is_empty_file(path: Path) -> bool:
    """A file of 0 bytes with no committed pages beside it in a ``-wal`` file."""
    if path.stat().st_size > 0:
        return False
    wal = path.with_name(path.name + "-wal")
    return not (wal.exists() and wal.stat().st_size > 0)


QUICK_CHECK_MAX_BYTES = 1 << 30
"""Files up to this size get SQLite's ``quick_check`` when opened (it reads the whole file)."""


def _check_intact(conn: sqlite3.Connection, path: Path) -> None:
    """Raise StoreError unless SQLite's own ``quick_check`` finds the file intact.

    Skipped for files over :data:`QUICK_CHECK_MAX_BYTES`, where it is not cheap.
    """
    if path.stat().st_size > QUICK_CHECK_MAX_BYTES:
        return
    rows = [r[0] for r in conn.execute("PRAGMA quick_check(3)")]
    if rows != ["ok"]:
        detail = "; ".join(" ".join(str(r).split()) for r in rows)  # one line
        raise StoreError(
            f"{path}: damaged database (SQLite's quick_check: {detail}); left untouched "
            "(restore a copy, or use another --db)"
        )


def open_store(
    path: Path | str, *, create: bool = True, read_only: bool = False, tables: str = ""
) -> Store:
    """Open (or create) the database at ``path``.

    An existing file must be a regular file holding a gaitopt database that SQLite's
    ``quick_check`` finds intact, whose tables have this gaitopt's columns (those of
    ``tables`` too, a module's own CREATE TABLE statements, where the file has them).
    An empty file (0 bytes) is no database: a copy that failed, a name mistyped onto
    another file; it is refused, not taken for a new database.

    With ``read_only`` the file must exist and nothing is ever written to it or
    created beside it (``status``, ``export``, ``report``, ``walk --run``, ``robot
    status``, ``experiment --dry-run``); a SQLite file without tables yet reads as an
    empty database, as a run would start it, and a file the user may only read works.

    A database this call creates is removed again (with the folders made for it and
    its lock file) when the ``with`` block around the store ends in an exception
    before any run was stored in it: a refused command leaves no file behind.

    Raises:
        StoreError: the file is missing (with ``create=False`` or ``read_only``), is
            empty, is no gaitopt database, is damaged, or has another schema version.
            The file is not modified.
    """
    path = Path(path)
    version = None
    created: list[Path] = []
    if path.exists() and not path.is_file():
        raise StoreError(f"{path}: not a regular file, so not a gaitopt database; left untouched")
    if path.exists():
        if _is_empty_file(path):
            raise StoreError(
                f"{path}: empty file (0 bytes), not a gaitopt database; left untouched "
                "(a copy that failed? remove it to start a new database there, or use "
                "another --db)"
            )
        version = _read_version(path, tables)
        if version is not None and version != SCHEMA_VERSION:
            raise StoreError(
                f"{path}: database has schema version {version}, this gaitopt uses "
                f"{SCHEMA_VERSION}; left untouched (use another --db)"
            )
    elif read_only or not create:
        raise StoreError(f"{path}: no such database")
    else:
        missing = [p for p in path.absolute().parents if not p.exists()]
        path.parent.mkdir(parents=True, exist_ok=True)
        if _create(path):
            created = [path, *missing]  # the file, then its new folders, innermost first
    if read_only:
        return _open_read_only(path, empty=version is None)
    try:
        conn = sqlite3.connect(path, isolation_level=None, timeout=30.0)
        conn.execute("PRAGMA journal_mode=WAL")
        conn.execute("PRAGMA synchronous=NORMAL")
        conn.execute("PRAGMA foreign_keys=ON")
    except sqlite3.Error as exc:
        _remove_created(created)
        raise StoreError(f"{path}: cannot open: {exc}") from None
    store = Store(conn, path, created=created)
    store._ensure_schema()
    return store


def _create(path: Path) -> bool:
    """Create an empty gaitopt database at ``path`` at once: made beside it under a
    temporary name, then linked into place, so no process ever sees a file there that
    is half made (an empty file, a schema without its version), whenever this one is
    killed. Returns False if another process created ``path`` first.

    Raises:
        StoreError: the folder cannot be written.
    """
    tmp = path.with_name(f".{path.name}.{os.getpid()}.new")
    try:
        conn = sqlite3.connect(tmp, isolation_level=None)
        try:
            conn.execute("PRAGMA journal_mode=WAL")
            Store(conn, tmp)._ensure_schema()
        finally:
            conn.close()
        _link_or_move(tmp, path)
    except FileExistsError:
        return False
    except (OSError, sqlite3.Error) as exc:
        raise StoreError(f"{path}: cannot create: {exc}") from None
    finally:
        for suffix in ("", "-wal", "-shm", "-journal"):
            with contextlib.suppress(FileNotFoundError):
                tmp.with_name(tmp.name + suffix).unlink()
    return True


def _link_or_move(tmp: Path, path: Path) -> None:
    """Put the file ``tmp`` at ``path``, which must not exist (FileExistsError): a hard
    link where the file system has them; else (FAT, some network shares) a rename
    after a last look, which a process creating ``path`` in that instant could race."""
    try:
        os.link(tmp, path)
    except FileExistsError:
        raise
    except OSError:
        if path.exists():
            raise FileExistsError(path) from None
        os.replace(tmp, path)


def _remove_created(created: Sequence[Path]) -> None:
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


def _open_read_only(path: Path, *, empty: bool) -> Store:
    """A store on ``path`` that refuses every write (``PRAGMA query_only``).

    ``empty``: the file has no tables yet; its store is an empty one in memory.
    """
    try:
        if empty:
            store = Store(sqlite3.connect(":memory:", isolation_level=None), path)
            store._ensure_schema()
        else:
            store = Store(_connect_read_only(path), path)
        store.connection.execute("PRAGMA query_only=ON")
    except sqlite3.Error as exc:
        raise StoreError(f"{path}: cannot open: {exc}") from None
    return store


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
            _remove_created(self._created)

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

    def _ensure_schema(self) -> None:
        tables = {
            r[0] for r in self._conn.execute("SELECT name FROM sqlite_master WHERE type='table'")
        }
        if "meta" in tables:
            return
        with self._transaction():
            for statement in _SCHEMA.split(";"):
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
                        _utc(),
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
                    _utc(),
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
                    _utc(),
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
                f"AND {_FALL_SQL}",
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
            self._conn.execute(_EXTRA_SCHEMA)
            return
        with self._transaction():
            self._conn.execute(_EXTRA_SCHEMA)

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
                    _utc(),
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
