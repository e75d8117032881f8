"""The experiment commands end to end, on fast synthetic configurations."""

from __future__ import annotations

import json
import os
import random
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gaitopt.cli import main
from gaitopt.experiments.opening import open_store

from .conftest import write_synthetic


def dump(db: Path) -> tuple[list[tuple], list[tuple]]:
    """Every trial's position, vector, seed and fitness, and every chosen individual."""
    with open_store(db, create=False) as store:
        trials = sorted(
            (
                t["run"],
                t["phase"],
                t["episode"],
                t["trial_index"] or -1,
                t["individual"] or -1,
                t["repetition"] or -1,
                t["x"],
                t["seed"],
                t["fitness"],
            )
            for t in store.iter_trials()
        )
        individuals = [
            (r.name, i.individual, i.x, i.episode_mean)
            for r in store.runs()
            for i in store.individuals(r.name)
        ]
    return trials, individuals


def test_experiment_runs_and_resumes(synthetic_toml, tmp_path, capsys):
    db = tmp_path / "e.sqlite"
    args = ["experiment", str(synthetic_toml), "--db", str(db), "--workers", "1", "--quiet"]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "syn-pgrl2" in out and "notch low" in out
    first = dump(db)
    assert len([t for t in first[0] if t[1] == "search"]) == 2 * 2 * 60
    assert len([t for t in first[0] if t[1] == "reeval"]) == 2 * 2 * 3 * 3
    assert main([*args, "--json"]) == 0  # a finished run: nothing new, same numbers
    result = json.loads(capsys.readouterr().out)
    assert [r["summary"]["n"] for r in result["runs"]] == [18, 18]
    assert dump(db) == first

    assert main(["status", "--db", str(db), "--json"]) == 0
    status = json.loads(capsys.readouterr().out)
    assert [r["state"] for r in status["runs"]] == ["finished", "finished"]


def test_same_results_for_one_and_two_workers(synthetic_toml, tmp_path):
    for workers in ("1", "2"):
        db = tmp_path / f"w{workers}.sqlite"
        args = ["experiment", str(synthetic_toml), "--db", str(db), "--workers", workers]
        assert main([*args, "--quiet"]) == 0
    assert dump(tmp_path / "w1.sqlite") == dump(tmp_path / "w2.sqlite")


def test_more_episodes_extend_a_run_and_other_options_make_a_new_one(synthetic_toml, tmp_path):
    db = tmp_path / "e.sqlite"
    base = ["experiment", str(synthetic_toml), "--db", str(db), "--workers", "1", "--quiet"]
    assert main([*base, "--episodes", "1"]) == 0
    assert main([*base, "--episodes", "2"]) == 0
    assert main([*base, "--trials", "30", "--episodes", "1"]) == 0
    with open_store(db) as store:
        names = [r.name for r in store.runs()]
    assert names == [
        "syn-pgrl2",
        "syn-pso2",
        "syn-pgrl2[budget_trials=30]",
        "syn-pso2[budget_trials=30]",
    ]
    full = tmp_path / "full.sqlite"
    assert (
        main(["experiment", str(synthetic_toml), "--db", str(full), "--workers", "1", "--quiet"])
        == 0
    )
    extended = [t for t in dump(db)[0] if "[" not in t[0]]
    assert extended == dump(full)[0]


def test_changed_configuration_under_the_same_name_is_refused(synthetic_toml, tmp_path, capsys):
    db = tmp_path / "e.sqlite"
    args = ["experiment", str(synthetic_toml), "--db", str(db), "--workers", "1", "--quiet"]
    assert main([*args, "--episodes", "1"]) == 0
    text = synthetic_toml.read_text().replace('preset = "pgrl2"', 'preset = "pgrl1"')
    synthetic_toml.write_text(text)
    before = dump(db)
    capsys.readouterr()
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "different configuration" in err and "optimizer.preset" in err
    assert dump(db) == before


