from __future__ import annotations

import hashlib
import sqlite3
import time

import pytest

from gaitopt.experiments.opening import open_store
from gaitopt.experiments.records import TrialRecord
from gaitopt.experiments.schema import SCHEMA_VERSION
from gaitopt.experiments.store import StoreError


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


def _files(folder):
    return {p.name: _digest(p) for p in sorted(folder.iterdir())}


def test_read_only_store_reads_and_refuses_every_write(tmp_path):
    db = tmp_path / "a.sqlite"
    with open_store(db) as store:
        store.register_run("r", "r", "test", {"x": 1}, "h", 1)
        store.record_trial(
            "r", TrialRecord("search", 0, (0.5,), 1, {"fitness": 1.0}, trial_index=0)
        )
    before = _files(tmp_path)
    with open_store(db, read_only=True) as store:
        assert [(r.name, r.search_trials) for r in store.runs()] == [("r", 1)]
        assert store.check_run("r", {"x": 1}, "h") and not store.check_run("s", {}, "h")
        with pytest.raises(StoreError, match=r"changed: x"):
            store.check_run("r", {"x": 2}, "h2")
        with pytest.raises(sqlite3.OperationalError):
            store.register_run("s", "s", "test", {}, "h", 1)
    assert _files(tmp_path) == before  # nothing written, no -wal or -shm left beside it


def test_read_only_store_is_never_created(tmp_path):
    with pytest.raises(StoreError, match="no such database"):
        open_store(tmp_path / "none.sqlite", read_only=True)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("mode", ["read_only", "create", "existing"])
def test_an_empty_file_is_no_database_and_is_left_as_it_is(tmp_path, mode):
    """A file of 0 bytes (a copy that failed) is refused by readers and writers alike."""
    empty = tmp_path / "empty.sqlite"
    empty.touch()
    kwargs = {"read_only": {"read_only": True}, "create": {}, "existing": {"create": False}}
    with pytest.raises(StoreError, match=r"empty file \(0 bytes\), not a gaitopt database"):
        open_store(empty, **kwargs[mode])
    assert empty.read_bytes() == b"" and [p.name for p in tmp_path.iterdir()] == ["empty.sqlite"]


def test_a_new_database_is_made_whole_and_leaves_no_temporary_file(tmp_path):
    db = tmp_path / "sub" / "new.sqlite"
    with open_store(db) as store:
        assert store.runs() == []
    assert sorted(p.name for p in db.parent.iterdir()) == ["new.sqlite"]
    with open_store(db, read_only=True) as store:  # a complete gaitopt database
        assert store.runs() == []


def test_a_new_database_is_made_where_the_file_system_has_no_hard_links(tmp_path, monkeypatch):
    def no_links(src, dst):
        raise PermissionError(1, "Operation not permitted")

    monkeypatch.setattr("os.link", no_links)
    db = tmp_path / "fat.sqlite"
    with open_store(db) as store:
        store.register_run("r", "r", "test", {}, "h", 1)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fat.sqlite"]
    assert [r.name for r in open_store(db, read_only=True).runs()] == ["r"]


def test_a_new_database_is_removed_when_the_command_fails_before_any_run(tmp_path):
    """What a refused first command created (the file, its folders, its lock) goes."""
    db = tmp_path / "a" / "b" / "new.sqlite"
    with pytest.raises(StoreError, match="refused"), open_store(db) as store, store.exclusive():
        raise StoreError("refused")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(StoreError, match="refused"), open_store(db) as store:  # a run: kept
        store.register_run("r", "r", "test", {}, "h", 1)
        raise StoreError("refused")
    assert [r.name for r in open_store(db, read_only=True).runs()] == ["r"]


def _damage(db, statement):
    conn = sqlite3.connect(db)
    conn.execute(statement)
    conn.commit()
    conn.close()


@pytest.mark.parametrize(
    ("statement", "message"),
    [
        ("ALTER TABLE trials RENAME COLUMN fitness TO f", "table trials: no column fitness"),
        ("ALTER TABLE runs ADD COLUMN note TEXT", "table runs: unknown column note"),
        ("DROP TABLE individuals", "no table individuals"),
        (
            "CREATE TABLE extra_reevals (run TEXT)",
            "table extra_reevals: no column kind",
        ),
    ],
)
def test_a_damaged_schema_is_refused_on_opening_and_nothing_is_written(
    tmp_path, statement, message
):
    db = tmp_path / "d.sqlite"
    with open_store(db) as store:
        store.register_run("r", "r", "test", {}, "h", 1)
    _damage(db, statement)
    _damage(db, "PRAGMA journal_mode=DELETE")  # a copy made by another tool
    before = _files(tmp_path)
    for kwargs in ({}, {"create": False}, {"read_only": True}):
        with pytest.raises(StoreError, match=f"damaged database \\({message}"):
            open_store(db, **kwargs)
        assert _files(tmp_path) == before  # the header too: the journal mode is the same


def test_a_module_s_own_tables_are_checked_where_the_file_has_them(tmp_path):
    db = tmp_path / "d.sqlite"
    own = "CREATE TABLE IF NOT EXISTS mine (run TEXT NOT NULL, n INTEGER NOT NULL)"
    with open_store(db, tables=own):
        pass
    open_store(db, tables=own).close()  # the file has no table mine: nothing to check
    _damage(db, "CREATE TABLE mine (run TEXT NOT NULL, m INTEGER NOT NULL)")
    open_store(db).close()  # a reader that does not know the table ignores it
    with pytest.raises(StoreError, match="table mine: no column n; unknown column m"):
        open_store(db, tables=own)


