from __future__ import annotations

import hashlib
import sqlite3

import pytest

from gaitopt.experiments.store import SCHEMA_VERSION, StoreError, TrialRecord, open_store


def _digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_other_schema_version_is_refused_and_left_untouched(tmp_path):
    db = tmp_path / "old.sqlite"
    with open_store(db):
        pass
    conn = sqlite3.connect(db)
    conn.execute("UPDATE meta SET value=? WHERE key='schema_version'", (str(SCHEMA_VERSION + 1),))
    conn.commit()
    conn.execute("PRAGMA journal_mode=DELETE")
    conn.close()
    before = _digest(db)
    with pytest.raises(StoreError, match=f"schema version {SCHEMA_VERSION + 1}"):
        open_store(db)
    assert _digest(db) == before
    assert not (tmp_path / "old.sqlite-wal").exists()


def test_a_file_that_is_no_database_is_refused(tmp_path):
    db = tmp_path / "notes.sqlite"
    db.write_text("just some text, certainly not SQLite\n" * 10)
    before = _digest(db)
    with pytest.raises(StoreError, match="not an SQLite database"):
        open_store(db)
    assert _digest(db) == before


def test_missing_database_is_not_created_when_reading(tmp_path):
    with pytest.raises(StoreError, match="no such database"):
        open_store(tmp_path / "none.sqlite", create=False)
    assert not (tmp_path / "none.sqlite").exists()


def test_changed_configuration_under_a_name_is_refused(tmp_path):
    with open_store(tmp_path / "a.sqlite") as store:
        store.register_run("r", "r", "test", {"budget_trials": 10, "x": {"y": 1}}, "h1", 2)
        store.register_run("r", "r", "test", {"budget_trials": 10, "x": {"y": 1}}, "h1", 3)
        with pytest.raises(StoreError, match=r"different configuration \(changed: x.y\)"):
            store.register_run("r", "r", "test", {"budget_trials": 10, "x": {"y": 2}}, "h2", 2)
        assert store.runs()[0].episodes_planned == 3


def test_trials_round_trip(tmp_path):
    with open_store(tmp_path / "a.sqlite") as store:
        store.register_run("r", "r", "test", {}, "h", 1)
        x = (0.1, 1 / 3, 0.7)
        outcome = {"fitness": 1.25, "distance_m": 4.5, "fell": False, "reason": "reached"}
        store.record_trial("r", TrialRecord("search", 0, x, 42, outcome, 0.5, "w", trial_index=0))
        [got] = store.search_trials("r", 0).values()
        assert got.x == x and got.outcome == outcome and got.seed == 42
        with pytest.raises(sqlite3.IntegrityError):
            store.record_trial("r", TrialRecord("search", 0, x, 42, outcome, trial_index=0))