@pytest.mark.parametrize(
    "argv, message",
    [
        (["experiment", "fig9"], "unknown configuration or figure 'fig9'"),
        (["experiment", "missing.toml"], "no such configuration file"),
        (["optimize", "--config", "fig3"], "holds several configurations"),
        (["status"], "no such database"),
        (["export", "--out", "x.txt"], "cannot tell the format"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(argv, message, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and err.count("\n") == 1
    assert not (tmp_path / "runs").exists()


def test_unreadable_toml_and_other_schema_exit_2_leaving_db_untouched(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[[configuration]\nname = ")
    assert main(["experiment", str(bad), "--db", str(tmp_path / "x.sqlite")]) == 2
    assert "not valid TOML" in capsys.readouterr().err
    assert not (tmp_path / "x.sqlite").exists()
    old = tmp_path / "old.sqlite"
    import sqlite3

    conn = sqlite3.connect(old)
    conn.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT)")
    conn.execute("INSERT INTO meta VALUES ('schema_version', '999')")
    conn.commit()
    conn.close()
    before = old.read_bytes()
    write_synthetic(tmp_path / "s.toml")
    assert main(["experiment", str(tmp_path / "s.toml"), "--db", str(old), "--workers", "1"]) == 2
    assert "schema version 999" in capsys.readouterr().err
    assert old.read_bytes() == before


def test_unreachable_scheduler_exits_2_quickly(synthetic_toml, tmp_path, capsys):
    db = tmp_path / "e.sqlite"
    start = time.monotonic()
    assert (
        main(
            ["experiment", str(synthetic_toml), "--db", str(db), "--scheduler", "tcp://127.0.0.1:1"]
        )
        == 2
    )
    assert time.monotonic() - start < 15
    assert "cannot reach the Dask scheduler" in capsys.readouterr().err
    assert not db.exists()


def test_export_csv_and_parquet(synthetic_toml, tmp_path):
    db = tmp_path / "e.sqlite"
    assert (
        main(
            [
                "experiment",
                str(synthetic_toml),
                "--db",
                str(db),
                "--workers",
                "1",
                "--episodes",
                "1",
                "--quiet",
            ]
        )
        == 0
    )
    n = len(dump(db)[0])
    assert main(["export", "--db", str(db), "--out", str(tmp_path / "t.csv")]) == 0
    lines = (tmp_path / "t.csv").read_text().splitlines()
    assert len(lines) == n + 1 and lines[0].startswith("run,phase,episode")
    pq = pytest.importorskip("pyarrow.parquet")
    assert (
        main(
            ["export", "--db", str(db), "--format", "parquet", "--out", str(tmp_path / "t.parquet")]
        )
        == 0
    )
    table = pq.read_table(tmp_path / "t.parquet")
    assert table.num_rows == n and "fitness" in table.column_names


def _run_cli(args: list[str], cwd: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    return subprocess.Popen(
        [sys.executable, "-m", "gaitopt.cli", *args],
        cwd=cwd,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )


def _stored_trials(db: Path) -> int:
    """How many trials a running driver has committed (read-only, WAL allows it)."""
    if not db.exists():
        return 0
    try:
        conn = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=1.0)
        try:
            return conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0]
        finally:
            conn.close()
    except sqlite3.Error:
        return 0  # the schema is being created


def test_kill_9_at_random_moments_then_resume_gives_the_uninterrupted_trials(tmp_path):
    """The real CLI, killed with SIGKILL several times, ends with exactly the same trials.

    Each kill comes when the run has stored a random number of trials (so the test
    does not depend on the machine's speed), in the search phase or in the
    re-evaluations, with the pool's batches in flight.
    """
    toml = write_synthetic(tmp_path / "kill.toml", budget=400, episodes=3)
    args = ["experiment", str(toml), "--workers", "2", "--quiet"]
    reference = tmp_path / "reference.sqlite"
    done = subprocess.run(
        [sys.executable, "-m", "gaitopt.cli", *args, "--db", str(reference)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    expected = dump(reference)
    total = len(expected[0])

    db = tmp_path / "killed.sqlite"
    rng = random.Random(20260)
    targets = sorted(int(rng.uniform(0.02, 0.97) * total) for _ in range(4))
    kills = []
    for target in targets:
        proc = _run_cli([*args, "--db", str(db)], tmp_path)
        deadline = time.monotonic() + 60
        while _stored_trials(db) < target and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.002)
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            kills.append(_stored_trials(db))
        proc.wait()
        try:
            os.killpg(proc.pid, signal.SIGKILL)  # the pool's orphans, if any are left
        except ProcessLookupError:
            pass
    mid_run = [k for k in kills if 0 < k < total]
    assert len(mid_run) >= 3, f"only {mid_run} of {targets} kills landed mid-run"
    final = subprocess.run(
        [sys.executable, "-m", "gaitopt.cli", *args, "--db", str(db)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert final.returncode == 0, final.stderr
    assert dump(db) == expected
