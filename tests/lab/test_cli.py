"""gaitopt robot: an operator session against the simulated robot, refusals, kill -9."""

from __future__ import annotations

import json
import random
import struct
import sys
import time
from pathlib import Path

import pytest

from gaitopt.cli import main
from gaitopt.experiments.opening import open_store
from gaitopt.lab import journal
from gaitopt.lab.track import format_csv
from tests.lab.helpers import (
    D_EXP_M,
    TRIALS,
    KillTimes,
    cli_killed_after,
    dump,
    simulate_to_csv,
    stored_trials,
)


def robot(*argv: str | Path) -> int:
    return main(["robot", *(str(a) for a in argv)])


def start(db: Path, name: str = "jupp") -> None:
    assert robot("start", name, "--db", db, "--trials", TRIALS, "--d-exp", D_EXP_M) == 0


def test_operator_session_with_tracker_csvs_equals_program_mode(tmp_path, capsys):
    """A script plays the operator: next, walk the simulated robot, record its track."""
    db = tmp_path / "operator.sqlite"
    start(db)
    request_file = tmp_path / "next.json"
    discarded = False
    while True:
        assert robot("next", "jupp", "--db", db, "--out", request_file) == 0
        out = capsys.readouterr().out
        if "finished" in out:
            break
        request = json.loads(request_file.read_text())
        assert f"trial {request['trial']} of {TRIALS}" in out
        if request["trial"] == 3 and not discarded:  # the robot left the tracker's area
            assert robot("discard", "jupp", "--db", db, "--why", "left the area") == 0
            discarded = True
            continue
        csv_file = tmp_path / f"trial{request['trial']}.csv"
        fell = simulate_to_csv(request_file, csv_file)
        argv = ["record", "jupp", "--db", db, "--track", csv_file, "--trial", request["trial"]]
        assert robot(*argv, *(["--fell"] if fell else [])) == 0
    assert request["attempt"] == 2 if request["trial"] == 3 else True

    assert robot("status", "jupp", "--db", db, "--json", "--plot", tmp_path / "fig5.png") == 0
    status = json.loads(capsys.readouterr().out)
    assert status["finished"] and status["recorded"] == TRIALS and status["discarded"] == 1
    pytest.importorskip("matplotlib")
    assert png_size(tmp_path / "fig5.png") == FIG5_PX

    # program mode, unattended, on the simulated robot: the very same trials
    program = tmp_path / "program.sqlite"
    start(program)
    assert robot("run", "jupp", "--db", program, "--driver", "sim", "--quiet") == 0
    assert stored_trials(program, "jupp") == stored_trials(db, "jupp")
    assert len(stored_trials(db, "jupp")) == TRIALS
    with open_store(db, create=False) as store:  # the tracks are kept, exactly
        kept = journal.load_track(store, "jupp", TRIALS - 1)
    assert format_csv(kept) == csv_file.read_text()


@pytest.fixture
def issued_run(tmp_path, capsys):
    """A run with trial 1 recorded and trial 2 issued."""
    db = tmp_path / "lab.sqlite"
    start(db)
    assert robot("next", "jupp", "--db", db) == 0
    assert robot("record", "jupp", "--db", db, "--distance", "0.5", "--time", "5") == 0
    assert robot("next", "jupp", "--db", db) == 0
    capsys.readouterr()
    return db


def test_void_takes_a_recorded_trial_back_and_next_asks_for_it_again(issued_run, capsys):
    db = issued_run  # trial 1 recorded (0.5 m in 5 s), trial 2 issued, same batch
    argv = ["void", "jupp", "--db", db, "--trial", "1", "--why", "typed 0.5 for 0.05"]
    assert robot(*argv) == 0
    out = capsys.readouterr().out
    assert out.startswith("trial 1 voided (typed 0.5 for 0.05)") and "asks for trial 1" in out
    assert stored_trials(db, "jupp") == []
    assert robot("next", "jupp", "--db", db, "--json") == 0
    request = json.loads(capsys.readouterr().out)
    assert request["trial"] == 1 and request["attempt"] == 2
    assert robot("status", "jupp", "--db", db, "--no-plot") == 0
    assert "0/6 recorded, 0 discarded, 1 voided" in capsys.readouterr().out


