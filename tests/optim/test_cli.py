"""``gaitopt optimize`` on synthetic problems: JSON output and one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from gaitopt.cli import main


def test_optimize_json(capsys):
    rc = main(
        [
            "optimize",
            "--problem",
            "cliff",
            "--dim",
            "8",
            "--method",
            "pgrl",
            "--preset",
            "pgrl2",
            "--trials",
            "1000",
            "--seed",
            "3",
            "--json",
        ]
    )
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["trials"] == 1000 and len(out["best_x"]) == 8
    assert out["best_value"] > out["start_value"]  # PGRL improves on the start
    # deterministic
    main(
        [
            "optimize",
            "--problem",
            "cliff",
            "--method",
            "pgrl",
            "--preset",
            "pgrl2",
            "--trials",
            "1000",
            "--seed",
            "3",
            "--json",
        ]
    )
    again = json.loads(capsys.readouterr().out)
    assert again["best_x"] == out["best_x"]


def test_settings_override_reach_the_optimiser(capsys):
    args = [
        "optimize",
        "--problem",
        "sphere",
        "--dim",
        "3",
        "--method",
        "pso",
        "--trials",
        "90",
        "--json",
    ]
    main(args)
    a = json.loads(capsys.readouterr().out)
    main(args + ["--set", "J=5", "--set", "w=0.9"])
    b = json.loads(capsys.readouterr().out)
    assert b["settings"] == {"J": 5, "w": 0.9} and a["best_x"] != b["best_x"]


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--problem", "cliff", "--method", "foo"], "unknown method 'foo'; known: pgrl"),
        (["--problem", "nope"], "unknown problem 'nope'; known: cliff"),
        # without --problem, optimize runs a configuration on the robot (experiments)
        (["--method", "pso"], "--method apply to --problem"),
        (["--problem", "cliff", "--dim", "0"], "argument --dim: must be in [1, 1000], got 0"),
        (
            ["--problem", "cliff", "--trials", "0"],
            "argument --trials: must be in [1, 100000], got 0",
        ),
        (["--problem", "cliff", "--dim", "x"], "expected a whole number in [1, 1000], got 'x'"),
        (["--problem", "cliff", "--set", "eta_min=nan"], "must be finite"),
        (["--problem", "cliff", "--set", "bogus=1"], "unknown setting 'bogus'"),
        (["--problem", "cliff", "--preset", "pso1"], "unknown preset 'pso1'"),
        (["--problem", "cliff", "--set", "eta_min=0.9"], "eta_min <= eta_max"),
    ],
)
def test_bad_input_one_line_exit_2(args, needle, capsys):
    try:
        rc = main(["optimize", *args])
    except SystemExit as exc:  # argparse's own errors
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2
    assert needle in err and err.count("\n") == 1 and "Traceback" not in err


def test_console_script_smoke():
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "gaitopt.cli",
            "optimize",
            "--problem",
            "sphere-noisy",
            "--dim",
            "2",
            "--method",
            "random",
            "--trials",
            "30",
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["trials"] == 30


def test_race_cma_from_the_command_line_reports_how_sure_it_is(capsys):
    argv = ["optimize", "--problem", "cliff", "--method", "race-cma", "--trials", "200"]
    assert main([*argv, "--seed", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["trials"] == 200 and out["best_value"] > out["start_value"]
    assert out["n_samples"] >= 10 and 0 < out["std_error"] < 0.1
    assert abs(out["mean_value"] - out["best_value"]) < 3 * out["std_error"] + 0.02
    # the text output says the same, and what an optimiser without an error gives
    assert main([*argv, "--seed", "1"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[1] == (
        f"its own estimate: {out['mean_value']:.4f} +/- {out['std_error']:.4f} "
        f"(standard error) over {out['n_samples']} trials"
    )
    assert main(["optimize", "--problem", "cliff", "--method", "pgrl", "--trials", "60"]) == 0
    line = capsys.readouterr().out.splitlines()[1]
    assert line.startswith("its own estimate: ") and "+/-" not in line and line.endswith(" trials")
