"""Opening a gaitopt database: an existing file checked first, a new one made at once.

:func:`open_store` is the way to a :class:`gaitopt.experiments.store.Store`. A file of
another schema version (or not a gaitopt database at all: an empty file, a file whose
tables lack a column or have others, one SQLite's ``quick_check`` finds damaged) is
refused before anything is written to it. A new database is made beside its place
and linked into it, so no process ever sees one half made; a read-only open neither
writes the file nor leaves files beside it.
"""

from __future__ import annotations

import contextlib
import functools
import os
import sqlite3
from pathlib import Path
from typing import Any

from gaitopt.experiments.schema import EXTRA_SCHEMA, SCHEMA, SCHEMA_VERSION
from gaitopt.experiments.store import Store, StoreError, remove_created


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
    reference = _reference_columns(SCHEMA + ";" + EXTRA_SCHEMA + ";" + tables)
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
        remove_created(created)
        raise StoreError(f"{path}: cannot open: {exc}") from None
    store = Store(conn, path, created=created)
    store.ensure_schema()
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
            Store(conn, tmp).ensure_schema()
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


def _open_read_only(path: Path, *, empty: bool) -> Store:
    """A store on ``path`` that refuses every write (``PRAGMA query_only``).

    ``empty``: the file has no tables yet; its store is an empty one in memory.
    """
    try:
        if empty:
            store = Store(sqlite3.connect(":memory:", isolation_level=None), path)
            store.ensure_schema()
        else:
            store = Store(_connect_read_only(path), path)
        store.connection.execute("PRAGMA query_only=ON")
    except sqlite3.Error as exc:
        raise StoreError(f"{path}: cannot open: {exc}") from None
    return store
