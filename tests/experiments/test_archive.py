"""Archives (gaitopt export --format archive, gaitopt import): exact, resumable, safe."""

from __future__ import annotations

import json
import lzma
import sqlite3
from pathlib import Path

import pytest

from gaitopt.cli import experiment as experiment_cli
from gaitopt.cli import main
from gaitopt.experiments import archive, archive_rows
from gaitopt.experiments import config as cfg
from gaitopt.experiments.engine import Engine
from gaitopt.experiments.opening import open_store

from .conftest import write_synthetic
from .helpers import Stop, StopAfter


def tables(db: Path) -> dict[str, list[tuple]]:
    """Every row of every archived table, all columns, in file order."""
    conn = sqlite3.connect(db)
    try:
        names = {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        return {
            t: conn.execute(f"SELECT * FROM {t} ORDER BY rowid").fetchall()
            for t in archive.table_names()
            if t in names
        }
    finally:
        conn.close()


def archived(db: Path) -> dict[str, list[tuple]]:
    """:func:`tables` as a version 2 archive holds them: the timings rounded."""
    conn = sqlite3.connect(db)
    try:
        columns = {
            t: [r[1] for r in conn.execute(f"PRAGMA table_info({t})")]
            for t in archive.table_names()
        }
    finally:
        conn.close()
    return {
        t: [archive_rows.as_archived(columns[t], r) for r in rows] for t, rows in tables(db).items()
    }


def assert_timings_rounded(copy: dict[str, list[tuple]], original: dict[str, list[tuple]]) -> None:
    """The copy's durations are the original's to 0.1 ms, rounded (and so are its wall_s)."""
    for name in ("trials", "extra_reevals"):
        for got, want in zip(copy.get(name, []), original.get(name, []), strict=True):
            assert got[-3] == round(want[-3], 4) and abs(got[-3] - want[-3]) <= 0.5e-4


def results(db: Path) -> dict[str, list[tuple]]:
    """What a run computed: all of its rows but wall times, workers and time stamps."""
    conn = sqlite3.connect(db)
    try:
        trials = conn.execute(
            "SELECT run, phase, episode, trial_index, individual, repetition, x, params, seed, "
            "fitness, distance_m, time_s, fell, reached, reason, speed_mps, top_speed_mps, "
            "outcome FROM trials"
        ).fetchall()
        episodes = conn.execute(
            "SELECT run, episode, status, n_trials, best_x, best_mean, best_samples, "
            "optimizer_state FROM episodes"
        ).fetchall()
        individuals = conn.execute("SELECT * FROM individuals").fetchall()
        runs = conn.execute(
            "SELECT name, configuration, identity, identity_hash, episodes_planned FROM runs"
        ).fetchall()
    finally:
        conn.close()
    key = repr  # rows hold None next to numbers; sort by their text
    trials = [(*t[:-1], _without_wall_time(t[-1])) for t in trials]
    return {
        "trials": sorted(trials, key=key),
        "episodes": sorted(episodes, key=key),
        "individuals": sorted(individuals, key=key),
        "runs": sorted(runs, key=key),
    }


def _without_wall_time(outcome: str) -> dict:
    """A trial's outcome dict but the robot trial's own wall time (``wall_s``)."""
    values = json.loads(outcome)
    values.pop("wall_s", None)
    return values


def play_part(name: str, db: Path, n_trials: int, **overrides) -> None:
    """Run the group ``name`` as ``gaitopt experiment`` would, stopping after ``n_trials``."""
    group = cfg.resolve(name)
    full = {"budget_trials": None, "episodes": None, "top_k": None, "reevals": None}
    plans = experiment_cli.plans(
        group, search_only=False, overrides={**full, "seed": None, **overrides}
    )
    with open_store(db) as store, pytest.raises(Stop):
        Engine(store, StopAfter(n_trials), plans).run()


def experiment(name: str, db: Path, *options: str) -> None:
    args = ["experiment", name, "--db", str(db), "--workers", "1", "--quiet", *options]
    assert main(args) == 0


def test_export_then_import_gives_every_row_bit_for_bit(tmp_path, capsys):
    toml = write_synthetic(tmp_path / "syn.toml", budget=40, episodes=2)
    source = tmp_path / "source.sqlite"
    experiment(str(toml), source)
    out = tmp_path / "syn.jsonl.xz"
    assert main(["export", "--db", str(source), "--out", str(out)]) == 0
    assert main(["import", str(out), "--db", str(tmp_path / "copy.sqlite")]) == 0
    original, copy = tables(source), tables(tmp_path / "copy.sqlite")
    assert copy == archived(source)  # every row as it was, but the timings to 0.1 ms
    assert_timings_rounded(copy, original)
    assert len(copy["trials"]) == 2 * 2 * (40 + 3 * 3)
    # floats as stored: compare the bits, not only the values
    fitness = [r[9] for r in copy["trials"]]
    assert [v.hex() for v in fitness] == [r[9].hex() for r in original["trials"]]
    # same content, same bytes: an archive of the copy is the archive of the original
    again = tmp_path / "again.jsonl.xz"
    assert main(["export", "--db", str(tmp_path / "copy.sqlite"), "--out", str(again)]) == 0
    assert again.read_bytes() == out.read_bytes()


@pytest.mark.parametrize("cut", [70, 190])  # in episode 0's search; in the re-evaluations
def test_cut_export_import_resume_equals_the_uninterrupted_run(tmp_path, cut):
    toml = write_synthetic(tmp_path / "syn.toml", budget=60, episodes=2)
    uninterrupted = tmp_path / "full.sqlite"
    experiment(str(toml), uninterrupted)

    part = tmp_path / "part.sqlite"
    play_part(str(toml), part, cut)
    with open_store(part) as store:
        stored = sum(r.search_trials + r.reeval_trials for r in store.runs())
    assert stored == cut
    out = tmp_path / "part.jsonl.xz"
    assert main(["export", "--db", str(part), "--out", str(out)]) == 0
    fresh = tmp_path / "fresh" / "resumed.sqlite"  # on another machine: only the archive
    assert main(["import", str(out), "--db", str(fresh)]) == 0
    experiment(str(toml), fresh)
    assert results(fresh) == results(uninterrupted)


ROBOT_TOML = """
description = "PGRL 2 on P1 on the simulated robot, 0.3 m trials"

[defaults]
budget_trials = 3
parameters = { set = "P1" }
start = "hand-tuned"
trial = { d_exp_m = 0.3, time_limit_s = 8.0 }
protocol = { episodes = 1, top_k = 1, reevals = 2 }

[[configuration]]
name = "robot-pgrl2"
optimizer = { method = "pgrl", preset = "pgrl2" }
"""


def test_simulated_robot_cut_export_import_resume(tmp_path):
    pytest.importorskip("mujoco")
    toml = tmp_path / "robot.toml"
    toml.write_text(ROBOT_TOML)
    uninterrupted = tmp_path / "full.sqlite"
    experiment(str(toml), uninterrupted)
    part = tmp_path / "part.sqlite"
    play_part(str(toml), part, 2)
    out = tmp_path / "robot.jsonl.xz"
    assert main(["export", "--db", str(part), "--out", str(out)]) == 0
    fresh = tmp_path / "fresh.sqlite"
    assert main(["import", str(out), "--db", str(fresh)]) == 0
    experiment(str(toml), fresh)
    got, want = results(fresh), results(uninterrupted)
    assert got == want and len(got["trials"]) == 3 + 2
    assert all(json.loads(r[7]) for r in got["trials"])  # physical parameters came along


def test_import_twice_changes_nothing_and_a_conflict_writes_nothing(tmp_path, capsys):
    toml = write_synthetic(tmp_path / "syn.toml", budget=30, episodes=2)
    part = tmp_path / "part.sqlite"
    experiment(str(toml), part, "--episodes", "1")
    out = tmp_path / "part.jsonl.xz"
    assert main(["export", "--db", str(part), "--out", str(out)]) == 0
    db = tmp_path / "db.sqlite"
    assert main(["import", str(out), "--db", str(db)]) == 0
    first = tables(db)
    capsys.readouterr()
    assert main(["import", str(out), "--db", str(db)]) == 0
    captured = capsys.readouterr()
    assert "0 runs added, 2 already in" in captured.err
    assert captured.out.count("identical") == 2
    assert tables(db) == first

    experiment(str(toml), db)  # the run goes on: the old archive no longer matches it
    ahead = tables(db)
    assert len(ahead["trials"]) > len(first["trials"])
    capsys.readouterr()
    assert main(["import", str(out), "--db", str(db)]) == 2
    err = capsys.readouterr().err
    assert "is stored with other" in err and "nothing imported" in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert tables(db) == ahead

    other = write_synthetic(tmp_path / "other.toml", budget=31, episodes=1)
    changed = tmp_path / "changed.sqlite"
    experiment(str(other), changed)  # same run names, another budget
    before = tables(changed)
    assert main(["import", str(out), "--db", str(changed)]) == 2
    err = capsys.readouterr().err
    assert "another configuration" in err and "budget_trials" in err
    assert tables(changed) == before


def test_export_only_given_runs_or_groups(tmp_path, capsys):
    toml = write_synthetic(tmp_path / "syn.toml", budget=20, episodes=1)
    db = tmp_path / "e.sqlite"
    experiment(str(toml), db)
    experiment(str(toml), db, "--trials", "10")  # the same configurations, other runs
    out = tmp_path / "one.jsonl.xz"
    assert main(["export", "--db", str(db), "--out", str(out), "--run", "syn-pso2"]) == 0
    assert archive.read(out).runs == ["syn-pso2"]
    header = archive.read(out).header
    assert header["summary"] == {
        "syn-pso2": {
            "episodes_done": 1,
            "episodes_planned": 1,
            "search_trials": 20,
            "reeval_trials": 9,
            "top_k": 3,
            "reevals": 3,
        }
    }
    assert main(["export", "--db", str(db), "--out", str(out), "--group", str(toml)]) == 0
    assert len(archive.read(out).runs) == 4
    assert main(["import", str(out), "--db", str(tmp_path / "copy.sqlite")]) == 0
    assert tables(tmp_path / "copy.sqlite") == archived(db)
    csv = tmp_path / "pso.csv"
    assert main(["export", "--db", str(db), "--out", str(csv), "--run", "syn-pso2"]) == 0
    lines = csv.read_text().splitlines()[1:]
    assert len(lines) == 20 + 3 * 3 and all(line.startswith("syn-pso2,") for line in lines)
    capsys.readouterr()
    assert main(["export", "--db", str(db), "--out", str(out), "--run", "nope"]) == 2
    assert "no run called 'nope'" in capsys.readouterr().err
    assert main(["export", "--db", str(db), "--out", str(out), "--group", "fig3"]) == 2
    assert "no run of 'fig3'" in capsys.readouterr().err


def test_status_export_and_import_show_episodes_trials_k_and_r(tmp_path, capsys):
    toml = write_synthetic(tmp_path / "syn.toml", budget=20, episodes=2)
    db = tmp_path / "e.sqlite"
    experiment(str(toml), db, "--episodes", "1", "--top", "2", "--reevals", "4")
    capsys.readouterr()
    assert main(["status", "--db", str(db), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["runs"]
    assert {(r["top_k"], r["reevals"], r["episodes_planned"]) for r in rows} == {(2, 4, 1)}
    out = tmp_path / "e.jsonl.xz"
    for argv in (
        ["status", "--db", str(db)],
        ["export", "--db", str(db), "--out", str(out)],
        ["import", str(out), "--db", str(tmp_path / "copy.sqlite")],
    ):
        assert main(argv) == 0
        lines = capsys.readouterr().out.splitlines()
        header = next(line.split() for line in lines if line.startswith("run "))
        assert header[:9] == ["run", "episodes", "search", "trials", "re-evaluations", "K", "R"] + [
            "best",
            "trial",
        ]
        row = next(line.split() for line in lines if line.startswith("syn-pgrl2"))
        assert row[1:6] == ["1/1", "20/20", "8/8", "2", "4"]


def _xz(path: Path, text: str) -> Path:
    with lzma.open(path, "wt") as f:
        f.write(text)
    return path


def _good_lines(tmp_path: Path) -> list[str]:
    toml = write_synthetic(tmp_path / "syn.toml", budget=10, episodes=1)
    db = tmp_path / "src.sqlite"
    experiment(str(toml), db, "--top", "1", "--reevals", "1")
    out = tmp_path / "good.jsonl.xz"
    assert main(["export", "--db", str(db), "--out", str(out)]) == 0
    return lzma.decompress(out.read_bytes()).decode().splitlines(keepends=True)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda p, lines: p / "missing.jsonl.xz", "no such file"),
        (lambda p, lines: p, "is a directory"),
        (lambda p, lines: (p / "t.jsonl.xz").write_text("hello") and p / "t.jsonl.xz", "xz:"),
        (lambda p, lines: _xz(p / "t.jsonl.xz", "{not json\n"), "not JSON"),
        (lambda p, lines: _xz(p / "t.jsonl.xz", '{"format": "x"}\n'), "not a gaitopt archive"),
        (
            lambda p, lines: _xz(
                p / "t.jsonl.xz", lines[0].replace(f'"version":{archive.VERSION}', '"version":9')
            ),
            "format version 9",
        ),
        (lambda p, lines: _xz(p / "t.jsonl.xz", "".join(lines[:-1])), "truncated"),
        (lambda p, lines: _xz(p / "t.jsonl.xz", "".join(lines[:5])), "truncated"),
        (
            lambda p, lines: (
                (p / "t.jsonl.xz").write_bytes(lzma.compress("".join(lines).encode())[:-40])
                and p / "t.jsonl.xz"
            ),
            "not a gaitopt archive",
        ),
        (
            lambda p, lines: _xz(p / "t.jsonl.xz", "".join(lines[:3] + ['["x"]\n'] + lines[4:])),
            "wrong columns",
        ),
        (
            lambda p, lines: _xz(
                p / "t.jsonl.xz",
                "".join(lines).replace('budget_trials\\": 10', 'budget_trials\\": 99'),
            ),
            "does not match its hash",
        ),
    ],
)
def test_bad_archive_is_one_line_exit_2_and_no_database(tmp_path, capsys, make, message):
    lines = _good_lines(tmp_path)
    bad = make(tmp_path, lines)
    db = tmp_path / "new.sqlite"
    capsys.readouterr()
    assert main(["import", str(bad), "--db", str(db)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err
    assert not db.exists()


def test_lab_tables_travel_and_unknown_tables_are_refused(tmp_path, capsys):
    from gaitopt.lab import journal

    db = tmp_path / "lab.sqlite"
    with open_store(db) as store:
        identity = {
            "budget_trials": 2,
            "optimizer": {"method": "pgrl"},
            "protocol": {"top_k": 1, "reevals": 1},
            "lab": {},
        }
        store.register_run(
            "robot", "real-robot", "test", identity, archive.identity_hash(identity), 1
        )
        journal.ensure_tables(store)
        journal.issue(store, "robot", journal.Issued(0, (0.25, 0.5), {"psi": 0.1}, 7, 1.5, "t"))
        journal.add_discard(store, "robot", 0, "slipped")
    out = tmp_path / "lab.jsonl.xz"
    assert main(["export", "--db", str(db), "--out", str(out)]) == 0
    assert main(["import", str(out), "--db", str(tmp_path / "copy.sqlite")]) == 0
    copy = tables(tmp_path / "copy.sqlite")
    assert copy == tables(db) and len(copy["lab_issued"]) == len(copy["lab_discards"]) == 1

    conn = sqlite3.connect(db)
    conn.execute("CREATE TABLE notes (run TEXT, text TEXT)")
    conn.commit()
    conn.close()
    out.unlink()
    capsys.readouterr()
    assert main(["export", "--db", str(db), "--out", str(out)]) == 2
    assert "unknown to this gaitopt's archive" in capsys.readouterr().err
    assert not out.exists() and not list(tmp_path.glob("lab.jsonl.xz.*"))


def test_the_lab_declares_its_tables_in_the_order_archives_were_written():
    from gaitopt.lab import journal

    assert archive.table_names() == (
        *archive.STORE_TABLES,
        *journal.TABLES,
        "extra_reevals",
    )
    archive.declare(archive.TableGroup(journal.TABLES, journal.ensure_tables))  # again
    assert archive.table_names().count("lab_issued") == 1


def test_a_declared_table_travels_and_is_created_where_it_is_imported(tmp_path, monkeypatch):
    monkeypatch.setattr(archive, "_DECLARED", dict(archive._DECLARED))
    created = []

    def ensure(store):
        created.append(store.path)
        store.connection.execute("CREATE TABLE IF NOT EXISTS notes (run TEXT, text TEXT)")
        store.connection.commit()

    archive.declare(archive.TableGroup(("notes",), ensure))
    db = tmp_path / "notes.sqlite"
    with open_store(db) as store:
        identity = {"budget_trials": 1, "notes": True}
        store.register_run("n", "notes", "test", identity, archive.identity_hash(identity), 1)
        ensure(store)
        store.connection.execute("INSERT INTO notes VALUES ('n', 'a note')")
        store.connection.commit()
        content = archive.collect(store)
    assert [t.name for t in content.tables][-1] == "notes"
    out = tmp_path / "notes.jsonl.xz"
    archive.write(content, out)
    with open_store(tmp_path / "copy.sqlite") as copy, copy.exclusive():
        archive.import_into(copy, archive.read(out))
        assert copy.connection.execute("SELECT * FROM notes").fetchall() == [("n", "a note")]
    assert created == [db, tmp_path / "copy.sqlite"]


def test_import_into_a_database_a_run_holds_is_refused(tmp_path, capsys):
    toml = write_synthetic(tmp_path / "syn.toml", budget=10, episodes=1)
    source = tmp_path / "src.sqlite"
    experiment(str(toml), source, "--top", "1", "--reevals", "1")
    out = tmp_path / "a.jsonl.xz"
    assert main(["export", "--db", str(source), "--out", str(out)]) == 0
    busy = tmp_path / "busy.sqlite"
    with open_store(busy) as store, store.exclusive():  # as a running experiment holds it
        capsys.readouterr()
        assert main(["import", str(out), "--db", str(busy)]) == 2
        assert "another gaitopt process" in capsys.readouterr().err
    assert tables(busy)["runs"] == []


def test_extra_reevaluations_travel_bit_for_bit(tmp_path, capsys):
    toml = write_synthetic(tmp_path / "syn.toml", budget=20, episodes=1)
    source = tmp_path / "source.sqlite"
    experiment(str(toml), source)
    argv = ["reevaluate", "--db", str(source), "--group", str(toml), "--at", "10", "20"]
    assert main([*argv, "--workers", "1", "--quiet"]) == 0
    out = tmp_path / "syn.jsonl.xz"
    assert main(["export", "--db", str(source), "--out", str(out)]) == 0
    copy = tmp_path / "copy.sqlite"
    assert main(["import", str(out), "--db", str(copy)]) == 0
    original = tables(source)
    assert len(original["extra_reevals"]) == 2 * (3 * 3 + 3 + 3)  # E*K*R + E*R at 10, E*R at 20
    assert tables(copy) == archived(source)
    assert_timings_rounded(tables(copy), original)
    again = tmp_path / "again.jsonl.xz"
    assert main(["export", "--db", str(copy), "--out", str(again)]) == 0
    assert again.read_bytes() == out.read_bytes()
    # a database holding the runs without them refuses the archive, and keeps its rows
    plain = tmp_path / "plain.sqlite"
    experiment(str(toml), plain)
    before = tables(plain)
    capsys.readouterr()
    assert main(["import", str(out), "--db", str(plain)]) == 2
    assert "nothing imported" in capsys.readouterr().err
    assert tables(plain) == before and "extra_reevals" not in before


def test_version_1_archives_still_read_exactly(tmp_path, capsys):
    toml = write_synthetic(tmp_path / "syn.toml", budget=20, episodes=1)
    source = tmp_path / "source.sqlite"
    experiment(str(toml), source)
    old = tmp_path / "v1.jsonl.xz"
    with open_store(source, read_only=True) as store:
        archive.write(archive.collect(store), old, version=1)  # as gaitopt wrote before v2
    lines = lzma.decompress(old.read_bytes()).decode().splitlines()
    assert json.loads(lines[0])["version"] == 1
    row = json.loads(
        lines[next(i for i, line in enumerate(lines) if '"table":"trials"' in line) + 1]
    )
    assert isinstance(row[8], int) and isinstance(row[17], str)  # seed, outcome text verbatim
    copy = tmp_path / "copy.sqlite"
    assert main(["import", str(old), "--db", str(copy)]) == 0
    assert tables(copy) == tables(source)  # version 1: the timings unrounded too
    # and from there version 2, as from the original
    new, again = tmp_path / "new.jsonl.xz", tmp_path / "again.jsonl.xz"
    assert main(["export", "--db", str(source), "--out", str(new)]) == 0
    assert main(["export", "--db", str(copy), "--out", str(again)]) == 0
    assert again.read_bytes() == new.read_bytes()
    assert json.loads(lzma.decompress(new.read_bytes()).decode().splitlines()[0])["version"] == 2


def _set(db: Path, sql: str, *args) -> None:
    conn = sqlite3.connect(db)
    conn.execute(sql, args)
    conn.commit()
    conn.close()


def test_import_into_its_own_database_compares_timings_as_rounded(tmp_path, capsys):
    toml = write_synthetic(tmp_path / "syn.toml", budget=20, episodes=1)
    db = tmp_path / "db.sqlite"
    experiment(str(toml), db)
    out, old = tmp_path / "v2.jsonl.xz", tmp_path / "v1.jsonl.xz"
    assert main(["export", "--db", str(db), "--out", str(out)]) == 0
    with open_store(db, read_only=True) as store:
        archive.write(archive.collect(store), old, version=1)
    (d,) = sqlite3.connect(db).execute("SELECT duration_s FROM trials WHERE rowid=1").fetchone()
    assert round(d, 4) != d  # the database holds them unrounded, the archive rounded
    before = tables(db)
    capsys.readouterr()
    assert main(["import", str(out), "--db", str(db)]) == 0  # the archive it came from
    assert "0 runs added, 2 already in" in capsys.readouterr().err
    assert tables(db) == before

    # a duration that rounds the same is the same; v1 archives compare every bit
    _set(db, "UPDATE trials SET duration_s=? WHERE rowid=1", round(d, 4))
    assert main(["import", str(out), "--db", str(db)]) == 0
    capsys.readouterr()
    assert main(["import", str(old), "--db", str(db)]) == 2
    assert "is stored with other trials" in capsys.readouterr().err

    # a real difference is refused: a timing by 1 ms, or any other cell by one bit
    _set(db, "UPDATE trials SET duration_s=? WHERE rowid=1", d + 1e-3)
    assert main(["import", str(out), "--db", str(db)]) == 2
    assert "is stored with other trials" in capsys.readouterr().err
    _set(db, "UPDATE trials SET duration_s=?, fitness=fitness+1e-12 WHERE rowid=1", d)
    assert main(["import", str(out), "--db", str(db)]) == 2
    assert "is stored with other trials" in capsys.readouterr().err
