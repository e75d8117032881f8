"""The simulated robot as the operator's robot: request file in, tracker CSV out."""

from __future__ import annotations

import os
import random
import signal
import sqlite3
import subprocess
import sys
from pathlib import Path

from gaitopt.definition.trial import TrialDefinition
from gaitopt.experiments import config as cfg
from gaitopt.lab.driver import SimulatedRobot
from gaitopt.lab.request import read_json
from gaitopt.lab.track import write_csv

TRIALS = 6
D_EXP_M = 0.5
REPO = Path(__file__).resolve().parents[2]
LAST_STDERR = "last-command-stderr.txt"
"""What the last command of :func:`cli_killed_after` wrote on stderr, in its folder."""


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


class KillTimes:
    """When the kill -9 tests kill a command: at a random share of a command's time.

    A command's time is measured once, but on a shared machine it varies with the load
    (tests running beside it): a kill that comes after the command has ended missed it,
    so the next command is killed too, sooner (the time estimate shrinks by
    ``shrink``), until one lands. ``due`` says whether the next command is killed.
    """

    def __init__(
        self, rng: random.Random, command_s: float, share: tuple[float, float], shrink: float = 0.7
    ) -> None:
        self.rng = rng
        self.command_s = command_s
        self.share = share
        self.shrink = shrink
        self.due = False
        self.kills = 0
        self.landed = 0

    def delay_s(self) -> float:
        """Seconds after its start to kill the next command."""
        return self.rng.uniform(*self.share) * self.command_s

    def record(self, killed_at_s: float | None, rc: int | None) -> None:
        """What came of a command run with ``killed_at_s`` (None: not to be killed):
        ``rc`` None if the kill landed."""
        if killed_at_s is None:
            return
        self.kills += 1
        if rc is None:
            self.landed += 1
            self.due = False
        else:
            self.command_s *= self.shrink
            self.due = True


def cli_killed_after(args: list[str], cwd: Path, kill_after_s: float | None) -> int | None:
    """The real CLI in a process of its own, in ``cwd``, killed by SIGKILL after
    ``kill_after_s`` seconds (None: never). Returns its exit code, or None if it was
    killed before it ended; its stderr goes to ``cwd / LAST_STDERR`` (for failures)."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO / "src"), str(REPO)])}
    with open(cwd / LAST_STDERR, "wb") as stderr:
        proc = subprocess.Popen(
            [sys.executable, "-m", "gaitopt.cli", *args],
            cwd=cwd,
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=stderr,
        )
    if kill_after_s is None:
        return proc.wait(timeout=60)
    try:
        return proc.wait(timeout=kill_after_s)
    except subprocess.TimeoutExpired:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        return None
