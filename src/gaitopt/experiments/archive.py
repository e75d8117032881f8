"""A compact, complete copy of runs, small enough to commit, and reading it back.

``gaitopt export --out runs/fig2.jsonl.xz`` writes an *archive*: xz-compressed JSON lines
holding every row the store keeps about the chosen runs (``runs`` with identities
and hashes, ``episodes`` with optimiser states, ``trials``, ``individuals``, the
tables other layers declare (:func:`declare`: the lab's tables of robot runs), and
``extra_reevals`` of ``gaitopt reevaluate``; the tables beyond the first four only
where they hold rows of the runs);
``gaitopt import FILE --db DB`` puts them back
into a store, from which ``gaitopt experiment`` resumes as from the original::

    {"format": "gaitopt-archive", "version": 2, "schema_version": 1, "runs": [...], ...}
    {"table": "runs", "columns": ["name", ...], "rows": 7}
    ["pgrl2", "pgrl2", ...]                    one JSON array per row, 7 lines
    {"table": "episodes", ...}
    ...
    {"table": "trials", "columns": [...], "rows": 1234, "sha256": "..."}
    ["pgrl2", "search", ..., null, null, 1.23, ..., {"message": "", "wall_s": 1.2411}, 1.5654, ...]
    ...
    {"end": true, "rows": 1234}

Every value is written as SQLite holds it: integers and texts verbatim (the JSON
texts of ``x`` and optimiser states included), floats by Python's shortest
``repr``, which reads back to the same 64 bits; rows in their order in the file
(rowid). Format version 2 (written since version 1's 113 bytes per trial were
7.5 MB for Fig. 3) leaves out of the rows of ``trials``, ``individuals`` and
``extra_reevals`` what the run rebuilds exactly, and rounds two timings
(:mod:`gaitopt.experiments.archive_rows`):

- ``params`` is null where it is what the run's parameter set makes of ``x``, the
  seed null where it is the one the trial's place derives; else ``[VALUE]``, verbatim;
- ``outcome`` is the object of the keys the row's columns do not give (``wall_s``,
  ``message``, any other), or ``[TEXT]`` verbatim where that would not give the text
  back byte for byte;
- ``duration_s`` and the outcome's ``wall_s`` are rounded to 0.1 ms (4 decimals):
  the only values an import stores otherwise than the exporting store held them.

Each such table's header has the SHA-256 of its rows as they are imported (one
JSON array a line, as version 1 writes them): a gaitopt that rebuilds parameters
or seeds otherwise refuses the file. Version 1 archives (every cell as stored,
the timings unrounded) are still read. xz (LZMA, Python's ``lzma``) makes these
files about a quarter smaller than gzip does (measured on simulated trials) and
checks them with a CRC-64; it writes no time stamp, so the same content gives the
same bytes, and an archive of a store imported from a version 2 archive is that
archive, byte for byte.

Import is all or nothing (one transaction, under the run lock): a run the database
lacks is added; a run it holds with exactly the archive's rows is left as it is
(importing twice changes nothing; with a version 2 archive the database's rows are
compared as version 2 writes them, their timings rounded, so the archive goes back
into the store it came from); a run it holds with anything else (another
configuration, more or fewer trials, any other value) is refused and nothing is
written.

The module is about 600 lines because the format is one concept: writing and reading
share the table headers, the checksums and the version rules; the compact rows are
in :mod:`gaitopt.experiments.archive_rows`.
"""

from __future__ import annotations

import collections
import hashlib
import json
import lzma
import os
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gaitopt.experiments import archive_rows
from gaitopt.experiments.schema import EXTRA_TABLE, SCHEMA_VERSION
from gaitopt.experiments.store import Store, identity_differences

