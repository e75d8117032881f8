"""A team's own walk engine on the robot mode: a declared 4-parameter space end to end.

Operator mode through the CLI (start, next with names and units, records by numbers
and by a track, a discard, status, export), program mode with a driver, the same
trials either way, a changed space refused, the simulated driver refused, kill -9 at
random points, and a run stored before spaces could be declared resumed.
"""

from __future__ import annotations

import csv
import json
import random
import sqlite3
import time
from pathlib import Path

import pytest

from gaitopt.cli import main
from gaitopt.lab.track import write_csv
from tests.lab.declared import (
    NAMES,
    RANGES,
    SEARCHED,
    TRIALS,
    UNITS,
    track,
    uses_track,
    walk,
    write_space,
)
from tests.lab.helpers import LAST_STDERR, KillTimes, cli_killed_after, dump, stored_trials

DRIVER = "tests.lab.declared:Engine"


def robot(*argv: str | Path) -> int:
    return main(["robot", *(str(a) for a in argv)])


def record_args(request: dict, folder: Path) -> list[str]:
    """What the operator types for a request: a track (even trials) or the numbers."""
    params = request["params"]
    if uses_track(request["trial"]):
        rows, fell = track(params)
        csv_file = folder / f"trial{request['trial']}.csv"
        write_csv(rows, csv_file)
        argv = ["--track", str(csv_file)]
    else:
        distance_m, time_s, fell = walk(params)
        argv = ["--distance", repr(distance_m), "--time", repr(time_s)]
    return [*argv, "--trial", str(request["trial"])] + (["--fell"] if fell else [])


