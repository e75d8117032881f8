"""The simulated robot as the operator's robot: request file in, tracker CSV out."""

from __future__ import annotations

import sqlite3
from pathlib import Path

from gaitopt.definition.trial import TrialDefinition
from gaitopt.experiments import config as cfg
from gaitopt.lab.driver import SimulatedRobot
from gaitopt.lab.request import read_json
from gaitopt.lab.track import write_csv

TRIALS = 6
D_EXP_M = 0.5


def real_robot_trial_settings() -> TrialDefinition:
    """The ``trial`` table of the shipped real-robot configuration (what ``--driver sim`` uses)."""
    config = cfg.resolve("real").configurations[0]
    return config.trial


def simulate_to_csv(request_file: Path, csv_file: Path) -> bool:
    """Walk the requested gait on the simulated robot; write its tracker CSV; return fell."""
    robot = SimulatedRobot(real_robot_trial_settings())
    track, fell = robot.simulate(read_json(request_file))
    write_csv(track, csv_file)
    return fell


def stored_trials(db: Path, run: str) -> list[tuple]:
    """(trial_index, x, seed, fitness, distance_m, time_s, fell) of every trial, in order."""
    # a killed command's lock (or its half-made schema, killed in `robot start`) may
    # still be there when the test reads: wait for the lock, read no table as no trials
    with sqlite3.connect(db, timeout=60) as conn:
        try:
            return conn.execute(
                "SELECT trial_index, x, seed, fitness, distance_m, time_s, fell FROM trials "
                "WHERE run=? ORDER BY trial_index",
                (run,),
            ).fetchall()
        except sqlite3.OperationalError as exc:
            if "no such table" in str(exc):
                return []
            raise


def dump(db: Path) -> list[str]:
    """Every row of every table, as SQL (the database's content, not its bytes)."""
    with sqlite3.connect(db) as conn:
        return list(conn.iterdump())
