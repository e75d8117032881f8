"""``gaitopt experiment --dry-run``: an estimate, and nothing started or written."""

from __future__ import annotations

import json

import pytest

from gaitopt.cli import main
from gaitopt.experiments import cli as experiments_cli


@pytest.fixture
def nothing_may_start(monkeypatch):
    """Any executor or store opened by the command fails the test."""

    def forbidden(*args, **kwargs):
        raise AssertionError("a dry run started an executor or opened the database")

    monkeypatch.setattr(experiments_cli, "make_executor", forbidden)
    monkeypatch.setattr(experiments_cli, "open_store", forbidden)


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
