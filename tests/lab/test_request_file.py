"""A request file is removed once answered (record, discard, void), so that a robot
watching it never walks the same gait twice; a refused step leaves it."""

from __future__ import annotations

import json

from tests.lab import declared
from tests.lab.field import RUN, cli, start_run


def _start(tmp_path):
    db = tmp_path / "runs" / "gaitopt.sqlite"
    start_run(db, declared.write_space(tmp_path / "space.toml"))
    return db, db.with_name(f"{RUN}.next.json")


def _next(db, *extra):
    code, out = cli("robot", "next", RUN, "--db", db, *extra)
    assert code == 0, out


def _walk_argv(db, request_file):
    distance_m, time_s, fell = declared.walk(json.loads(request_file.read_text())["params"])
    argv = ["robot", "record", RUN, "--db", db, "--distance", repr(distance_m), "--time"]
    return [*argv, repr(time_s), *(["--fell"] if fell else [])]


def test_record_removes_the_request_file_it_answered(tmp_path):
    db, request_file = _start(tmp_path)
    _next(db)
    assert json.loads(request_file.read_text())["trial"] == 1
    code, _ = cli(*_walk_argv(db, request_file))
    assert code == 0
    assert not request_file.exists()
    _next(db)
    assert json.loads(request_file.read_text())["trial"] == 2


def test_a_refused_record_leaves_the_request_file(tmp_path):
    db, request_file = _start(tmp_path)
    _next(db)
    before = request_file.read_bytes()
    assert cli("robot", "record", RUN, "--db", db, "--distance", "-1", "--time", "5")[0] == 2
    assert cli("robot", "record", RUN, "--db", db, "--trial", "3", "--distance", "1",
               "--time", "5")[0] == 2  # fmt: skip
    assert request_file.read_bytes() == before


def test_record_with_out_removes_the_file_next_wrote_there(tmp_path):
    db, beside = _start(tmp_path)
    elsewhere = tmp_path / "robot-watches.json"
    _next(db, "--out", elsewhere)
    assert not beside.exists()
    code, _ = cli(*_walk_argv(db, elsewhere), "--out", elsewhere)
    assert code == 0 and not elsewhere.exists()


def test_discard_and_void_remove_the_request_they_made_stale(tmp_path):
    db, request_file = _start(tmp_path)
    _next(db)
    assert cli("robot", "discard", RUN, "--db", db, "--why", "cable")[0] == 0
    assert not request_file.exists()  # attempt 1 is answered; attempt 2 comes with next
    _next(db)
    assert json.loads(request_file.read_text())["attempt"] == 2
    assert cli(*_walk_argv(db, request_file))[0] == 0
    _next(db)
    assert json.loads(request_file.read_text())["trial"] == 2
    assert cli("robot", "void", RUN, "--db", db, "--trial", "1", "--why", "typo")[0] == 0
    assert not request_file.exists()  # trial 2 is no longer the pending one
    _next(db)
    assert json.loads(request_file.read_text())["trial"] == 1


def test_a_request_file_of_another_run_is_left_alone(tmp_path):
    db, request_file = _start(tmp_path)
    _next(db)
    other = db.with_name("other.next.json")
    other.write_text(request_file.read_text().replace(f'"run": "{RUN}"', '"run": "other"'))
    code, _ = cli(*_walk_argv(db, request_file), "--out", other)
    assert code == 0 and other.exists()
