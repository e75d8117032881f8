"""What the terminal says agrees with itself and with the store (issue 17).

Progress line, closing table and ``gaitopt status`` name the same "best trial";
a resumed run's progress starts from the stored best; a refused command prints no
progress; ``status`` of a run another process holds says "running".
"""

from __future__ import annotations

import csv
import json
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gaitopt.cli import experiment as experiment_cli
from gaitopt.cli import main
from gaitopt.experiments import status
from gaitopt.experiments.opening import open_store
from gaitopt.experiments.progress import ProgressBar
from gaitopt.experiments.records import RunInfo

from .conftest import write_synthetic

BEST = re.compile(r"best trial (\d+\.\d+)(?: \((\S+)\))?")


def _status(db: Path, capsys) -> dict[str, dict]:
    capsys.readouterr()
    assert main(["status", "--db", str(db), "--json"]) == 0
    return {r["run"]: r for r in json.loads(capsys.readouterr().out)["runs"]}


def _table(out: str) -> dict[str, list[str]]:
    lines = out.splitlines()
    header = next(i for i, line in enumerate(lines) if line.startswith("configuration"))
    rows = {}
    for line in lines[header + 2 :]:
        cells = line.split()
        if len(cells) == 9:
            rows[cells[0]] = cells[1:]
    return rows


def test_progress_table_and_status_name_the_same_best_trial(tmp_path, capsys):
    toml = write_synthetic(tmp_path / "s.toml", budget=30, episodes=1)
    db = tmp_path / "e.sqlite"
    assert main(["experiment", str(toml), "--db", str(db), "--workers", "1"]) == 0
    captured = capsys.readouterr()
    last = captured.err.strip().splitlines()[-1]
    value, where = BEST.search(last).groups()
    header = next(line for line in captured.out.splitlines() if line.startswith("configuration"))
    assert "best trial" in header and "best ind. mean" in header
    table = _table(captured.out)
    assert set(table) == {"syn-pgrl2", "syn-pso2"}
    best_trial = {run: cells[6] for run, cells in table.items()}  # the "best trial" column
    assert best_trial[where] == value == max(best_trial.values())
    status = _status(db, capsys)
    assert {run: f"{r['best_search_fitness']:.3f}" for run, r in status.items()} == best_trial
    # the other column is another quantity: the best individual's mean over R trials
    assert all(float(cells[7]) <= float(best_trial[run]) + 1.0 for run, cells in table.items())


def _interrupted(toml: Path, db: Path, monkeypatch, after: int = 40) -> list[str]:
    """Run ``toml`` and press Ctrl-C once ``after`` trials are stored; the command's argv."""

    class CtrlC(ProgressBar):
        def trial(self, plan, record) -> None:
            super().trial(plan, record)
            if self.new == after:
                raise KeyboardInterrupt

    args = ["experiment", str(toml), "--db", str(db), "--workers", "1"]
    with monkeypatch.context() as m:
        m.setattr(experiment_cli, "ProgressBar", CtrlC)
        assert main(args) == 130
    return args


def test_a_resumed_run_starts_its_progress_from_the_stored_best(tmp_path, capsys, monkeypatch):
    toml = write_synthetic(tmp_path / "s.toml", budget=60, episodes=2)
    db = tmp_path / "e.sqlite"
    args = _interrupted(toml, db, monkeypatch)
    stored = max(r["best_search_fitness"] for r in _status(db, capsys).values())
    capsys.readouterr()
    assert main(args) == 0
    lines = capsys.readouterr().err.splitlines()
    assert "resuming: 40 of" in lines[0]
    first_best = float(BEST.search(lines[1]).group(1))  # the line before any new trial
    assert lines[1].split()[1].startswith("40/")
    assert first_best == pytest.approx(stored, abs=5e-4)


