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

import dataclasses
import importlib
import importlib.util
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np

from gaitopt.definition.robot import RobotChoice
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
        tracker_noise_m: standard deviation of the tracker's position noise, per
            sample and axis (drawn from the trial's seed, a stream of its own).
        tracker_resolution_m: the tracker reports positions rounded to this (m);
            0: exact.
        tracker_clock_s: the tracker stamps its samples rounded to this (s); 0: exact.
    """

    trial: TrialDefinition | None = None
    tracker_rate_hz: float = 25.0
    overshoot: float = 1.5
    tracker_noise_m: float = 0.0
    tracker_resolution_m: float = 0.0
    tracker_clock_s: float = 0.0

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
        if self.tracker_noise_m > 0.0:
            noise = np.random.default_rng([int(request.seed), TRACKER_STREAM])
            xy = xy + noise.normal(0.0, self.tracker_noise_m, xy.shape)
        xy = _rounded(xy, self.tracker_resolution_m)
        stamps = _rounded(t[keep], self.tracker_clock_s)
        track = Track(stamps, xy[:, 0].copy(), xy[:, 1].copy())
        reached = project(track, heading_deg=request.heading_deg, d_exp_m=request.d_exp_m).reached
        return track, bool(outcome.fell and not reached)


def _rounded(values: np.ndarray, resolution: float) -> np.ndarray:
    """``values`` rounded to multiples of ``resolution`` (a copy; exact if 0)."""
    if resolution <= 0.0:
        return values.copy()
    digits = -int(round(math.log10(resolution)))
    if math.isclose(10.0**-digits, resolution):
        return np.round(values, digits)  # prints as its decimal digits (a smaller store)
    return np.round(values / resolution) * resolution


TRACKER_STREAM = 0x7AC4
"""The stream of a simulated tracker's noise: the walk's own draws stay its seed's."""

STANDIN_ROBOT = RobotChoice(
    "jupp",
    (
        ("leg_servo.backlash_rad", math.radians(1.5)),
        ("leg_servo.kp_nm_per_rad", 27.0),
        ("leg_servo.stall_torque_nm", 1.8),
        ("trunk_payload_kg", 0.06),
    ),
)
"""The stand-in's body: not the model the gaits are optimised on. 60 g more on the
trunk (a bigger battery), leg servos 10 % weaker and softer, 1.5 degrees of gear play
(1 in the model). Chosen before any run with it and not tuned afterwards."""

STANDIN_FLOOR = (0.55, 0.8)
"""The stand-in's floor friction (the model's carpet: 0.65 to 0.95): another hall."""

STANDIN_TRACKER_RATE_HZ = 10.0
STANDIN_TRACKER_NOISE_M = 0.01
STANDIN_TRACKER_RESOLUTION_M = 0.001
STANDIN_TRACKER_CLOCK_S = 0.001
"""A laser scanner's view of the stand-in: 10 Hz, 1 cm of noise per sample and axis,
positions in mm and time stamps in ms (as a scanner reports them)."""


def standin(trial: TrialDefinition | None = None) -> SimulatedRobot:
    """The stand-in robot: a simulated robot that is deliberately not the model, walked
    with the run's trial otherwise and measured as the real one is (docs/real-robot.md,
    "A stand-in robot")."""
    base = trial if trial is not None else TrialDefinition()
    world = dataclasses.replace(base.world, friction_range=STANDIN_FLOOR)
    return SimulatedRobot(
        trial=base.replace(robot=STANDIN_ROBOT, world=world),
        tracker_rate_hz=STANDIN_TRACKER_RATE_HZ,
        tracker_noise_m=STANDIN_TRACKER_NOISE_M,
        tracker_resolution_m=STANDIN_TRACKER_RESOLUTION_M,
        tracker_clock_s=STANDIN_TRACKER_CLOCK_S,
    )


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
    """``sim`` (the simulated robot with ``trial`` settings), ``standin`` (a simulated
    robot unlike the model, :func:`standin`) or ``MODULE:CLASS``.

    ``MODULE:CLASS`` is imported (the working directory first on the path, so a
    ``my_robot.py`` next to you works) and called with no arguments.

    Args:
        space: the run's declared space, if any: ``sim`` refuses one it cannot walk.

    Returns:
        A label for the store's ``worker`` column, and the driver.
    """
    if spec in ("sim", "standin"):
        why = None if space is None else space.not_walkable()
        if why is not None:
            raise DriverError(
                f"--driver {spec} walks only the paper's gait, and {why}; run this run "
                "with a driver of your own (--driver MODULE:CLASS) or in operator mode "
                "(docs/real-robot.md, 'Your own walk engine')"
            )
        if not _mujoco_installed():
            raise DriverError(
                f"--driver {spec} walks in MuJoCo, which is not installed: pip install "
                "'gaitopt[sim]' (a robot run needs it only for the simulated robot)"
            )
        if spec == "standin":
            return "driver:standin", standin(trial)
        return "driver:sim", SimulatedRobot(trial)
    module_name, sep, attr = spec.partition(":")
    if not sep or not module_name or not attr:
        raise DriverError(f"--driver must be 'sim', 'standin' or MODULE:CLASS, got {spec!r}")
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
