"""The stand-in robot: a simulated robot unlike the model, measured as a real one is."""

from __future__ import annotations

import dataclasses
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from gaitopt.cli import main
from gaitopt.experiments import config as cfg
from gaitopt.lab import driver
from gaitopt.lab.request import make_request
from gaitopt.params import DEFAULTS

from .helpers import stored_trials

TRIALS = 8
D_EXP_M = 0.4


def robot(*argv: str | Path) -> int:
    return main(["robot", *(str(a) for a in argv)])


def _request(seed: int = 11):
    return make_request(
        run="r",
        trial=1,
        attempt=1,
        budget_trials=TRIALS,
        params=DEFAULTS,
        seed=seed,
        d_exp_m=D_EXP_M,
        heading_deg=0.0,
        searched=(),
        x=(),
        issued_utc="2026-12-19T00:00:00Z",
    )


def test_the_stand_in_is_not_the_model_and_is_seeded():
    real = cfg.resolve("real").configurations[0].trial
    label, standin = driver.load_driver("standin", trial=real)
    assert label == "driver:standin"
    assert standin.trial.robot == driver.STANDIN_ROBOT != real.robot
    assert standin.trial.world.friction_range == driver.STANDIN_FLOOR
    assert standin.trial.d_exp_m == real.d_exp_m and standin.trial.objective == real.objective
    assert standin.tracker_rate_hz == 10.0 and standin.tracker_noise_m == 0.01
    a, fell_a = standin.simulate(_request())
    b, fell_b = standin.simulate(_request())
    assert (a.time_s.tolist(), a.x_m.tolist(), a.y_m.tolist(), fell_a) == (
        b.time_s.tolist(),
        b.x_m.tolist(),
        b.y_m.tolist(),
        fell_b,
    )
    quiet = dataclasses.replace(standin, tracker_noise_m=0.0)
    clean, _ = quiet.simulate(_request())
    noise = a.y_m - clean.y_m
    assert 0.005 < float(noise.std()) < 0.02  # the scanner's 1 cm, per sample
    model, _ = driver.SimulatedRobot(real, tracker_rate_hz=10.0).simulate(_request())
    assert model.x_m.tolist() != clean.x_m.tolist()  # another body, another floor


def test_the_stand_in_tracker_reports_millimetres_and_milliseconds():
    standin = driver.standin()
    track, _ = standin.simulate(_request())
    exact, _ = dataclasses.replace(standin, tracker_resolution_m=0.0, tracker_clock_s=0.0).simulate(
        _request()
    )
    for got, raw in ((track.x_m, exact.x_m), (track.y_m, exact.y_m), (track.time_s, exact.time_s)):
        thousandths = got * 1000.0
        assert np.allclose(thousandths, np.round(thousandths), rtol=0.0, atol=1e-6)
        assert np.all(np.abs(got - raw) <= 0.0005 + 1e-12)  # rounded, not shifted
        assert got.tolist() != raw.tolist()


def _stored(db: Path) -> int:
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as conn:
            return conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0]
    except sqlite3.Error:
        return 0


def test_a_stand_in_run_killed_mid_trial_resumes_with_the_uninterrupted_trials(tmp_path):
    start = ["start", "jupp", "--trials", TRIALS, "--d-exp", D_EXP_M]
    reference = tmp_path / "reference.sqlite"
    assert robot(*start, "--db", reference) == 0
    assert robot("run", "jupp", "--db", reference, "--driver", "standin", "--quiet") == 0
    expected = stored_trials(reference, "jupp")
    assert len(expected) == TRIALS

    db = tmp_path / "killed.sqlite"
    assert robot(*start, "--db", db) == 0
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2] / "src")}
    argv = [sys.executable, "-m", "gaitopt.cli", "robot", "run", "jupp", "--db", str(db)]
    argv += ["--driver", "standin", "--quiet"]
    proc = subprocess.Popen(argv, cwd=tmp_path, env=env, stdout=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while _stored(db) < TRIALS // 2 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(0.05)  # into the next trial's walk
    killed_at = _stored(db)
    if proc.poll() is None:
        os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert 0 < killed_at < TRIALS, killed_at
    assert robot("run", "jupp", "--db", db, "--driver", "standin", "--quiet") == 0
    assert stored_trials(db, "jupp") == expected