FORMAT = "gaitopt-archive"
VERSION = 2
"""The format version :func:`write` writes (``archive_rows``: compact trial rows)."""
READ_VERSIONS = (1, 2)
"""The format versions :func:`read` reads."""
SUFFIX = ".jsonl.xz"
XZ_PRESET = 6
"""xz's default level: 94 MiB of memory to compress, 9 MiB to read (its dictionary is 8 MiB).

Levels 8 and 9 (32 and 64 MiB dictionaries, 370 and 674 MiB to compress) make
Fig. 3's version 2 archive 7 % smaller (3.63 MB instead of 3.89); left as it is.
"""

STORE_TABLES = ("runs", "episodes", "trials", "individuals")
EXTRA_TABLES = (EXTRA_TABLE,)


@dataclass(frozen=True)
class TableGroup:
    """Tables a layer above the experiments keeps in the store, for archives to carry.

    Attributes:
        names: the tables, in the order an archive writes them; each has a ``run``
            column naming the run a row belongs to.
        ensure: creates those of the tables a store lacks (nothing if it has them all);
            called before an import writes rows into them.
    """

    names: tuple[str, ...]
    ensure: Callable[[Store], None]


_DECLARED: dict[tuple[str, ...], TableGroup] = {}


def declare(group: TableGroup) -> None:
    """Let archives carry ``group``'s tables: written after the store's own four and
    before ``extra_reevals``, groups in the order declared (the lab's, declared by
    :mod:`gaitopt.lab.journal` when it is imported). Declaring a group again changes
    nothing; a table no declared group names makes :func:`collect` refuse the store.
    """
    _DECLARED.setdefault(group.names, group)


def table_names() -> tuple[str, ...]:
    """Every table an archive carries, in the order it is written and inserted."""
    declared = tuple(name for group in _DECLARED.values() for name in group.names)
    return STORE_TABLES + declared + EXTRA_TABLES


_IGNORED_TABLES = {"meta"}  # the schema version travels in the header


class ArchiveError(RuntimeError):
    """The archive cannot be written, read or imported; the message says why.

    Nothing was written to the database (or, when exporting, no file was left).
    """


@dataclass(frozen=True)
class Table:
    """One table's rows in an archive.

    Attributes:
        name: the table, one of :func:`table_names`.
        columns: its column names, in the store's order.
        rows: one tuple per row, values as SQLite returns them.
    """

    name: str
    columns: tuple[str, ...]
    rows: tuple[tuple[Any, ...], ...]

    def of_run(self, run: str) -> list[tuple[Any, ...]]:
        """The rows of one run."""
        return self.of_runs({run})

    def of_runs(self, runs: set[str]) -> list[tuple[Any, ...]]:
        """The rows of some runs, in the archive's order."""
        key = self.columns.index(_run_column(self.name))
        return [r for r in self.rows if r[key] in runs]


@dataclass(frozen=True)
class Archive:
    """An archive in memory: its header and its tables (those it holds rows of)."""

    header: dict[str, Any]
    tables: tuple[Table, ...]

    @property
    def runs(self) -> list[str]:
        return list(self.header["runs"])

    def table(self, name: str) -> Table | None:
        return next((t for t in self.tables if t.name == name), None)

    def trial_count(self, run: str | None = None) -> int:
        trials = self.table("trials")
        if trials is None:
            return 0
        return len(trials.rows) if run is None else len(trials.of_run(run))


def _run_column(table: str) -> str:
    return "name" if table == "runs" else "run"


def _columns(store: Store, table: str) -> tuple[str, ...]:
    return tuple(r[1] for r in store.connection.execute(f"PRAGMA table_info({table})"))


def _tables(store: Store) -> set[str]:
    rows = store.connection.execute(
        "SELECT name FROM sqlite_master WHERE type='table' AND name NOT LIKE 'sqlite_%'"
    )
    return {r[0] for r in rows}


def collect(store: Store, runs: Sequence[str] | None = None) -> Archive:
    """Read the rows of ``runs`` (default: every run) from ``store`` in one snapshot.

    Raises:
        ArchiveError: a named run is not stored, or the store has a table no archive
            knows (it would be lost on import).
    """
    conn = store.connection
    present = _tables(store)
    known = table_names()
    unknown = sorted(present - set(known) - _IGNORED_TABLES)
    if unknown:
        raise ArchiveError(
            f"{store.path}: table(s) {', '.join(unknown)} unknown to this gaitopt's archive; "
            "nothing written"
        )
    in_transaction = conn.in_transaction
    if not in_transaction:
        conn.execute("BEGIN")  # one snapshot even while a run writes (WAL)
    try:
        stored = [r[0] for r in conn.execute("SELECT name FROM runs ORDER BY created_utc, rowid")]
        if runs is None:
            chosen = stored
        else:
            missing = [r for r in runs if r not in stored]
            if missing:
                raise ArchiveError(f"{store.path}: no run called {missing[0]!r}")
            chosen = [r for r in stored if r in set(runs)]
        tables = []
        for name in known:
            if name not in present:
                continue
            columns = _columns(store, name)
            marks = ", ".join("?" * len(chosen))
            rows = conn.execute(
                f"SELECT {', '.join(columns)} FROM {name} "
                f"WHERE {_run_column(name)} IN ({marks}) ORDER BY rowid",
                chosen,
            ).fetchall()
            if rows or name in STORE_TABLES:
                tables.append(Table(name, columns, tuple(rows)))
    finally:
        if not in_transaction:
            conn.execute("COMMIT")
    header = {
        "format": FORMAT,
        "version": VERSION,
        "schema_version": SCHEMA_VERSION,
        "runs": chosen,
    }
    archive = Archive(header, tuple(tables))
    header["summary"] = {run: summary(archive, run) for run in chosen}
    return archive


def summary(archive: Archive, run: str) -> dict[str, Any]:
    """Where a run stands, for people reading the header (``xzcat FILE | head -1``).

    Episodes done / planned, search and re-evaluation trials, K and R. Import does
    not read it.
    """
    tables = {t.name: t for t in archive.tables}
    run_row = dict(zip(tables["runs"].columns, tables["runs"].of_run(run)[0], strict=True))
    protocol = json.loads(run_row["identity"]).get("protocol", {})
    episodes = tables["episodes"]
    status = episodes.columns.index("status")
    phase = tables["trials"].columns.index("phase")
    trials = tables["trials"].of_run(run)
    return {
        "episodes_done": sum(r[status] == "done" for r in episodes.of_run(run)),
        "episodes_planned": run_row["episodes_planned"],
        "search_trials": sum(r[phase] == "search" for r in trials),
        "reeval_trials": sum(r[phase] == "reeval" for r in trials),
        "top_k": protocol.get("top_k"),
        "reevals": protocol.get("reevals"),
    }


def _lines(archive: Archive, version: int) -> Iterator[str]:
    yield _dumps({**archive.header, "version": version})
    codecs = _codecs(archive) if version >= 2 else {}
    total = 0
    for table in archive.tables:
        head: dict[str, Any] = {
            "table": table.name,
            "columns": list(table.columns),
            "rows": len(table.rows),
        }
        codec = codecs.get(table.name)
        if codec is None:
            yield _dumps(head)
            for row in table.rows:
                yield _dumps(list(row))
        else:
            rows = [archive_rows.as_archived(table.columns, r) for r in table.rows]
            head["sha256"] = _rows_hash(rows)
            yield _dumps(head)
            for row in rows:
                yield _dumps(codec.encode(row))
        total += len(table.rows)
    yield _dumps({"end": True, "rows": total})


def _codecs(archive: Archive) -> dict[str, archive_rows.RowCodec]:
    """The version 2 codec of each table written compactly (with what rebuilds its runs)."""
    rebuild = archive_rows.rebuilders(_identities(archive.table("runs")))
    return {
        t.name: archive_rows.RowCodec(t.name, t.columns, rebuild)
        for t in archive.tables
        if t.name in archive_rows.ENCODED_TABLES
    }