def test_operator_mode_shows_the_declared_names_and_program_mode_gets_them(tmp_path, capsys):
    config = write_space(tmp_path / "quintic-walk.toml")
    db = tmp_path / "operator.sqlite"
    assert robot("start", "quintic", "--db", db, "--config", config) == 0
    assert "quintic-walk, 6 trials, d_exp 3 m" in capsys.readouterr().out
    request_file = tmp_path / "next.json"
    requests = {}
    discarded = False
    while True:
        assert robot("next", "quintic", "--db", db, "--out", request_file) == 0
        out = capsys.readouterr().out
        if "finished" in out:
            break
        request = json.loads(request_file.read_text())
        # the file: the declared names, their units, values in their ranges, fixed as fixed
        assert tuple(request["params"]) == NAMES and request["units"] == UNITS
        assert tuple(request["searched"]) == SEARCHED and len(request["x"]) == 3
        assert request["params"]["torso_pitch"] == 0.05
        for name, (low, high) in RANGES.items():
            assert low <= request["params"][name] <= high
        # the screen: one line per parameter with its unit and range
        lines = {line.split()[0]: line for line in out.splitlines() if line.startswith("  ")}
        assert set(lines) == set(NAMES)
        assert lines["freq"].split()[2:] == ["Hz", "in", "[1,", "3]", "searched"]
        assert lines["kp_gain"].split()[2:] == ["1", "in", "[0.01,", "10]", "searched"]
        assert lines["torso_pitch"].split()[1:] == ["0.05000", "rad", "in", "[-0.2,", "0.2]"]
        if request["trial"] == 1:  # the first trial is the declared defaults' gait
            assert request["params"] == pytest.approx(
                {"freq": 1.6, "foot_rise": 0.07, "kp_gain": 1.0, "torso_pitch": 0.05}
            )
        if request["trial"] == 3 and not discarded:
            assert robot("discard", "quintic", "--db", db, "--why", "cable caught") == 0
            discarded = True
            continue
        requests[request["trial"]] = request
        assert robot("record", "quintic", "--db", db, *record_args(request, tmp_path)) == 0
        assert "recorded" in capsys.readouterr().out
    assert sorted(requests) == list(range(1, TRIALS + 1)) and discarded

    assert robot("status", "quintic", "--db", db, "--no-plot") == 0
    out = capsys.readouterr().out
    assert f"trials: {TRIALS}/{TRIALS} recorded, 1 discarded; finished" in out
    policy = [line.split() for line in out.splitlines() if line.startswith("  ")]
    assert [(row[0], row[2]) for row in policy] == [(n, UNITS[n]) for n in NAMES]
    assert robot("status", "quintic", "--db", db, "--json", "--no-plot") == 0
    status = json.loads(capsys.readouterr().out)
    assert tuple(status["policy_params"]) == NAMES and status["policy_units"] == UNITS

    # export: a column per declared name, holding exactly the values sent
    assert main(["export", "--db", str(db), "--out", str(tmp_path / "trials.csv")]) == 0
    with open(tmp_path / "trials.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == TRIALS and set(NAMES) <= set(rows[0])
    for row in rows:
        sent = requests[int(row["trial_index"])]["params"]  # both numbered from 1
        assert {n: float(row[n]) for n in NAMES} == sent
        assert row["psi"] == ""  # the paper's gait is not this run's

    # program mode, a driver of the team's own: the very same trials
    program = tmp_path / "program.sqlite"
    assert robot("start", "quintic", "--db", program, "--config", config) == 0
    assert robot("run", "quintic", "--db", program, "--driver", DRIVER, "--quiet") == 0
    assert stored_trials(program, "quintic") == stored_trials(db, "quintic")
    assert sum(row[6] for row in stored_trials(db, "quintic")) >= 1  # some fell, some not
    assert not all(row[6] for row in stored_trials(db, "quintic"))


def test_a_changed_space_and_the_simulated_driver_are_refused(tmp_path, capsys):
    config = write_space(tmp_path / "quintic-walk.toml")
    db = tmp_path / "lab.sqlite"
    assert robot("start", "quintic", "--db", db, "--config", config) == 0
    assert robot("next", "quintic", "--db", db) == 0
    capsys.readouterr()
    changed = tmp_path / "changed.toml"
    changed.write_text(config.read_text().replace("high = 0.12", "high = 0.14"))
    cases = [
        (["start", "quintic", "--config", changed], "changed: space.parameters.foot_rise.high"),
        (["run", "quintic", "--driver", "sim"], "--driver sim walks only the paper's gait"),
    ]
    for argv, message in cases:
        before = dump(db)
        assert robot(*argv, "--db", db) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err, err
        assert dump(db) == before
    assert robot("start", "quintic", "--db", db, "--config", config) == 0  # unchanged: fine
    assert "exists (same settings)" in capsys.readouterr().out


# --- kill -9 --------------------------------------------------------------------------


def test_kill_9_at_random_points_of_a_declared_run_loses_and_repeats_nothing(tmp_path, capsys):
    """Operator steps and program-mode runs, mixed and killed at random moments.

    After each kill the script does what a person would: ask ``next`` again (or start
    ``run`` again) and carry on. The end is the uninterrupted run's trials, each once.
    """
    trials = 4
    config = write_space(tmp_path / "quintic-walk.toml", trials)
    reference = tmp_path / "reference.sqlite"
    assert robot("start", "quintic", "--db", reference, "--config", config) == 0
    assert robot("run", "quintic", "--db", reference, "--driver", DRIVER, "--quiet") == 0
    capsys.readouterr()

    db = tmp_path / "killed.sqlite"
    args = ["--db", str(db)]
    rng = random.Random(15)
    timings = []  # a command's time, the shorter of two: a kill too late would miss it
    for _ in range(2):
        t0 = time.monotonic()
        status = ["robot", "status", "quintic", "--db", str(reference), "--no-plot"]
        assert cli_killed_after(status, tmp_path, None) == 0
        timings.append(time.monotonic() - t0)
    typical_s = min(timings)
    times = KillTimes(rng, typical_s, (0.2, 0.9))
    commands = 0

    def maybe_killed(argv: list[str]) -> int | None:
        """Every other command is killed, at a random moment of its run (and the next
        one too after a kill that came too late)."""
        nonlocal commands
        commands += 1
        delay = times.delay_s() if commands % 2 or times.due else None
        rc = cli_killed_after(argv, tmp_path, delay)
        times.record(delay, rc)
        return rc

    while maybe_killed(["robot", "start", "quintic", *args, "--config", str(config)]) is None:
        pass
    request_file = tmp_path / "next.json"
    # a bound on the operator's commands, not on wall time (a loaded machine is slow,
    # not wrong)
    for _ in range(40 * trials):
        if len(stored_trials(db, "quintic")) >= trials:
            break
        if rng.random() < 0.3:  # program mode for a trial
            maybe_killed(
                ["robot", "run", "quintic", *args, "--driver", DRIVER, "--max-trials", "1"]
            )
            continue
        request_file.unlink(missing_ok=True)
        rc = maybe_killed(["robot", "next", "quintic", *args, "--out", str(request_file)])
        if rc is None:
            continue
        said = (tmp_path / LAST_STDERR).read_text()
        assert rc == 0, f"robot next exited {rc} after a kill: {said}"
        if not request_file.exists():  # finished: next wrote no request
            break
        request = json.loads(request_file.read_text())
        maybe_killed(["robot", "record", "quintic", *args, *record_args(request, tmp_path)])

    assert stored_trials(db, "quintic") == stored_trials(reference, "quintic")
    with sqlite3.connect(db) as conn:  # one request per trial, never two
        issued = conn.execute("SELECT trial_index FROM lab_issued ORDER BY trial_index").fetchall()
    assert [i for (i,) in issued] == list(range(trials))
    assert times.landed >= 3, (
        f"only {times.landed} of {times.kills} kills landed while a command ran"
    )
    print(
        f"{times.kills} kills, {times.landed} while a command ran; a command takes "
        f"{typical_s:.2f} s"
    )
    # finished, fine
    assert cli_killed_after(["robot", "next", "quintic", *args], tmp_path, None) == 0


# --- a run stored before spaces could be declared -------------------------------------

BEFORE = Path(__file__).parent / "data" / "run_before_declared_spaces.sql"
"""A robot run made by gaitopt before this change (``gaitopt robot start before --trials 5
--d-exp 0.5 --heading-deg 15``; trial 1 recorded 0.5 m in 5 s; trial 2 discarded once,
then recorded 0.3 m in 4 s, fell; trial 3 issued), as SQL (``sqlite3 .dump``)."""

RESULTS = [("0.5", "5", False), ("0.3", "4", True), ("0.4", "4.5", False), ("0.5", "6", False)]


def test_a_run_begun_before_declared_spaces_resumes_exactly(tmp_path, capsys):
    db = tmp_path / "before.sqlite"
    with sqlite3.connect(db) as conn:
        conn.executescript(BEFORE.read_text())
    with sqlite3.connect(db) as conn:
        (issued,) = conn.execute("SELECT params FROM lab_issued WHERE trial_index=2").fetchone()
    opts = ["--trials", "5", "--d-exp", "0.5", "--heading-deg", "15"]
    assert robot("start", "before", "--db", db, *opts) == 0
    out = capsys.readouterr().out
    assert "exists (same settings)" in out and "; 2 recorded" in out
    request_file = tmp_path / "next.json"
    assert robot("next", "before", "--db", db, "--out", request_file) == 0
    request = json.loads(request_file.read_text())
    assert request["trial"] == 3 and request["params"] == json.loads(issued)  # the same one
    assert "space" not in request and len(request["params"]) == 13

    # the rest of the run, and the same run played from the start by today's code
    fresh = tmp_path / "fresh.sqlite"
    assert robot("start", "before", "--db", fresh, *opts) == 0
    for i, (distance, time_s, fell) in enumerate(RESULTS + [("0.45", "5", False)]):
        for target in (db, fresh) if i >= 2 else (fresh,):
            assert robot("next", "before", "--db", target) == 0
            argv = ["--distance", distance, "--time", time_s] + (["--fell"] if fell else [])
            assert robot("record", "before", "--db", target, *argv) == 0
    assert stored_trials(db, "before") == stored_trials(fresh, "before")
    assert len(stored_trials(db, "before")) == 5