def _csv(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "track.csv"
    path.write_text(text)
    return path


BAD_RECORDS = [
    (["--distance", "-0.2", "--time", "5"], "cannot be negative"),
    (["--distance", "0.3", "--time", "0"], "must be positive"),
    (["--distance", "0.3", "--time", "nan"], "finite"),
    (["--distance", "abc", "--time", "3"], "'abc' is not a number"),
    (["--distance", "0.5", "--time", "0.5"], "faster than v_max"),
    (["--distance", "30", "--time", "60"], "beyond this run's d_exp = 0.5 m"),
    (["--distance", "0.3", "--time", "1e300"], "the time of a trial must be in (0, 3600] s"),
    (["--distance", "0.5", "--time", "5", "--fell"], "cannot have fallen"),
    (["--distance", "0.3"], "give --distance M and --time S"),
    (["--distance", "0.3", "--time", "5", "--trial", "1"], "trial 1 is already recorded"),
    (["--distance", "0.3", "--time", "5", "--trial", "7"], "trial 7 is not pending"),
    (["--track", "{tmp}/missing.csv"], "no such file"),
    (["--track", "CSV:0,0,0\n1,0.1,0\n0.5,0.2,0\n"], "line 3: time goes backwards"),
    (["--track", "CSV:t,x,y\n0,0,0\n1,0.1\n"], "line 3: expected 3 columns (t, x, y)"),
    (["--track", "CSV:t,x\n0,0\n1,0.1\n"], "has no column 'y'"),
    (["--track", "CSV:0,0,0\n1,x,0\n"], "line 2: t, x and y must be numbers"),
    (["--track", "CSV:0,0,0\n9,0.6,0\n", "--fell"], "the track reaches d_exp"),
]


@pytest.mark.parametrize(("extra", "message"), BAD_RECORDS)
def test_bad_records_are_one_line_exit_2_and_leave_the_db_untouched(
    issued_run, tmp_path, capsys, extra, message
):
    args = []
    for a in extra:
        if a.startswith("CSV:"):
            a = str(_csv(tmp_path, a[4:]))
        args.append(a.replace("{tmp}", str(tmp_path)))
    before = dump(issued_run)
    assert robot("record", "jupp", "--db", issued_run, *args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("gaitopt: error: ") and message in err, err
    assert dump(issued_run) == before


def test_recorded_twice_no_pending_and_unknown_runs_are_refused(tmp_path, capsys):
    db = tmp_path / "lab.sqlite"
    start(db)
    capsys.readouterr()
    cases = [
        (["record", "jupp", "--distance", "0.4", "--time", "5"], "no trial is pending"),
        (["discard", "jupp", "--why", "x"], "no trial is pending"),
        (["next", "ghost"], "no run 'ghost'"),
        (["status", "ghost"], "no run 'ghost'"),
        (["start", "bad/name"], "run name"),
        (
            ["start", "jupp", "--trials", "7"],
            "other settings (changed: budget_trials, trial.d_exp_m)",
        ),
        (["start", "other", "--config", "fig2"], "holds several configurations"),
        (
            ["run", "jupp", "--driver", "nomodule"],
            "--driver must be 'sim', 'standin' or MODULE:CLASS",
        ),
        (["run", "jupp", "--driver", "no_such_module_xyz:Robot"], "cannot import"),
    ]
    for argv, message in cases:
        before = dump(db)
        assert robot(*argv, "--db", db) == 2, argv
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err, (argv, err)
        assert dump(db) == before
    assert robot("next", "jupp", "--db", db) == 0
    assert robot("record", "jupp", "--db", db, "--distance", "0.4", "--time", "5") == 0
    capsys.readouterr()
    assert robot("record", "jupp", "--db", db, "--distance", "0.4", "--time", "5") == 2
    assert "trial 1 is already recorded" in capsys.readouterr().err
    assert robot("next", "jupp", "--db", tmp_path / "absent.sqlite") == 2
    assert not (tmp_path / "absent.sqlite").exists()


def _record_by_hand(db: Path, n: int) -> None:
    for _ in range(n):
        assert robot("next", "jupp", "--db", db) == 0
        assert robot("record", "jupp", "--db", db, "--distance", "0.4", "--time", "5") == 0


def test_gaitopt_status_shows_no_reevaluations_for_a_robot_run(tmp_path, capsys):
    """The robot mode never re-evaluates: not planned, and no reason to be unfinished."""
    db = tmp_path / "lab.sqlite"
    start(db)
    _record_by_hand(db, 2)
    capsys.readouterr()
    assert main(["status", "--db", str(db), "--json"]) == 0
    [row] = json.loads(capsys.readouterr().out)["runs"]
    assert row["search_trials"] == 2 and row["search_planned"] == TRIALS
    assert row["reeval_trials"] == 0 and row["reeval_planned"] is None
    assert row["state"] == "in progress (gaitopt robot)"

    _record_by_hand(db, TRIALS - 2)
    capsys.readouterr()
    assert main(["status", "--db", str(db), "--json"]) == 0
    [row] = json.loads(capsys.readouterr().out)["runs"]
    assert row["reeval_planned"] is None and row["state"] == "finished"
    assert main(["status", "--db", str(db)]) == 0
    line = next(x for x in capsys.readouterr().out.splitlines() if x.startswith("jupp"))
    best = line.split()[6]
    assert line.split() == ["jupp", "1/1", f"{TRIALS}/{TRIALS}", "-", "-", "-", best, "finished"]


FIG5_PX = (1540, 836)
"""``gaitopt.report.figures.evolution_plot``: 7.0 x 3.8 in saved at 220 dpi."""


def png_size(path: Path) -> tuple[int, int]:
    """(width, height) in pixels of a PNG file; fails unless it is one."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR", path
    return struct.unpack(">II", data[16:24])


def test_robot_status_plot_is_the_reports_fig5_and_follows_the_trials(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    from gaitopt.report import data, figures

    db = tmp_path / "lab.sqlite"
    start(db)
    _record_by_hand(db, 2)
    capsys.readouterr()
    assert robot("status", "jupp", "--db", db) == 0
    png = tmp_path / "jupp.png"  # beside the database by default
    assert f"plot: {png}" in capsys.readouterr().out
    assert png_size(png) == FIG5_PX
    with open_store(db, create=False) as store:
        report_png = figures.evolution_plot(
            data.load_run(store, "jupp"), tmp_path / "report.png", first_trial=1
        )
    assert report_png.read_bytes() == png.read_bytes()  # drawn by the report's code

    two_trials = png.read_bytes()
    _record_by_hand(db, 1)
    assert robot("status", "jupp", "--db", db) == 0
    assert png_size(png) == FIG5_PX and png.read_bytes() != two_trials


def test_the_robot_plot_names_its_line_for_what_it_is(tmp_path, capsys, monkeypatch):
    """The line is the best mean of a gait so far: where the leader, walked again,
    scores less it falls, and the legend says so rather than calling it a best."""
    pytest.importorskip("matplotlib")
    from gaitopt.report import data, figures

    db = tmp_path / "lab.sqlite"
    start(db)
    for distance in ("0.5", "0.1", "0.3"):  # the first gait walked again scores less
        assert robot("next", "jupp", "--db", db) == 0
        assert robot("record", "jupp", "--db", db, "--distance", distance, "--time", "5") == 0
    drawn = []
    monkeypatch.setattr(figures, "_save", lambda fig, path: drawn.append(fig) or Path(path))
    capsys.readouterr()
    assert robot("status", "jupp", "--db", db) == 0
    [fig] = drawn
    labels = [t.get_text() for legend in fig.legends for t in legend.get_texts()]
    with open_store(db, create=False) as store:
        run = data.load_run(store, "jupp")
    line = data.running_best(run.search[0])
    falls = bool((line[1:] < line[:-1]).any())
    assert falls  # PGRL 2 walks its first gait three times: 1.2, then a mean of 0.604
    assert labels[0] == figures.running_best_label(run)
    assert labels[0].startswith("best mean so far (a gait's mean over its trials")
    assert ("it falls where the leader, tried again, scores less" in labels[0]) == falls
    assert not any(label.startswith("episode") for label in labels)


def test_robot_status_without_matplotlib_says_so_and_writes_no_plot(tmp_path, capsys, monkeypatch):
    db = tmp_path / "lab.sqlite"
    start(db)
    _record_by_hand(db, 1)
    for module in ("matplotlib", "matplotlib.figure"):
        monkeypatch.setitem(sys.modules, module, None)  # import fails, as if not installed
    capsys.readouterr()
    assert robot("status", "jupp", "--db", db) == 0
    out = capsys.readouterr().out
    assert "no plot: matplotlib is not installed" in out and "pip install 'gaitopt[plot]'" in out
    assert robot("status", "jupp", "--db", db, "--json") == 0
    assert json.loads(capsys.readouterr().out)["plot"] is None
    assert not (tmp_path / "jupp.png").exists()


# --- kill -9 --------------------------------------------------------------------------


def test_kill_9_at_random_points_of_an_operator_session_loses_and_repeats_nothing(tmp_path, capsys):
    """The operator's commands, killed at random moments, end with the uninterrupted trials.

    The script does what an operator would after a crash: it asks ``next`` again and
    runs whatever trial it is given. A killed ``record`` may or may not have stored
    its trial; ``next`` tells which, and the trial is never stored twice.
    """
    reference = tmp_path / "reference.sqlite"
    start(reference)
    assert robot("run", "jupp", "--db", reference, "--driver", "sim", "--quiet") == 0
    capsys.readouterr()

    db = tmp_path / "killed.sqlite"
    rng = random.Random(6)
    request_file = tmp_path / "next.json"
    args = ["--db", str(db)]
    stored_then_killed = 0

    # a command's time, measured here: kills fall from its first third (Python's
    # imports) to its end (where it works on the database)
    timings = []
    for _ in range(2):  # the shorter of two: a kill too late would miss the command
        t0 = time.monotonic()
        status = ["robot", "status", "jupp", "--db", str(reference), "--no-plot"]
        assert cli_killed_after(status, tmp_path, None) == 0
        timings.append(time.monotonic() - t0)
    typical_s = min(timings)
    times = KillTimes(rng, typical_s, (0.3, 1.0))

    def maybe_killed(argv: list[str]) -> int | None:
        """About half the commands are killed (and the next one after a kill that came
        too late)."""
        delay = times.delay_s() if rng.random() < 0.45 or times.due else None
        rc = cli_killed_after(argv, tmp_path, delay)
        times.record(delay, rc)
        return rc

    while (
        maybe_killed(
            ["robot", "start", "jupp", *args, "--trials", str(TRIALS), "--d-exp", str(D_EXP_M)]
        )
        is None
    ):
        pass
    # a bound on the operator's commands, not on wall time (a loaded machine is slow,
    # not wrong): each trial needs a next and a record, each killed at most a few times
    for _ in range(40 * TRIALS):
        request_file.unlink(missing_ok=True)
        if maybe_killed(["robot", "next", "jupp", *args, "--out", str(request_file)]) is None:
            continue
        if not request_file.exists():  # finished: next wrote no request
            break
        request = json.loads(request_file.read_text())
        csv_file = tmp_path / "track.csv"
        fell = simulate_to_csv(request_file, csv_file)
        argv = ["robot", "record", "jupp", *args, "--track", str(csv_file)]
        argv += ["--trial", str(request["trial"])] + (["--fell"] if fell else [])
        before = len(stored_trials(db, "jupp"))
        if maybe_killed(argv) is None and len(stored_trials(db, "jupp")) > before:
            stored_then_killed += 1  # killed after its commit: next must not repeat it
        # killed or not: ask next again

    assert stored_trials(db, "jupp") == stored_trials(reference, "jupp")
    assert len(stored_trials(db, "jupp")) == TRIALS
    assert times.landed >= 3, (
        f"only {times.landed} of {times.kills} kills landed while a command ran"
    )
    print(
        f"{times.kills} kills, {times.landed} while a command ran, {stored_then_killed} of "
        f"them a record after its commit; a command takes {typical_s:.2f} s"
    )
    # finished, still fine
    assert cli_killed_after(["robot", "next", "jupp", *args], tmp_path, None) == 0


def test_robot_status_says_how_sure_race_cma_is_and_pgrl_gives_no_error(tmp_path, capsys):
    """race-cma's recommendation comes with its standard error (text and JSON), and where
    its search stands; PGRL's mean of its policy's own trials has no error, and says so
    by leaving it out."""
    db = tmp_path / "lab.sqlite"  # the shipped configuration, as docs/real-robot.md starts it
    argv = ["--db", db, "--config", "real-race-cma", "--trials", 30, "--d-exp", D_EXP_M]
    assert robot("start", "jupp", *argv) == 0
    stages = {}
    for k in range(30):  # walks, and a fall every third trial
        capsys.readouterr()
        assert robot("status", "jupp", "--db", db, "--no-plot") == 0
        lines = capsys.readouterr().out.splitlines()
        stages[k] = next(x for x in lines if x.startswith("optimiser: "))
        assert robot("next", "jupp", "--db", db) == 0
        record = ["--distance", "0.2", "--fell"] if k % 3 == 2 else ["--distance", "0.5"]
        assert robot("record", "jupp", "--db", db, *record, "--time", f"{4 + k % 5 * 0.25}") == 0
    # 9 parameters: generations of 10 candidates and the mean; the last 6 of 30 trials
    # would not hold another generation: after two generations (22 trials) it races
    assert stages[0] == (
        "optimiser: searching around the mean gait (CMA-ES, 10 candidates and the mean per "
        "generation, step size 0.050 of each range); from trial 23 on, a race walks the "
        "best gaits found again to choose the one it recommends"
    )
    assert all(stages[k].startswith("optimiser: searching") for k in range(22))
    assert all("from trial 23 on" in stages[k] for k in range(22))
    assert stages[22].startswith("optimiser: racing to choose the recommendation: round 1 of ")
    assert stages[22].endswith("(8 race trials left)")
    capsys.readouterr()
    assert robot("status", "jupp", "--db", db, "--json", "--no-plot") == 0
    status = json.loads(capsys.readouterr().out)
    assert status["finished"]
    mean, se, n = (status[k] for k in ("policy_mean_fitness", "policy_std_error", "policy_samples"))
    assert n >= 2 and 0.0 < se < 1.0 and 0.0 < mean < 2.0
    assert robot("status", "jupp", "--db", db, "--no-plot") == 0
    out = capsys.readouterr().out
    assert "optimiser: " not in out  # finished: nothing left to search or race
    line = next(x for x in out.splitlines() if "current policy" in x)
    assert line == (
        f"current policy: estimated fitness {mean:.3f} +/- {se:.3f} (standard error) "
        f"over {n} trials"
    )
    assert robot("next", "jupp", "--db", db) == 0  # finished: the result, not the luckiest
    assert capsys.readouterr().out.splitlines()[-1] == (
        f"{line} (its parameters: gaitopt robot status jupp)"
    )

    other = tmp_path / "pgrl.sqlite"
    start(other)
    _record_by_hand(other, 4)
    capsys.readouterr()
    assert robot("status", "jupp", "--db", other, "--json", "--no-plot") == 0
    status = json.loads(capsys.readouterr().out)
    assert status["policy_std_error"] is None and status["policy_mean_fitness"] is not None
    assert robot("status", "jupp", "--db", other, "--no-plot") == 0
    out = capsys.readouterr().out
    assert f"mean fitness {status['policy_mean_fitness']:.3f} over" in out and "+/-" not in out
    assert status["stage"].startswith("PGRL iteration ")  # the paper's method says its own
    assert f"optimiser: {status['stage']}" in out


ONE_SEARCHED = """
[[configuration]]
name = "one-knob"
optimizer = { method = "pgrl", preset = "pgrl2" }
budget_trials = 4
start = "defaults"
trial = { d_exp_m = 0.5 }

[[configuration.parameter]]
name = "freq"
unit = "Hz"
low = 1.0
high = 3.0
default = 1.6

[[configuration.parameter]]
name = "lean"
unit = "rad"
low = 0.0
high = 0.3
fixed = 0.1
"""


def test_every_hint_a_command_prints_carries_the_database_it_was_given(tmp_path, capsys):
    """Copied as printed, the next step works: the hints of start and of next."""
    toml = tmp_path / "one.toml"
    toml.write_text(ONE_SEARCHED)
    db = tmp_path / "h.sqlite"
    assert robot("start", "h", "--config", toml, "--db", db) == 0
    out = capsys.readouterr().out
    assert "1 parameter searched;" in out and f"next: gaitopt robot next h --db {db}" in out
    assert robot("next", "h", "--db", db) == 0
    hint = capsys.readouterr().out.splitlines()[-1]
    assert hint.startswith(f"then: gaitopt robot record h --db {db} --distance M --time S")
    words = hint.split("  ")[0].split()[1:]  # as the operator copies it, values filled in
    words = [{"M": "0.3", "S": "4"}.get(w, w) for w in words if w != "[--fell]"]
    assert main(words[1:]) == 0
    assert "trial 1/4 recorded: 0.300 m in 4.00 s" in capsys.readouterr().out
