"""Input files a user gives (configurations, families, gaits): read whole, checked first.

Each reader raises ``ValueError`` with one line naming the file and what is wrong
(missing, not a regular file, too large, unreadable, not valid TOML or JSON); the
caller turns it into its own error class.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path
from typing import Any

MAX_INPUT_BYTES = 1 << 20
"""A configuration, family or gait file is small text; anything larger is refused unread."""


def read_text(path: Path | str, what: str) -> str:
    """The text of ``path``, a ``what`` ("configuration file"). Raises ValueError."""
    path = Path(path)
    if path.exists() and not path.is_file():
        raise ValueError(f"{path}: not a regular file, so not a {what}")
    if path.is_file() and path.stat().st_size > MAX_INPUT_BYTES:
        raise ValueError(
            f"{path}: {path.stat().st_size} bytes, too large for a {what} "
            f"(at most {MAX_INPUT_BYTES})"
        )
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ValueError(f"{path}: no such {what}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: cannot read: {exc}") from None


def read_toml(path: Path | str, what: str) -> dict[str, Any]:
    """The parsed TOML of ``path``. Raises ValueError (one line, names the file)."""
    text = read_text(path, what)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML: {exc}") from None


def read_json(path: Path | str, what: str) -> Any:
    """The parsed JSON of ``path``. Raises ValueError (one line, names the file)."""
    text = read_text(path, what)
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON: {exc}") from None