def _identities(runs: Table | None) -> dict[str, str]:
    """Each run's stored identity text (none without a runs table that has them)."""
    if runs is None or "identity" not in runs.columns:
        return {}
    at = runs.columns.index("identity")
    return {r[0]: r[at] for r in runs.rows}


def _rows_hash(rows: Iterable[Sequence[Any]]) -> str:
    """SHA-256 of rows as version 1 writes them (one JSON array a line), as imported."""
    digest = hashlib.sha256()
    for row in rows:
        digest.update(_dumps(list(row)).encode("utf-8") + b"\n")
    return digest.hexdigest()


def _dumps(value: Any) -> str:
    return json.dumps(value, separators=(",", ":"), ensure_ascii=False)


def write(archive: Archive, out: Path | str, *, version: int = VERSION) -> int:
    """Write ``archive`` to ``out`` (atomically: a new file, then renamed); returns its bytes.

    ``version``: the format version, one of :data:`READ_VERSIONS` (1 for tests and
    for an older gaitopt to read: every cell as stored, the timings unrounded).
    """
    if version not in READ_VERSIONS:
        raise ValueError(f"archive format version {version!r}; this gaitopt writes {READ_VERSIONS}")
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f"{out.name}.{os.getpid()}.tmp")  # mode as umask says, unlike mkstemp
    try:
        with lzma.open(tmp, "wb", preset=XZ_PRESET) as xz:
            for line in _lines(archive, version):
                xz.write(line.encode("utf-8") + b"\n")
        os.replace(tmp, out)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return out.stat().st_size


def read(path: Path | str) -> Archive:
    """Read and check an archive.

    Raises:
        ArchiveError: the file is missing, no archive, truncated, of another format
            version or schema version, or inconsistent (rows of runs it does not list).
    """
    path = Path(path)
    try:
        with lzma.open(path, "rt", encoding="utf-8") as f:
            return _parse(path, f)
    except FileNotFoundError:
        raise ArchiveError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise ArchiveError(f"{path}: is a directory, not an archive") from None
    except (OSError, EOFError, lzma.LZMAError, UnicodeDecodeError) as exc:
        raise ArchiveError(f"{path}: not a gaitopt archive (xz: {exc})") from None


