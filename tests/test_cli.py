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
    assert sum(r["table_i"] for r in rows) == 13
    beyond = [r["name"] for r in rows if not r["table_i"]]
    assert beyond == ["k_step_p", "k_step_r"]  # the step adjustment's gains, after Table I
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

    for tty in (True, False):
        slow = TrialProgress(600.0)
        slow._clock = lambda: now[0]
        slow._start, slow._next, slow._tty = 0.0, PROGRESS_AFTER_WALL_S, tty
        for tick in range(1501):  # a tick every 10 ms of wall time: 15 s
            now[0] = tick / 100
            slow(None, tick * 0.02)
        slow.finish()
        err = capsys.readouterr().err
        if tty:
            assert err.endswith("\n") and err.count("\n") == 1  # one line, rewritten in place
            shown = err.strip("\n").split("\r")[1:]
            assert len(shown) == 25  # twice a second from 3 s to 15 s
        else:  # into a file: whole lines, every 10 s, and no carriage return
            assert "\r" not in err and err.endswith("\n")
            shown = err.splitlines()
            assert len(shown) == 2
        assert shown[0] == "walk: 6.0 of at most 600 s simulated (3 s wall)"
        last = "30.0 s simulated (15 s wall)" if tty else "26.0 s simulated (13 s wall)"
        assert shown[-1] == "walk: " + last.replace(" s sim", " of at most 600 s sim")


@pytest.mark.parametrize("tty", [True, False])
def test_a_count_of_trials_is_one_line_at_a_terminal_and_whole_lines_in_a_file(monkeypatch, tty):
    import io

    from gaitopt import terminal

    stream = io.StringIO()
    stream.isatty = lambda: tty  # type: ignore[method-assign]
    clock = [0.0]
    monkeypatch.setattr(terminal.time, "monotonic", lambda: clock[0])
    show = terminal.count_printer("ablation", stream)
    for done in range(6):
        clock[0] = 4.0 * done  # a trial every 4 s
        show(done, 5)
    text = stream.getvalue()
    assert text.endswith("ablation: 5/5 trials\n") and text.count("\n") == (1 if tty else 3)
    if tty:
        assert text.count("\r") == 6
    else:  # the first, at most one every 10 s (at 12 s), the last
        assert "\r" not in text
        assert text.splitlines() == [f"ablation: {n}/5 trials" for n in (0, 3, 5)]
