"""Running a group of configurations, then ``gaitopt findings`` on it (not in src)."""

from __future__ import annotations

from pathlib import Path

import pytest


def run_group(folder: Path, group: str, toml: str, db: Path | None = None) -> Path:
    """``gaitopt experiment`` of ``toml`` as the group ``group`` (the file's stem) into
    ``db`` (default: ``folder/GROUP.sqlite``), one worker, quiet; the store's path."""
    from gaitopt.cli import main

    config = folder / f"{group}.toml"
    config.write_text(toml)
    db = db or folder / f"{group}.sqlite"
    assert main(["experiment", str(config), "--db", str(db), "--workers", "1", "--quiet"]) == 0
    return db


def findings_of(db: Path, capsys: pytest.CaptureFixture[str], *args: str) -> str:
    """What ``gaitopt findings --db DB ARGS`` prints (it must exit 0)."""
    from gaitopt.cli import main

    capsys.readouterr()
    assert main(["findings", "--db", str(db), *args]) == 0
    return capsys.readouterr().out