def _parse(path: Path, lines: Iterable[str]) -> Archive:
    it = iter(lines)
    n = 0

    def next_value(what: str) -> Any:
        nonlocal n
        try:
            line = next(it)
        except StopIteration:
            raise ArchiveError(f"{path}: truncated (ends before {what})") from None
        n += 1
        try:
            return json.loads(line)
        except json.JSONDecodeError as exc:
            raise ArchiveError(f"{path}: line {n}: not JSON ({exc.msg})") from None

    header = next_value("its header")
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise ArchiveError(f"{path}: not a gaitopt archive (no {FORMAT!r} header)")
    version = header.get("version")
    if version not in READ_VERSIONS:
        raise ArchiveError(
            f"{path}: archive format version {version!r}, this gaitopt reads "
            f"{' and '.join(map(str, READ_VERSIONS))}"
        )
    if header.get("schema_version") != SCHEMA_VERSION:
        raise ArchiveError(
            f"{path}: archive of store schema version {header.get('schema_version')!r}, this "
            f"gaitopt uses {SCHEMA_VERSION}"
        )
    runs = header.get("runs")
    if not isinstance(runs, list) or not all(isinstance(r, str) for r in runs):
        raise ArchiveError(f"{path}: header has no list of runs")
    known = table_names()
    tables: list[Table] = []
    rebuild: dict[str, archive_rows.RunRebuild | None] | None = None
    total = 0
    while True:
        head = next_value("its end marker")
        if isinstance(head, dict) and head.get("end") is True:
            if head.get("rows") != total:
                raise ArchiveError(
                    f"{path}: end marker counts {head.get('rows')!r} rows, read {total}"
                )
            break
        if not isinstance(head, dict) or head.get("table") not in known:
            raise ArchiveError(f"{path}: line {n}: expected a table header, got {str(head)[:60]}")
        name, columns, count = head["table"], head.get("columns"), head.get("rows")
        if any(t.name == name for t in tables):
            raise ArchiveError(f"{path}: line {n}: table {name!r} twice")
        if not isinstance(columns, list) or _run_column(name) not in columns:
            raise ArchiveError(f"{path}: line {n}: table {name!r} without its columns")
        if not isinstance(count, int) or count < 0:
            raise ArchiveError(f"{path}: line {n}: table {name!r} without its row count")
        key = columns.index(_run_column(name))
        rows = []
        for _ in range(count):
            row = next_value(f"the {count} rows of {name!r}")
            if not isinstance(row, list) or len(row) != len(columns):
                raise ArchiveError(f"{path}: line {n}: a row of {name!r} with the wrong columns")
            if row[key] not in runs:
                raise ArchiveError(
                    f"{path}: line {n}: a row of run {row[key]!r}, not in the header"
                )
            rows.append(tuple(row))
        if name == "runs":
            for row in rows:
                _check_identity(path, dict(zip(columns, row, strict=True)))
        if version >= 2 and name in archive_rows.ENCODED_TABLES:
            if rebuild is None:  # the runs table comes first
                runs_table = next((t for t in tables if t.name == "runs"), None)
                rebuild = archive_rows.rebuilders(_identities(runs_table))
            rows = _decoded(path, head, rows, rebuild, first_line=n - count + 1)
        tables.append(Table(name, tuple(columns), tuple(rows)))
        total += count
    for extra in it:
        if extra.strip():
            raise ArchiveError(f"{path}: text after the end marker")
    archive = Archive(header, tuple(tables))
    named = archive.table("runs")
    listed = sorted(r[0] for r in named.rows) if named else []
    if listed != sorted(runs):
        raise ArchiveError(f"{path}: the runs table does not hold the runs of the header")
    return archive


def _decoded(
    path: Path,
    head: dict[str, Any],
    cells: Sequence[Sequence[Any]],
    rebuild: dict[str, archive_rows.RunRebuild | None],
    first_line: int,
) -> list[tuple[Any, ...]]:
    """The rows version 2 ``cells`` of the table ``head`` stand for, checked against its hash.

    ``rebuild``: what rebuilds each run's cells; ``first_line``: the line of the first row.
    """
    name = head["table"]
    try:
        codec = archive_rows.RowCodec(name, head["columns"], rebuild)
    except archive_rows.RowError as exc:
        raise ArchiveError(f"{path}: line {first_line - 1}: {exc}") from None
    rows = []
    for i, row in enumerate(cells):
        try:
            rows.append(codec.decode(row))
        except archive_rows.RowError as exc:
            raise ArchiveError(f"{path}: line {first_line + i}: {name!r}: {exc}") from None
    if _rows_hash(rows) != head.get("sha256"):
        raise ArchiveError(
            f"{path}: the rows of {name!r} do not read back as they were written (edited, or "
            "rebuilt otherwise: this gaitopt maps x to gait parameters, or derives seeds, "
            "otherwise than the one that wrote it); not imported"
        )
    return rows


def _check_identity(path: Path, run: dict[str, Any]) -> None:
    """The run's identity must be a JSON object whose hash is the stored one."""
    try:
        identity = json.loads(run["identity"])
    except (TypeError, json.JSONDecodeError):
        identity = None
    if not isinstance(identity, dict) or identity_hash(identity) != run["identity_hash"]:
        raise ArchiveError(
            f"{path}: run {run['name']!r}: its configuration does not match its hash "
            "(edited or damaged); not imported"
        )


