"""``gaitopt robot serve``: the protocol's steps over HTTP, idempotent by trial number,
refusals (400, 401, 409) that change nothing, and the request file retired."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from gaitopt.report.data import SearchPoint, running_best
from tests.lab import declared
from tests.lab.field import RUN, Server, cli, need_field, request, start_run
from tests.lab.helpers import dump, stored_trials

pytestmark = pytest.mark.usefixtures("field_installed")


@pytest.fixture
def field_installed() -> None:
    need_field()


@pytest.fixture
def served(tmp_path):
    db = tmp_path / "runs" / "gaitopt.sqlite"
    start_run(db, declared.write_space(tmp_path / "space.toml", trials=8))
    server = Server(db).start()
    yield server
    server.stop()


def _walked(server: Server, trial: int) -> dict:
    status, answer = request(server.url + "api/next")
    assert status == 200 and answer["request"]["trial"] == trial
    distance_m, time_s, fell = declared.walk(answer["request"]["params"])
    return {"trial": trial, "attempt": answer["request"]["attempt"], "distance_m": distance_m,
            "time_s": time_s, "fell": fell}  # fmt: skip


def test_next_is_the_same_until_answered_and_a_retried_record_is_stored_once(served):
    first = request(served.url + "api/next")[1]["request"]
    again = request(served.url + "api/next")[1]["request"]
    assert first == again and first["trial"] == 1 and first["format"] == "gaitopt-trial/1"
    body = _walked(served, 1)
    status, answer = request(served.url + "api/record", body)
    assert status == 200 and answer["duplicate"] is False and answer["next_trial"] == 2
    before = dump(served.db)
    status, answer = request(served.url + "api/record", body)  # the answer was lost: again
    assert status == 200 and answer["duplicate"] is True
    assert answer["recorded"]["fitness"] == pytest.approx(
        stored_trials(served.db, RUN)[0][3], rel=0, abs=0
    )
    assert dump(served.db) == before
    assert len(stored_trials(served.db, RUN)) == 1


def test_a_record_that_is_not_the_pending_trial_is_409_and_changes_nothing(served):
    body = _walked(served, 1)
    assert request(served.url + "api/record", body)[0] == 200
    before = dump(served.db)
    other = {**body, "time_s": body["time_s"] + 1.0}
    status, answer = request(served.url + "api/record", other)
    assert status == 409 and "trial 1 is already recorded" in answer["error"]
    status, answer = request(served.url + "api/record", {**body, "trial": 5})
    assert status == 409 and "not pending; the pending trial is 2" in answer["error"]
    status, answer = request(served.url + "api/record", {**body, "trial": 2})
    assert status == 409 and "GET /api/next first" in answer["error"]  # not handed out
    assert dump(served.db) == before


@pytest.mark.parametrize(
    ("body", "says"),
    [
        ({"attempt": 1, "distance_m": 1.0, "time_s": 5.0}, "'trial' is missing"),
        ({"trial": "1", "distance_m": 1.0, "time_s": 5.0}, "'trial' has the wrong type"),
        ({"trial": True, "distance_m": 1.0, "time_s": 5.0}, "'trial' must be a number"),
        ({"trial": 0, "distance_m": 1.0, "time_s": 5.0}, "counts from 1"),
        ({"trial": 1, "distance_m": 1.0}, "'time_s' is missing"),
        ({"trial": 1, "distance_m": "far", "time_s": 5.0}, "'distance_m' has the wrong type"),
        ({"trial": 1, "distance_m": -1.0, "time_s": 5.0}, "cannot be negative"),
        ({"trial": 1, "distance_m": 1.0, "time_s": 0.0}, "must be positive"),
        ({"trial": 1, "distance_m": 30.0, "time_s": 100.0}, "beyond this run's d_exp"),
        ({"trial": 1, "distance_m": 3.0, "time_s": 1.0}, "faster than"),
        ({"trial": 1, "distance_m": 3.0, "time_s": 12.0, "fell": "yes"}, "'fell' has the wrong"),
        ({"trial": 1}, "give 'distance_m' and 'time_s'"),
        ({"trial": 1, "distance_m": 1.0, "time_s": 5.0, "track": {}}, "either 'track'"),
        ({"trial": 1, "track": {"t": [0, 1], "x": [0, 1]}}, "'y' must be a list"),
        ({"trial": 1, "track": {"t": [1, 0], "x": [0, 1], "y": [0, 0]}}, "time must increase"),
        ([1, 2], "must be a JSON object"),
    ],
)
def test_bad_bodies_are_400_with_a_message_and_change_nothing(served, body, says):
    request(served.url + "api/next")
    before = dump(served.db)
    status, answer = request(served.url + "api/record", body)
    assert status == 400, answer
    assert says in answer["error"]
    assert dump(served.db) == before


def test_bodies_that_are_not_json_or_hold_nan_are_400(served):
    request(served.url + "api/next")
    before = dump(served.db)
    for raw in (b"nonsense", b'{"trial": 1, "distance_m": NaN, "time_s": 5}', b"\xff\xfe"):
        status, answer = request(served.url + "api/record", raw=raw)
        assert status == 400 and "not JSON" in answer["error"], (raw, answer)
    assert dump(served.db) == before


def test_a_retried_discard_drops_one_attempt_and_a_retried_void_voids_once(served):
    request(served.url + "api/next")
    body = {"trial": 1, "attempt": 1, "why": "cable caught"}
    for _ in range(2):
        status, answer = request(served.url + "api/discard", body)
        assert status == 200 and answer["discarded"]["attempt"] == 1
    assert (
        cli("robot", "status", RUN, "--db", served.db, "--json", "--no-plot")[1].count(
            '"discarded": 1'
        )
        == 1
    )
    status, answer = request(served.url + "api/discard", {**body, "why": "another reason"})
    assert status == 409 and "attempt 1 is not pending" in answer["error"]
    record = _walked(served, 1)
    assert record["attempt"] == 2
    assert request(served.url + "api/record", {**record, "attempt": 1})[0] == 409
    assert request(served.url + "api/record", record)[0] == 200
    void = {"trial": 1, "why": "typed 65 s for 6.5 s"}
    for duplicate in (False, True):
        status, answer = request(served.url + "api/void", void)
        assert status == 200 and answer["voided"] == [1] and answer["duplicate"] is duplicate
        assert answer["next_trial"] == 1
    assert stored_trials(served.db, RUN) == []
    status, answer = request(served.url + "api/void", {"trial": 4, "why": "x"})
    assert status == 409 and "trial 4 is not recorded" in answer["error"]
    status, answer = request(served.url + "api/void", {"trial": 1, "why": "  "})
    assert status == 400 and "'why' is empty" in answer["error"]


def test_a_track_posted_is_measured_as_the_cli_measures_its_csv(served, tmp_path):
    from gaitopt.lab.track import write_csv

    track, fell = declared.track(request(served.url + "api/next")[1]["request"]["params"])
    body = {"trial": 1, "attempt": 1, "fell": fell, "track": {
        "t": track.time_s.tolist(), "x": track.x_m.tolist(), "y": track.y_m.tolist()}}  # fmt: skip
    assert request(served.url + "api/record", body)[0] == 200
    assert request(served.url + "api/record", body)[1]["duplicate"] is True
    reference = tmp_path / "ref.sqlite"
    start_run(reference, tmp_path / "space.toml")
    cli("robot", "next", RUN, "--db", reference)
    write_csv(track, tmp_path / "track.csv")
    argv = ["robot", "record", RUN, "--db", reference, "--track", tmp_path / "track.csv"]
    assert cli(*argv, *(["--fell"] if fell else []))[0] == 0
    assert stored_trials(served.db, RUN) == stored_trials(reference, RUN)


def test_status_gives_the_running_best_the_recommendation_and_the_trials_left(served):
    for trial in (1, 2, 3):
        assert request(served.url + "api/record", _walked(served, trial))[0] == 200
    status, answer = request(served.url + "api/status")
    assert status == 200
    _, cli_json = cli("robot", "status", RUN, "--db", served.db, "--json", "--no-plot")
    expected = json.loads(cli_json)
    for key in ("recorded", "budget_trials", "fitness", "policy_params", "policy_mean_fitness"):
        assert answer[key] == expected[key], key
    assert answer["trials_left"] == 8 - 3
    rows = stored_trials(served.db, RUN)
    points = [
        SearchPoint(i, f, bool(fell), tuple(json.loads(x))) for i, x, _, f, _, _, fell in rows
    ]
    np.testing.assert_array_equal(answer["running_best"], running_best(points))
    assert answer["reasons"] == ["reached" if not r[6] else "fell" for r in rows]
    assert answer["pending_request"] is None and answer["previous"]["trial"] == 3
    request(served.url + "api/next")
    answer = request(served.url + "api/status")[1]
    assert answer["pending_request"]["trial"] == 4


def test_a_token_is_needed_when_given(tmp_path):
    db = tmp_path / "gaitopt.sqlite"
    start_run(db, declared.write_space(tmp_path / "space.toml"))
    server = Server(db, token="field-secret-1").start()
    try:
        assert request(server.url + "api/next")[0] == 401
        assert request(server.url + "api/next", token="wrong-token")[0] == 401
        status, answer = request(server.url + "api/next", token="field-secret-1")
        assert status == 200 and answer["request"]["trial"] == 1
    finally:
        server.stop()


@pytest.mark.parametrize(
    ("extra", "says"),
    [
        (["--host", "0.0.0.0"], "opens the run to the network; give --token"),
        (["--token", "short"], "at least 8 printable characters"),
        (["--port", "70000"], "--port must be in [0, 65535]"),
    ],
)
def test_serve_refuses_bad_options_in_one_line(tmp_path, extra, says):
    db = tmp_path / "gaitopt.sqlite"
    start_run(db, declared.write_space(tmp_path / "space.toml"))
    out = subprocess.run(
        [sys.executable, "-m", "gaitopt.cli", "robot", "serve", RUN, "--db", str(db), *extra],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 2
    [line] = out.stderr.splitlines()
    assert says in line


def test_serve_refuses_an_unknown_run_or_database(tmp_path):
    db = tmp_path / "gaitopt.sqlite"
    start_run(db, declared.write_space(tmp_path / "space.toml"))
    for argv, says in (
        (["other", "--db", str(db)], "no run 'other'"),
        ([RUN, "--db", str(tmp_path / "none.sqlite")], "no such database"),
    ):
        out = subprocess.run(
            [sys.executable, "-m", "gaitopt.cli", "robot", "serve", *argv, "--port", "0"],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert out.returncode == 2 and says in out.stderr and len(out.stderr.splitlines()) == 1


def test_a_record_by_the_server_removes_the_request_file_the_cli_wrote(served):
    request_file = served.db.with_name(f"{RUN}.next.json")
    assert cli("robot", "next", RUN, "--db", served.db)[0] == 0
    assert request_file.exists()
    assert request(served.url + "api/record", _walked(served, 1))[0] == 200
    assert not request_file.exists()


def test_status_follows_a_record_made_by_the_cli_beside_the_server(served):
    body = _walked(served, 1)
    assert request(served.url + "api/record", body)[0] == 200
    assert request(served.url + "api/status")[1]["recorded"] == 1
    assert request(served.url + "api/status")[1]["recorded"] == 1  # asked again: the same
    code, out = cli("robot", "next", RUN, "--db", served.db, "--json")
    distance_m, time_s, fell = declared.walk(json.loads(out)["params"])
    argv = ["robot", "record", RUN, "--db", served.db, "--distance", repr(distance_m)]
    assert cli(*argv, "--time", repr(time_s), *(["--fell"] if fell else []))[0] == 0
    answer = request(served.url + "api/status")[1]
    assert answer["recorded"] == 2 and answer["running_best"][-1] >= answer["fitness"][0]
    assert request(served.url + "api/next")[1]["request"]["trial"] == 3


def test_a_busy_database_is_503_and_the_same_post_goes_through_after(served):
    from gaitopt.experiments.opening import open_store

    body = _walked(served, 1)
    with open_store(served.db, create=False) as store, store.exclusive():  # another writer
        status, answer = request(served.url + "api/record", body)
        assert status == 503 and "another gaitopt process" in answer["error"]
        assert stored_trials(served.db, RUN) == []
    status, answer = request(served.url + "api/record", body)
    assert status == 200 and answer["duplicate"] is False
    assert len(stored_trials(served.db, RUN)) == 1
