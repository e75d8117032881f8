"""``gaitopt experiment --dry-run``: an estimate, and nothing started or written."""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import pytest

from gaitopt.cli import experiment as experiment_cli
from gaitopt.cli import main
from gaitopt.experiments.engine import Listener

from .conftest import write_synthetic


@pytest.fixture
def nothing_may_start(monkeypatch):
    """Any executor or store opened by the command fails the test."""

    def forbidden(*args, **kwargs):
        raise AssertionError("a dry run started an executor or opened the database")

    monkeypatch.setattr(experiment_cli, "make_executor", forbidden)
    monkeypatch.setattr(experiment_cli, "open_store", forbidden)


def test_dry_run_prints_an_estimate_and_writes_nothing(
    synthetic_toml, tmp_path, capsys, nothing_may_start
):
    db = tmp_path / "sub" / "e.sqlite"
    assert main(["experiment", str(synthetic_toml), "--db", str(db), "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "dry run" in out and "syn-pgrl2" in out and "syn-pso2" in out
    assert "total: " in out and "core-hours" in out
    assert not db.exists() and not db.parent.exists()


def test_dry_run_of_the_robot_counts_the_protocol(tmp_path, capsys, nothing_may_start):
    db = tmp_path / "robot.sqlite"
    args = ["experiment", "pgrl2", "--db", str(db), "--dry-run", "--json"]
    args += ["--trials", "5", "--episodes", "2", "--top", "3", "--reevals", "2"]
    assert main(args) == 0
    result = json.loads(capsys.readouterr().out)
    [run] = result["runs"]
    assert run["trials"] == 2 * 5 + 2 * 3 * 2
    assert run["trial_s"] > 0 and run["sim_s"] > 0
    assert result["core_s"] == pytest.approx(run["trials"] * run["trial_s"])
    assert list(tmp_path.iterdir()) == []


def test_dry_run_still_checks_the_configuration(tmp_path, capsys):
    assert main(["experiment", "no-such-config", "--db", str(tmp_path / "x"), "--dry-run"]) == 2
    assert "error" in capsys.readouterr().err


def _run(toml: Path, db: Path, *extra: str) -> None:
    args = ["experiment", str(toml), "--db", str(db), "--workers", "1", "--quiet", *extra]
    assert main(args) == 0


def _dry_run(toml: Path, db: Path, capsys, *extra: str) -> dict:
    capsys.readouterr()
    assert main(["experiment", str(toml), "--db", str(db), "--dry-run", "--json", *extra]) == 0
    return json.loads(capsys.readouterr().out)


def _no_executor(*args, **kwargs):
    raise AssertionError("a dry run started an executor")


@pytest.fixture(autouse=True)
def no_executor_in_a_dry_run(monkeypatch):
    """While a dry run runs, starting an executor fails the test (the real runs may)."""
    dry_run = experiment_cli._dry_run

    def guarded(*args):
        with pytest.MonkeyPatch.context() as m:
            m.setattr(experiment_cli, "make_executor", _no_executor)
            return dry_run(*args)

    monkeypatch.setattr(experiment_cli, "_dry_run", guarded)


def _files(folder: Path) -> dict[str, bytes]:
    """Every file of ``folder`` with its bytes (a -wal or -shm file left behind shows)."""
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


def test_dry_run_of_a_partly_stored_experiment_estimates_what_is_left(tmp_path, capsys):
    toml = write_synthetic(tmp_path / "s.toml", budget=60, episodes=2)  # 60 + 3 * 3 per episode
    db = tmp_path / "runs" / "e.sqlite"
    fresh = _dry_run(toml, db, capsys)
    assert not db.parent.exists()
    _run(toml, db, "--episodes", "1")  # interrupted after its first episode, in effect
    before = _files(db.parent)
    partial = _dry_run(toml, db, capsys)
    assert _files(db.parent) == before  # byte-identical, and nothing created beside it
    assert fresh["db_exists"] is False and partial["db_exists"] is True
    for f, p in zip(fresh["runs"], partial["runs"], strict=True):
        assert f["trials"] == p["trials"] == 2 * 60 + 2 * 3 * 3
        assert f["stored"] == 0 and f["left"] == f["trials"]
        assert p["stored"] == 60 + 3 * 3 and p["left"] == p["trials"] - p["stored"]
        assert p["left_core_s"] == pytest.approx(p["left"] * p["trial_s"])
    assert partial["left_core_s"] < partial["core_s"]

    capsys.readouterr()
    assert main(["experiment", str(toml), "--db", str(db), "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "138 trials stored" in out and "total: 276 trials" in out and "left: 138 trials" in out
    assert _files(db.parent) == before


def test_dry_run_after_an_interrupted_run_subtracts_exactly_the_stored_trials(
    tmp_path, capsys, monkeypatch
):
    toml = write_synthetic(tmp_path / "s.toml", budget=60, episodes=2)
    db = tmp_path / "e.sqlite"

    class CtrlC(Listener):  # Ctrl-C once 25 trials are stored
        def __init__(self, label: str) -> None:
            self.stored = 0

        def trial(self, plan, record) -> None:
            self.stored += 1
            if self.stored == 25:
                raise KeyboardInterrupt

        def finish(self) -> None:
            pass

    with monkeypatch.context() as m:
        m.setattr(experiment_cli, "ProgressBar", CtrlC)
        args = ["experiment", str(toml), "--db", str(db), "--workers", "1"]
        assert main(args) == 130
    result = _dry_run(toml, db, capsys)
    assert sum(r["stored"] for r in result["runs"]) == 25
    assert sum(r["left"] for r in result["runs"]) == 2 * (2 * 60 + 2 * 3 * 3) - 25


def test_dry_run_of_a_finished_experiment_has_nothing_left(tmp_path, capsys):
    toml = write_synthetic(tmp_path / "s.toml", budget=30, episodes=1)
    db = tmp_path / "e.sqlite"
    _run(toml, db)
    before = _files(tmp_path)
    result = _dry_run(toml, db, capsys)
    assert [r["left"] for r in result["runs"]] == [0, 0]
    assert [r["stored"] for r in result["runs"]] == [30 + 3 * 3] * 2
    assert result["left_core_s"] == 0 and result["core_s"] > 0
    fewer = _dry_run(toml, db, capsys, "--reevals", "2")  # another run name: nothing stored
    assert [r["stored"] for r in fewer["runs"]] == [0, 0]
    assert _files(tmp_path) == before


def test_dry_run_refuses_a_changed_configuration_as_the_run_does(tmp_path, capsys):
    toml = write_synthetic(tmp_path / "s.toml", budget=30, episodes=1)
    db = tmp_path / "e.sqlite"
    _run(toml, db)
    toml.write_text(toml.read_text().replace('preset = "pgrl2"', 'preset = "pgrl1"'))
    before = _files(tmp_path)
    capsys.readouterr()
    assert main(["experiment", str(toml), "--db", str(db), "--dry-run"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "different configuration" in err and "optimizer.preset" in err
    assert _files(tmp_path) == before


def _other_schema(path: Path) -> None:
    conn = sqlite3.connect(path)
    conn.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT)")
    conn.execute("INSERT INTO meta VALUES ('schema_version', '999')")
    conn.commit()
    conn.close()


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda p: p.write_text("not a database\n" * 20), "not an SQLite database"),
        (_other_schema, "schema version 999"),
    ],
)
def test_dry_run_refuses_a_database_the_run_refuses(tmp_path, capsys, make, message):
    toml = write_synthetic(tmp_path / "s.toml")
    db = tmp_path / "e.sqlite"
    make(db)
    before = _files(tmp_path)
    assert main(["experiment", str(toml), "--db", str(db), "--dry-run"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and "Traceback" not in err
    assert _files(tmp_path) == before


def test_dry_run_table_stays_aligned_with_long_run_names():
    from gaitopt.experiments.estimate import PlanEstimate, format_estimate

    rows = [
        PlanEstimate("pgrl-pr", 1075, 0.7, 33.6),
        PlanEstimate("pgrl-ss-as-nopr[budget_trials=200,top_k=5,reevals=3]", 1075, 0.9, 39.0, 5),
    ]
    from gaitopt.experiments.schedule import Machine, WallRange

    table = format_estimate(rows, Machine(2, 2, 0.0), WallRange(60.0, 300.0, 0.9))
    header, *lines = table.splitlines()[:3]
    end = header.index("trials") + len("trials")
    for line in lines:
        assert line[end - 4 : end] == "1075", line


def test_calibration_takes_the_best_rate_not_a_slow_first_trial():
    from gaitopt.experiments.estimate import calibrated_trial_s

    # the first trial paid 3 s for compiling the model; both simulated 10 s and 20 s
    assert calibrated_trial_s([3.5, 0.4], [10.0, 20.0]) == pytest.approx(0.02 * 15.0)
    # nothing simulated (a trial refused at once): the mean CPU time
    assert calibrated_trial_s([0.01, 0.03], [0.0, 0.0]) == pytest.approx(0.02)


def test_dry_run_shows_its_calibration_progress_unless_asked_for_json(
    synthetic_toml, tmp_path, capsys
):
    db = tmp_path / "x.sqlite"
    assert main(["experiment", str(synthetic_toml), "--db", str(db), "--dry-run"]) == 0
    err = capsys.readouterr().err
    assert "calibrating: 0/" in err
    done = err.rsplit("calibrating: ", 1)[1].split(" trials")[0]
    assert done.split("/")[0] == done.split("/")[1] != "0"  # it ends at total/total
    assert main(["experiment", str(synthetic_toml), "--db", str(db), "--dry-run", "--json"]) == 0
    assert "calibrating" not in capsys.readouterr().err