def test_a_refused_command_prints_its_error_and_no_progress(tmp_path, capsys):
    toml = write_synthetic(tmp_path / "s.toml", budget=30, episodes=1)
    db = tmp_path / "e.sqlite"
    assert main(["experiment", str(toml), "--db", str(db), "--workers", "1", "--quiet"]) == 0
    toml.write_text(toml.read_text().replace("n_dims = 4", "n_dims = 5"))
    capsys.readouterr()
    assert main(["experiment", str(toml), "--db", str(db), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "different configuration" in err
    assert "trials" not in err


def test_status_of_a_run_another_process_holds_says_running(tmp_path, capsys, monkeypatch):
    toml = write_synthetic(tmp_path / "s.toml", budget=30, episodes=1)
    db = tmp_path / "e.sqlite"
    args = _interrupted(toml, db, monkeypatch)
    before = {run: r["state"] for run, r in _status(db, capsys).items()}
    assert "finished" not in before.values() and "running" not in str(before)
    holder = subprocess.Popen(  # holds the run lock as a running experiment does
        [
            sys.executable,
            "-c",
            "import sys, time\n"
            "from gaitopt.experiments.opening import open_store\n"
            "with open_store(sys.argv[1]) as s, s.exclusive():\n"
            "    print('held', flush=True); time.sleep(60)\n",
            str(db),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "held"
        assert main(args) == 2  # the lock is held: this command is refused
        status = _status(db, capsys)
        assert {r["state"] for r in status.values()} == {f"running (pid {holder.pid})"}
        capsys.readouterr()
        assert main(["status", "--db", str(db)]) == 0
        assert f"running (pid {holder.pid})" in capsys.readouterr().out
    finally:
        holder.kill()
        holder.wait()
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline and "running" in str(_status(db, capsys)):
        time.sleep(0.05)
    assert {run: r["state"] for run, r in _status(db, capsys).items()} == before


def test_export_numbers_from_1_and_the_database_from_0(tmp_path, capsys):
    toml = write_synthetic(tmp_path / "s.toml", budget=12, episodes=2)
    db = tmp_path / "e.sqlite"
    assert main(["experiment", str(toml), "--db", str(db), "--workers", "1", "--quiet"]) == 0
    out = tmp_path / "t.csv"
    assert main(["export", "--db", str(db), "--out", str(out)]) == 0
    with out.open() as f:
        rows = list(csv.DictReader(f))
    search = [r for r in rows if r["phase"] == "search"]
    reeval = [r for r in rows if r["phase"] == "reeval"]
    assert {int(r["episode"]) for r in rows} == {1, 2}
    assert sorted({int(r["trial_index"]) for r in search}) == list(range(1, 13))
    assert min(int(r["individual"]) for r in reeval) == 1
    assert sorted({int(r["repetition"]) for r in reeval}) == [1, 2, 3]
    with open_store(db, create=False) as store:
        stored = list(store.iter_trials())
    assert {t["episode"] for t in stored} == {0, 1}
    assert min(t["trial_index"] for t in stored if t["phase"] == "search") == 0
    assert len(stored) == len(rows)


def test_walk_replays_the_best_recorded_trial_of_a_robot_run(tmp_path, capsys):
    db = tmp_path / "r.sqlite"
    base = ["--db", str(db)]
    assert main(["robot", "start", "mine", "--trials", "10", "--d-exp", "0.5", *base]) == 0
    for distance, time_s, fell in [("0.2", "3", True), ("0.5", "4", False), ("0.3", "5", True)]:
        assert main(["robot", "next", "mine", *base, "--json"]) == 0
        record = ["robot", "record", "mine", *base, "--distance", distance, "--time", time_s]
        assert main(record + (["--fell"] if fell else [])) == 0
    with open_store(db, create=False) as store:
        trials = sorted(store.iter_trials(), key=lambda t: -t["fitness"])
    best = trials[0]
    assert best["trial_index"] == 1  # the second recorded trial, the only one that reached
    capsys.readouterr()
    assert main(["walk", "--db", str(db), "--run", "mine", "--json"]) == 0
    captured = capsys.readouterr()
    assert "best of episode 1" in captured.err
    walked = json.loads(captured.out)
    assert walked["params"] == json.loads(best["params"])
    assert walked["seed"] in {t["seed"] for t in trials if t["x"] == best["x"]}


def test_kill_9_of_a_pooled_run_prints_no_leaked_semaphore_warning(tmp_path):
    """The pool's workers release its named semaphores when their driver is killed.

    Before, the driver's resource tracker did, once the last worker had gone, and
    wrote "There appear to be 5 leaked semaphore objects" to the terminal the
    killed command shared with the next one. The tracker writes to the killed
    command's stderr: it is read to its end (every process holding it gone).
    """
    toml = write_synthetic(tmp_path / "s.toml", budget=4000, episodes=2)
    db = tmp_path / "e.sqlite"
    proc = subprocess.Popen(
        [sys.executable, "-m", "gaitopt.cli", "experiment", str(toml), "--db", str(db)]
        + ["--workers", "2", "--quiet"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 60
        while proc.poll() is None and time.monotonic() < deadline and _trials(db) < 200:
            time.sleep(0.01)
        assert proc.poll() is None, "the run ended before it could be killed"
        proc.kill()
        proc.wait()  # reaped, as a shell does: the workers see their driver gone
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert "leaked" not in err and "resource_tracker" not in err, err


def _trials(db: Path) -> int:
    import sqlite3

    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=1.0) as conn:
            return conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0]
    except sqlite3.Error:
        return 0


def test_status_shows_no_episodes_for_the_hand_tuned_reference():
    identity = {
        "budget_trials": 1000,
        "optimizer": {"method": "reference", "preset": None, "settings": []},
        "protocol": {"top_k": 10, "reevals": 10},
    }
    info = RunInfo("hand-tuned", "hand-tuned", "fig2.toml", identity, 10, 1, 1, 0, 1000, 1)
    row = status.status_row(info)
    assert (row["state"], row["search_planned"], row["reeval_planned"]) == ("finished", 0, 1000)
    search = {**identity, "optimizer": {"method": "pgrl", "preset": "pgrl2", "settings": []}}
    other = status.status_row(RunInfo("pgrl2", "pgrl2", "fig2.toml", search, 10, 3))
    lines = status.status_table([row, other]).splitlines()
    assert next(line for line in lines if line.startswith("hand-tuned")).split()[1:3] == [
        "-",
        "0/0",
    ]
    assert next(line for line in lines if line.startswith("pgrl2")).split()[1] == "3/10"


def test_status_of_a_running_store_gives_its_pace_and_what_is_left():
    identity = {
        "budget_trials": 100,
        "optimizer": {"method": "pgrl", "preset": "pgrl2", "settings": []},
        "protocol": {"top_k": 2, "reevals": 3},
    }
    running = RunInfo("a", "a", "x.toml", identity, 2, 1, 2, 150, 6)  # 50 + 6 left
    done = RunInfo("b", "b", "x.toml", identity, 2, 2, 2, 200, 12)
    rows = [status.status_row(i, holder=123) for i in (running, done)]
    assert [r["state"] for r in rows] == ["running (pid 123)", "finished"]
    assert [status.trials_left(r) for r in rows] == [56, 0]
    times = [1.8e9 + 20.0 - 2.0 * i for i in range(11)]  # 11 trials in 20 s, newest first
    pace = status.running_pace(rows, times)
    assert pace["trials_per_s"] == pytest.approx(0.5)
    assert (pace["from_trials"], pace["trials_left"]) == (11, 56)
    assert pace["seconds_left"] == pytest.approx(112.0)
    line = status.pace_line(pace)
    assert "0.5 trials/s over the last 11 trials" in line and "56 trials left" in line
    # nothing runs, or no span to read a rate from: no pace
    idle = [status.status_row(i) for i in (running, done)]
    assert status.running_pace(idle, times) is None
    assert status.running_pace(rows, times[:1]) is None
    assert status.running_pace(rows, [1.8e9, 1.8e9]) is None