def identity_hash(identity: dict[str, Any]) -> str:
    """The hash the store keeps of a run's identity (as the engine and the lab make it)."""
    text = json.dumps(identity, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


@dataclass(frozen=True)
class Imported:
    """What :func:`import_into` did with one run: ``added`` or ``identical``."""

    run: str
    action: str
    rows: int


def import_into(store: Store, archive: Archive, source: str = "the archive") -> list[Imported]:
    """Put the archive's runs into ``store``; all or nothing, in one transaction.

    The caller holds the run lock (``store.exclusive()``).

    Raises:
        ArchiveError: a table's columns differ from the store's, or a run is stored
            with other content than the archive's. Nothing was written.
    """
    for group in _DECLARED.values():
        if any(archive.table(t) is not None and archive.table(t).rows for t in group.names):
            group.ensure(store)  # creates nothing when the tables exist
    done: list[Imported] = []
    with store.transaction():  # the extra table too: created only if the import is
        extra = archive.table(EXTRA_TABLE)
        if extra is not None and extra.rows:
            store.ensure_extra_reevals()
        present = _tables(store)
        for table in archive.tables:
            if table.name not in present:
                if table.rows:
                    raise ArchiveError(
                        f"{store.path}: has no table {table.name!r}; nothing imported"
                    )
                continue
            columns = _columns(store, table.name)
            if columns != table.columns:
                raise ArchiveError(
                    f"{source}: table {table.name!r} has columns {', '.join(table.columns)}; "
                    f"{store.path} has {', '.join(columns)}; nothing imported"
                )
        stored = {r[0] for r in store.connection.execute("SELECT name FROM runs")}
        for run in archive.runs:
            mine = {t.name: t.of_run(run) for t in archive.tables if t.name in present}
            rows = sum(len(v) for v in mine.values())
            if run not in stored:
                done.append(Imported(run, "added", rows))
                continue
            _check_identical(store, archive, run, mine, source)
            done.append(Imported(run, "identical", rows))
        added = {d.run for d in done if d.action == "added"}
        for table in archive.tables:
            if table.name not in present:
                continue
            marks = ", ".join("?" * len(table.columns))
            store.connection.executemany(
                f"INSERT INTO {table.name} ({', '.join(table.columns)}) VALUES ({marks})",
                table.of_runs(added),
            )
    return done


def _check_identical(
    store: Store,
    archive: Archive,
    run: str,
    mine: dict[str, list[tuple[Any, ...]]],
    source: str,
) -> None:
    """Raise ArchiveError unless ``store`` holds exactly ``mine`` for ``run``."""
    conn = store.connection
    runs = archive.table("runs")
    assert runs is not None
    archived_run = dict(zip(runs.columns, mine["runs"][0], strict=True))
    identity, identity_hash = conn.execute(
        "SELECT identity, identity_hash FROM runs WHERE name=?", (run,)
    ).fetchone()
    if identity_hash != archived_run["identity_hash"]:
        changed = identity_differences(json.loads(identity), json.loads(archived_run["identity"]))
        raise ArchiveError(
            f"{store.path}: run {run!r} is stored with another configuration than in {source} "
            f"(changed: {', '.join(changed) or '?'}); nothing imported; use another --db"
        )
    for name, rows in mine.items():
        columns = archive.table(name).columns  # type: ignore[union-attr]
        held = conn.execute(
            f"SELECT {', '.join(columns)} FROM {name} WHERE {_run_column(name)}=?", (run,)
        ).fetchall()
        if archive.header["version"] >= 2 and name in archive_rows.ENCODED_TABLES:
            # version 2 rounds their timings: compare rounded ones
            held = [archive_rows.as_archived(columns, r) for r in held]
            rows = [archive_rows.as_archived(columns, r) for r in rows]  # read: already are
        if _multiset(held) != _multiset(rows):
            raise ArchiveError(
                f"{store.path}: run {run!r} is stored with other {name} than in {source} "
                f"({len(held)} rows stored, {len(rows)} archived); nothing imported; "
                "use another --db"
            )


def _multiset(rows: Iterable[Sequence[Any]]) -> collections.Counter[str]:
    return collections.Counter(_dumps(list(r)) for r in rows)
