"""Checks of output paths before any work starts, and writes that leave no partial file.

Every command that writes a file the user names (``export --out``, ``walk --video``,
``robot next --out``, ``robot status --plot``, ``report --out``) checks it first with
:func:`check_file` or :func:`check_folder`, so a refused command has done nothing:

- the folder must exist (gaitopt creates no folders for outputs, except the report's
  own folder ``report --out DIR`` inside an existing one);
- the format follows the suffix, which must be a supported one;
- an existing path is replaced only by the same kind: a file by a file (never a
  gaitopt database by an export), a report folder by a report folder.

:func:`atomic_write` writes through a temporary file beside the target and renames
it into place, so a reader never sees half a file and a failure leaves none.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator, Sequence
from pathlib import Path

SQLITE_MAGIC = b"SQLite format 3\x00"


class OutputError(ValueError):
    """An output path that cannot be written as asked; nothing was written."""


def is_sqlite_file(path: Path) -> bool:
    """Whether ``path`` is a regular file starting with SQLite's header."""
    try:
        with open(path, "rb") as f:
            return f.read(len(SQLITE_MAGIC)) == SQLITE_MAGIC
    except OSError:
        return False


def _check_parent(path: Path, option: str) -> None:
    parent = path.parent
    if not parent.exists():
        raise OutputError(
            f"{option} {path}: folder {parent} does not exist (gaitopt creates no folders "
            "for outputs; make it first)"
        )
    if not parent.is_dir():
        raise OutputError(f"{option} {path}: {parent} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"{option} {path}: cannot write into folder {parent}")


def check_file(path: Path | str, *, option: str, suffixes: Sequence[str]) -> Path:
    """``path`` as an output file of one of ``suffixes`` (``(".csv",)``); else OutputError."""
    text = str(path)
    path = Path(path)
    if not text.strip() or not path.name or text.endswith(os.sep):
        raise OutputError(f"{option}: give a file name, got {text!r}")
    if path.suffix.lower() not in suffixes:
        raise OutputError(
            f"{option} {path}: the format follows the suffix, which must be {' or '.join(suffixes)}"
        )
    if path.exists():
        if not path.is_file():
            raise OutputError(f"{option} {path}: exists and is not a regular file")
        if is_sqlite_file(path):
            raise OutputError(f"{option} {path}: is a database; it is not replaced")
        if not os.access(path, os.W_OK):
            raise OutputError(f"{option} {path}: exists and cannot be written")
    _check_parent(path, option)
    return path


def check_folder(path: Path | str, *, option: str) -> Path:
    """``path`` as an output folder (created inside an existing one); else OutputError."""
    text = str(path)
    path = Path(path)
    if not text.strip():
        raise OutputError(f"{option}: give a folder, got {text!r}")
    if path.exists():
        if not path.is_dir():
            raise OutputError(f"{option} {path}: exists and is not a folder; it is not replaced")
        if not os.access(path, os.W_OK | os.X_OK):
            raise OutputError(f"{option} {path}: cannot write into this folder")
        return path
    _check_parent(path.resolve(), option)
    return path


@contextlib.contextmanager
def atomic_write(path: Path | str) -> Iterator[Path]:
    """``with atomic_write(p) as tmp:`` write ``tmp``; it becomes ``p`` only on success.

    On an exception the temporary file is removed and ``p`` is left as it was.
    """
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise
