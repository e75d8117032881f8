"""The command line, run as a user runs it."""

import json
import subprocess
import sys

import pytest

from gaitopt.cli import main


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "gaitopt.cli", *args], capture_output=True, text=True, timeout=120
    )


def test_walk_json_has_the_promised_fields():
    result = run_cli("walk", "--json", "--seed", "2", "--d-exp", "0.5")
    assert result.returncode == 0, result.stderr
    record = json.loads(result.stdout)
    for key in (
        "distance_m",
        "time_s",
        "fell",
        "reached",
        "speed_mps",
        "top_speed_mps",
        "fitness",
        "seed",
    ):
        assert key in record
    assert record["seed"] == 2
    assert record["reached"] is True


def test_walk_set_changes_the_parameter(capsys):
    assert main(["walk", "--json", "--d-exp", "0.3", "--set", "psi=1.8", "--set", "K^r=0.1"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["params"]["psi"] == 1.8 and record["params"]["k_r"] == 0.1


@pytest.mark.parametrize(
    "bad",
    [
        ["--set", "speed=1"],
        ["--set", "psi=100"],
        ["--set", "psi=nan"],
        ["--set", "psi"],
        ["--set", "psi=fast"],
        ["--d-exp", "-1"],
    ],
)
def test_walk_bad_input_is_one_line_and_exit_2(bad):
    result = run_cli("walk", *bad)
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0
    assert "Traceback" not in result.stderr
    assert result.stdout == ""


def test_params_lists_all_thirteen(capsys):
    assert main(["params", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == 13
    psi = next(r for r in rows if r["name"] == "psi")
    assert psi["unit"] == "Hz" and "P1" in psi["sets"] and psi["low"] < psi["default"] < psi["high"]


def test_a_reader_that_leaves_early_gets_no_traceback():
    """`gaitopt params --json | true`: the pipe is closed before gaitopt writes."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "gaitopt.cli", "params", "--json"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    proc.stdout.close()  # the reader is gone before the interpreter has started
    stderr = proc.stderr.read().decode()
    proc.wait(timeout=60)
    assert "Traceback" not in stderr and "Exception ignored" not in stderr, stderr
    assert proc.returncode == 141


def test_params_text_has_a_description_column(capsys):
    from gaitopt.params import PARAMETERS

    assert main(["params"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split()[-1] == "description"
    column = lines[0].index("description")
    assert len(lines) == 1 + len(PARAMETERS)
    for p, line in zip(PARAMETERS, lines[1:], strict=True):
        assert line.split()[:2] == [p.name, p.symbol]
        assert line[column:] == p.description


def test_a_long_trial_shows_its_progress_and_a_short_one_prints_nothing(capsys):
    from gaitopt.terminal import PROGRESS_AFTER_WALL_S, TrialProgress

    now = [0.0]
    quick = TrialProgress(60.0)
    quick._clock = lambda: now[0]
    quick._start, quick._next = 0.0, PROGRESS_AFTER_WALL_S
    for tick in range(100):  # 100 ticks within the first seconds of wall time
        now[0] = tick * PROGRESS_AFTER_WALL_S / 200
        quick(None, tick * 0.02)
    quick.finish()
    assert capsys.readouterr().err == ""

    slow = TrialProgress(600.0)
    slow._clock = lambda: now[0]
    slow._start, slow._next = 0.0, PROGRESS_AFTER_WALL_S
    for tick in range(1001):  # a tick every 10 ms of wall time: 10 s
        now[0] = tick / 100
        slow(None, tick * 0.02)
    slow.finish()
    err = capsys.readouterr().err
    assert err.endswith("\n") and err.count("\n") == 1  # one line, rewritten in place
    shown = err.strip("\n").split("\r")[1:]
    assert shown[0] == "walk: 6.0 of at most 600 s simulated (3 s wall)"
    assert shown[-1] == "walk: 20.0 of at most 600 s simulated (10 s wall)"
    assert len(shown) == 15  # twice a second from 3 s to 10 s
