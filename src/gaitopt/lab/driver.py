"""Program mode: the protocol a robot's driver implements, and the simulated robot.

A driver runs one trial on its robot and reports what happened::

    class MyRobot:
        def run_trial(self, request: TrialRequest) -> Measurement | TrackedTrial:
            send(request.params)        # physical units, every value inside its range
            ...                         # walk, watch, stop
            return Measurement(distance_m=2.1, time_s=9.8, fell=True)

It may raise :class:`DiscardTrial` for a trial that ended for reasons not of the gait
(the robot left the tracker's area); the runner logs it and asks the same trial again.
Any other exception stops the run; the trial stays pending and nothing is lost.

:class:`SimulatedRobot` is such a driver for the simulated robot: it walks the gait in
MuJoCo and reports the trunk's positions as a tracker would.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np

from gaitopt.definition.trial import TrialDefinition
from gaitopt.lab.measurement import Measurement, TrackedTrial
from gaitopt.lab.request import TrialRequest
from gaitopt.lab.track import Track, heading_vector, project
from gaitopt.params import DEFAULTS, GaitParams
from gaitopt.space import ParameterSpace


class DiscardTrial(Exception):
    """Raised by a driver: the trial ended for reasons not of the gait.

    Attributes:
        why: the reason, logged with the discard.
    """

    def __init__(self, why: str) -> None:
        super().__init__(why)
        self.why = why


class DriverError(ValueError):
    """A driver that cannot be loaded; the message says why."""


@runtime_checkable
class RobotDriver(Protocol):
    """What the unattended runner calls, once per trial."""

    def run_trial(self, request: TrialRequest) -> Measurement | TrackedTrial: ...


@dataclass(frozen=True)
class SimulatedRobot:
    """The simulated robot as a driver, reporting a tracker's view of each trial.

    The simulation walks until the trunk is ``overshoot`` x d_exp from the start (any
    direction), falls, or times out; its trunk positions, taken at ``tracker_rate_hz``
    and turned so that the robot's forward axis (world +x) points along the run's
    heading, are the track. The run then measures the distance on the straight line
    as for the real robot; a fall counts only if the robot did not reach d_exp on the
    line before it.

    Attributes:
        trial: the trial's definition (the configuration's ``trial`` table, the
            default trial if None; ``d_exp_m`` is replaced as above).
        tracker_rate_hz: how often the "tracker" samples the trunk.
        overshoot: how much further than d_exp the simulation runs.
    """

    trial: TrialDefinition | None = None
    tracker_rate_hz: float = 25.0
    overshoot: float = 1.5

    def run_trial(self, request: TrialRequest) -> TrackedTrial:
        track, fell = self.simulate(request)
        return TrackedTrial(track, fell)

    def simulate(self, request: TrialRequest) -> tuple[Track, bool]:
        """Walk ``request.params`` with ``request.seed``: (track, fell before d_exp)."""
        from gaitopt.sim.trial import TrialTrace, run_trial

        gait = walkable_gait(request)
        trial = self.trial if self.trial is not None else TrialDefinition()
        settings = trial.replace(d_exp_m=self.overshoot * request.d_exp_m)
        trace = TrialTrace()
        outcome = run_trial(gait, settings, request.seed, trace=trace)
        if outcome.reason in ("invalid", "unstable") or len(trace.time_s) < 2:
            raise RuntimeError(
                f"simulated trial {request.trial}: {outcome.reason} {outcome.message}"
            )
        t = np.asarray(trace.time_s)
        xy = np.asarray(trace.torso_xyz_m)[:, :2]
        step = max(1, int(round(1.0 / (self.tracker_rate_hz * (t[1] - t[0])))))
        keep = np.unique(np.r_[np.arange(0, len(t), step), len(t) - 1])
        u = heading_vector(request.heading_deg)
        rot = np.array([[u[0], -u[1]], [u[1], u[0]]])  # world +x -> the heading
        xy = xy[keep] @ rot.T
        track = Track(t[keep].copy(), xy[:, 0].copy(), xy[:, 1].copy())
        reached = project(track, heading_deg=request.heading_deg, d_exp_m=request.d_exp_m).reached
        return track, bool(outcome.fell and not reached)


def walkable_gait(request: TrialRequest) -> GaitParams:
    """The request's gait for the simulated robot: the paper's 13 parameters.

    A declared space of Table I's parameters is put into the hand-tuned gait.

    Raises:
        ValueError: a declared space the simulated robot cannot walk.
    """
    if isinstance(request.params, GaitParams):
        return request.params
    assert request.space is not None
    return request.space.gait(request.params, DEFAULTS)


def _mujoco_installed() -> bool:
    try:
        return importlib.util.find_spec("mujoco") is not None
    except ImportError:
        return False


def load_driver(
    spec: str,
    *,
    trial: TrialDefinition | None = None,
    space: ParameterSpace | None = None,
) -> tuple[str, RobotDriver]:
    """``sim`` (the simulated robot with ``trial`` settings) or ``MODULE:CLASS``.

    ``MODULE:CLASS`` is imported (the working directory first on the path, so a
    ``my_robot.py`` next to you works) and called with no arguments.

    Args:
        space: the run's declared space, if any: ``sim`` refuses one it cannot walk.

    Returns:
        A label for the store's ``worker`` column, and the driver.
    """
    if spec == "sim":
        why = None if space is None else space.not_walkable()
        if why is not None:
            raise DriverError(
                f"--driver sim walks only the paper's gait, and {why}; run this run "
                "with a driver of your own (--driver MODULE:CLASS) or in operator mode "
                "(docs/real-robot.md, 'Your own walk engine')"
            )
        if not _mujoco_installed():
            raise DriverError(
                "--driver sim walks in MuJoCo, which is not installed: pip install "
                "'gaitopt[sim]' (a robot run needs it only for the simulated robot)"
            )
        return "driver:sim", SimulatedRobot(trial)
    module_name, sep, attr = spec.partition(":")
    if not sep or not module_name or not attr:
        raise DriverError(f"--driver must be 'sim' or MODULE:CLASS, got {spec!r}")
    cwd = str(Path.cwd())
    if cwd not in sys.path:
        sys.path.insert(0, cwd)
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise DriverError(f"--driver {spec}: cannot import {module_name!r}: {exc}") from None
    factory = getattr(module, attr, None)
    if factory is None:
        raise DriverError(f"--driver {spec}: {module_name!r} has no {attr!r}")
    driver = factory()
    if not isinstance(driver, RobotDriver):
        raise DriverError(f"--driver {spec}: {attr} has no run_trial(request) method")
    return f"driver:{spec}", driver
