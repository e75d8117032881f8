"""A stress test's walks on disk, one line each, so a long stress test resumes.

``gaitopt stress --journal FILE.jsonl`` appends every finished walk to FILE; started
again with the same journal, it walks only what is missing and gives the same cells
as one uninterrupted run (a walk is a pure function of gait, trial definition and
seed). Line 1 names the program that walked (gaitopt's and MuJoCo's versions); a
journal of another version is refused, since its walks may differ. Each further line
is one walk::

    {"key": "<walks.walk_key: sha256 of gait, definition, seed>", "seed": 3, "fell": false, ...}

A walk's key covers every gait parameter, the whole trial definition (robot, world,
objective, distance) and the seed, so one journal may serve several stress tests
(other gaits, conditions or seeds only add lines). A last line cut off by a kill is
dropped; a damaged line elsewhere, or a journal another process is writing, is
refused with a :class:`JournalError`.
"""

from __future__ import annotations

import fcntl
import json
from dataclasses import asdict, fields
from pathlib import Path
from typing import IO, Any

from gaitopt.stress.walks import Walk

FORMAT = "gaitopt stress walks"
WALK_FIELDS = tuple(f.name for f in fields(Walk))


class JournalError(ValueError):
    """A journal that cannot be used; the message says which and why."""


def program() -> dict[str, str]:
    """What walked: gaitopt's and MuJoCo's versions (line 1 of a journal)."""
    import mujoco

    import gaitopt

    return {"format": FORMAT, "gaitopt": gaitopt.__version__, "mujoco": mujoco.__version__}


class Journal:
    """An open journal: the walks it holds by key, and :meth:`add` to append one.

    Use as a context manager; it holds an exclusive lock on the file while open.
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.walks: dict[str, Walk] = {}
        self._file: IO[str] | None = None

    def __enter__(self) -> Journal:
        try:
            self._file = open(self.path, "a+", encoding="utf-8")  # noqa: SIM115 (held open)
        except OSError as exc:
            raise JournalError(f"--journal {self.path}: cannot open ({exc.strerror})") from None
        try:
            fcntl.flock(self._file, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._file.close()
            raise JournalError(
                f"--journal {self.path}: another gaitopt stress is writing it; "
                "wait for it or give another file"
            ) from None
        try:
            self._read()
        except JournalError:
            self.close()
            raise
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()

    def close(self) -> None:
        if self._file is not None:
            self._file.close()  # releases the lock
            self._file = None

    def _read(self) -> None:
        assert self._file is not None
        self._file.seek(0)
        text = self._file.read()
        if not text:
            self._append(program())
            return
        lines = text.split("\n")
        complete = text.endswith("\n")
        if not complete:  # a kill cut the last line: drop it
            kept = len(text) - len(lines[-1])
            self._file.truncate(kept)
            lines = lines[:-1]
        lines = [line for line in lines if line]
        if not lines:
            self._append(program())
            return
        header = _parse(lines[0], self.path, 1)
        if header.get("format") != FORMAT:
            raise JournalError(f"--journal {self.path}: not a gaitopt stress journal (line 1)")
        here = program()
        if header != here:
            raise JournalError(
                f"--journal {self.path}: written by gaitopt {header.get('gaitopt')} with "
                f"MuJoCo {header.get('mujoco')}, this is gaitopt {here['gaitopt']} with "
                f"MuJoCo {here['mujoco']}: its walks may differ; give another file"
            )
        for number, line in enumerate(lines[1:], start=2):
            record = _parse(line, self.path, number)
            try:
                key = record["key"]
                walk = Walk(**{name: record[name] for name in WALK_FIELDS})
            except (KeyError, TypeError):
                raise JournalError(
                    f"--journal {self.path}: line {number} is not a walk (damaged?)"
                ) from None
            self.walks[str(key)] = walk

    def _append(self, record: dict[str, Any]) -> None:
        assert self._file is not None
        self._file.seek(0, 2)
        self._file.write(json.dumps(record, separators=(",", ":")) + "\n")
        self._file.flush()

    def add(self, key: str, walk: Walk) -> None:
        """Append one walk (flushed at once, so a kill loses at most the walks in flight)."""
        self.walks[key] = walk
        self._append({"key": key, **asdict(walk)})


def _parse(line: str, path: Path, number: int) -> dict[str, Any]:
    try:
        record = json.loads(line)
    except json.JSONDecodeError:
        raise JournalError(f"--journal {path}: line {number} is not JSON (damaged?)") from None
    if not isinstance(record, dict):
        raise JournalError(f"--journal {path}: line {number} is not a JSON object (damaged?)")
    return record