def test_a_run_made_by_optimize_plans_no_reevaluations_until_experiment_plays_it(tmp_path):
    db = tmp_path / "a.sqlite"
    with open_store(db) as store:
        store.register_run("r", "r", "test", {}, "h", 1, search_only=True)
        store.register_run("s", "s", "test", {}, "h", 1)
        store.register_run("s", "s", "test", {}, "h", 1, search_only=True)  # not new: kept
        assert [(i.name, i.search_only) for i in store.runs()] == [("r", True), ("s", False)]
        store.register_run("r", "r", "test", {}, "h", 10)  # gaitopt experiment
        assert [i.search_only for i in store.runs()] == [False, False]


def test_read_only_store_sees_the_trials_of_a_run_in_progress(tmp_path):
    """Committed trials still in the WAL (a run writing, or killed) are counted."""
    db = tmp_path / "a.sqlite"
    with open_store(db) as writer:
        writer.register_run("r", "r", "test", {}, "h", 1)
        for i in range(3):
            record = TrialRecord("search", 0, (0.5,), i, {"fitness": 1.0}, trial_index=i)
            writer.record_trial("r", record)
        assert (tmp_path / "a.sqlite-wal").exists()
        with open_store(db, read_only=True) as reader:
            assert reader.runs()[0].search_trials == 3


def _old_and_new_identities():
    """A robot configuration's identity as gaitopt wrote it before the physics model
    was a setting (no ``trial.physics_steps_per_tick``), and as it writes it now."""
    import dataclasses
    import json

    from gaitopt.experiments import config as cfg

    base = cfg.resolve("pgrl2").configurations[0]
    legacy = dataclasses.replace(
        base, trial=dataclasses.replace(base.trial, physics_steps_per_tick=6)
    )
    old = legacy.identity()
    old["trial"] = {  # the trial entry as runs stored it then
        "d_exp_m": 4.5,
        "disturbances": True,
        "extra": [],
        "gyro_feedback": True,
        "phase_reset": True,
    }
    old_hash = hashlib.sha256(
        json.dumps(old, sort_keys=True, separators=(",", ":")).encode()
    ).hexdigest()
    return old, old_hash, base, legacy


def test_a_run_stored_under_the_2ms_model_is_never_mixed_with_the_new_default(tmp_path):
    from gaitopt.report.data import trial_settings

    old, old_hash, default, legacy = _old_and_new_identities()
    with open_store(tmp_path / "a.sqlite") as store:
        store.register_run("pgrl2", "pgrl2", "fig2", old, old_hash, 10)
        [info] = store.runs()
        assert info.identity["trial"]["physics_steps_per_tick"] == 6
        assert trial_settings(info.identity["trial"]).physics_steps_per_tick == 6
        with pytest.raises(StoreError) as refused:
            store.check_run("pgrl2", default.identity(), default.identity_hash())
        message = str(refused.value)
        assert "changed: trial.physics_steps_per_tick" in message
        assert "set trial.physics_steps_per_tick = 6" in message
        # asked for with its own model, the old run continues
        assert store.check_run("pgrl2", legacy.identity(), legacy.identity_hash())


def test_a_snapshot_does_not_see_what_a_running_writer_adds_until_it_ends(tmp_path):
    db = tmp_path / "a.sqlite"
    outcome = {"fitness": 1.0}
    with open_store(db) as writer:
        writer.register_run("r", "r", "test", {}, "h", 1)
        writer.record_trial("r", TrialRecord("search", 0, (0.5,), 1, outcome, trial_index=0))
        with open_store(db, read_only=True) as reader:
            with reader.snapshot():
                assert reader.runs()[0].search_trials == 1
                writer.record_trial(
                    "r", TrialRecord("search", 0, (0.6,), 2, outcome, trial_index=1)
                )
                assert reader.runs()[0].search_trials == 1
                assert len(list(reader.iter_trials("r"))) == 1
                with reader.snapshot():  # nested: the same snapshot
                    assert reader.runs()[0].search_trials == 1
            assert reader.runs()[0].search_trials == 2


def test_recent_trial_times_are_the_newest_up_to_a_pause(tmp_path, monkeypatch):
    from gaitopt.experiments import store as store_module

    # the run registered at 0 s, its trials stored at 0, 1, 2 s; a pause of 700 s (a stop
    # and resume); then at 702, 703, 705 s
    stamps = iter([0, 0, 1, 2, 702, 703, 705])
    monkeypatch.setattr(
        store_module,
        "utc_now",
        lambda: time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(1.8e9 + next(stamps))),
    )
    with open_store(tmp_path / "a.sqlite") as store:
        assert store.recent_trial_times() == []
        store.register_run("r", "r", "test", {}, "h", 1)
        for i in range(6):
            record = TrialRecord("search", 0, (0.5,), i, {"fitness": 1.0}, trial_index=i)
            store.record_trial("r", record)
        assert [t - 1.8e9 for t in store.recent_trial_times(600.0)] == [705, 703, 702]
        assert len(store.recent_trial_times(800.0)) == 6
        assert [t - 1.8e9 for t in store.recent_trial_times(800.0, most=2)] == [705, 703]
