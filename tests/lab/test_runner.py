"""Program mode: the unattended runner over drivers that discard, get stuck or fail."""

from __future__ import annotations

import dataclasses

import pytest

from gaitopt.cli import main
from gaitopt.experiments import config as cfg
from gaitopt.experiments.opening import open_store
from gaitopt.lab import journal
from gaitopt.lab.driver import DiscardTrial, RobotDriver, SimulatedRobot
from gaitopt.lab.measurement import Measurement
from gaitopt.lab.request import TrialRequest
from gaitopt.lab.runner import MAX_DISCARDS_IN_A_ROW, run_unattended
from gaitopt.lab.session import Session, SessionError

CONFIG = dataclasses.replace(
    cfg.resolve("real").configurations[0].with_overrides(budget_trials=4),
    trial=dataclasses.replace(cfg.resolve("real").configurations[0].trial, d_exp_m=0.5),
)


class Walker:
    """Walks 0.1 m per trial number; discards trial 2's first attempt."""

    def __init__(self) -> None:
        self.seen: list[tuple[int, int]] = []

    def run_trial(self, request: TrialRequest) -> Measurement:
        self.seen.append((request.trial, request.attempt))
        if request.trial == 2 and request.attempt == 1:
            raise DiscardTrial("left the area")
        return Measurement(0.1 * request.trial, 5.0)


class Stuck:
    def run_trial(self, request: TrialRequest) -> Measurement:
        raise DiscardTrial("tracker lost")


class Broken:
    def run_trial(self, request: TrialRequest) -> Measurement:
        raise RuntimeError("serial port closed")


class NaN:
    def run_trial(self, request: TrialRequest) -> Measurement:
        return Measurement(float("nan"), 5.0)


class Nothing:
    def run_trial(self, request: TrialRequest) -> None:
        return None


@pytest.fixture
def session(tmp_path):
    with open_store(tmp_path / "lab.sqlite") as store:
        yield Session.start(store, "jupp", CONFIG)[0]


def test_drivers_follow_the_protocol():
    assert isinstance(Walker(), RobotDriver) and isinstance(SimulatedRobot(), RobotDriver)


def test_runner_records_every_trial_and_retries_a_discarded_one(session):
    walker = Walker()
    assert run_unattended(session, walker, max_trials=2) == 2
    assert walker.seen == [(1, 1), (2, 1), (2, 2)]
    assert run_unattended(session, walker) == 2  # the rest; then it is finished
    assert run_unattended(session, walker) == 0
    progress = session.progress()
    assert progress.finished and progress.recorded == 4 and progress.discarded == 1


def test_a_stuck_driver_stops_the_run(session):
    with pytest.raises(SessionError, match=f"{MAX_DISCARDS_IN_A_ROW} times in a row"):
        run_unattended(session, Stuck())
    assert len(journal.discards(session.store, "jupp")) == MAX_DISCARDS_IN_A_ROW
    assert session.progress().recorded == 0


def test_a_failing_driver_leaves_the_trial_pending(session):
    with pytest.raises(RuntimeError, match="serial port"):
        run_unattended(session, Broken())
    assert session.progress().recorded == 0
    assert session.pending().trial == 1


@pytest.mark.parametrize(
    ("driver", "returned", "why"),
    [
        ("NaN", "Measurement(distance_m=nan", "distance_m must be a finite number, got nan"),
        ("Nothing", "None", "must be a Measurement or a TrackedTrial, got None"),
    ],
)
def test_a_driver_result_refused_says_the_driver_returned_it_and_the_trial_waits(
    tmp_path, capsys, driver, returned, why
):
    db = str(tmp_path / "lab.sqlite")
    assert main(["robot", "start", "jupp", "--db", db, "--trials", "4"]) == 0
    capsys.readouterr()
    argv = ["robot", "run", "jupp", "--db", db, "--driver", f"tests.lab.test_runner:{driver}"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"trial 1: the driver returned {returned}" in err and why in err
    assert "nothing is stored and trial 1 is still pending" in err
    with open_store(db, create=False) as store:
        session = Session.open(store, "jupp")
        assert session.progress().recorded == 0 and session.pending().trial == 1


def test_cli_driver_failure_is_exit_1_with_its_traceback(tmp_path, capsys):
    db = str(tmp_path / "lab.sqlite")
    assert main(["robot", "start", "jupp", "--db", db, "--trials", "4"]) == 0
    assert (
        main(["robot", "run", "jupp", "--db", db, "--driver", "tests.lab.test_runner:Broken"]) == 1
    )
    err = capsys.readouterr().err
    assert "the driver failed: RuntimeError('serial port closed')" in err and "Traceback" in err
    assert (
        main(["robot", "run", "jupp", "--db", db, "--driver", "tests.lab.test_runner:Stuck"]) == 2
    )
    assert "times in a row" in capsys.readouterr().err
