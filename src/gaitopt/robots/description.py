"""What the simulation, the gait engine and the limits need to know of a robot.

A :class:`RobotDescription` is the seam between a robot's model and everything that
drives it: the MJCF to compile, the actuators in the order of the gait engine's
targets (``gaitopt.gait.engine.TARGET_ROLES``), the names of its sensors and bodies,
and the few numbers the trial loop reads (gyro range, control rate). The simulated
robot (``gaitopt.sim.robot.SimRobot``) reads nothing else; a robot is described by
a module of this package (Jupp: :mod:`gaitopt.robots.jupp`) or by a team's own
description file (:mod:`gaitopt.robots.own`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from gaitopt.params import GaitScale, Parameter, scale_for, scaled_parameters

SIDES = ("left", "right")


@dataclass(frozen=True)
class RobotDescription:
    """One robot, as the simulation drives it.

    Attributes:
        name: the robot's name, as a configuration chooses it (``jupp``).
        mjcf: ``mjcf(steps_per_tick) -> str``, the model's MJCF text with the
            physics timestep of that many steps per control tick.
        actuator_names: the servos in the model's order (Jupp's: the gait engine's
            targets, each driving the joint of the same name).
        gyro_sensor: the trunk gyro (3 axes, rad/s).
        fsr_sensors: per side (``left``, ``right``) the heel force sensors whose
            readings are summed (N).
        trunk_body: the body whose position and tilt decide distance and falls.
        pelvis_body: the body whose height decides a fall.
        root_joint: the free joint of the floating base.
        floor_geom: the floor, whose friction and softness the world draws.
        sole_geoms: per side, the geom that touches the floor.
        sole_sites: per side, a site at the sole's centre, on its underside.
        gyro_range_radps: the gyro saturates at +- this rate.
        control_rate_hz: the rate at which the gait engine sends targets.
        leg_length_m: hip axes to ankle axes, leg straight.
        mass_kg: the whole robot.
        hip_half_width_m: half the distance between the two hips' pitch axes (the
            lateral scale of the gait's parameters, :func:`gaitopt.params.scale_for`).
        servo_map: None when the actuators are the gait engine's targets in order
            (Jupp); else per actuator ``(target, sign, offset_rad)``: the index of the
            engine's target it follows (-1: none, it holds ``offset_rad``), and the
            joint angle ``sign * target + offset_rad`` it is sent.
        key: the choice it was built from (the robot's overrides, or its file's
            digest): what tells two descriptions apart.
    """

    name: str
    mjcf: Callable[[int], str] = field(compare=False, repr=False)
    actuator_names: tuple[str, ...]
    gyro_sensor: str
    fsr_sensors: dict[str, tuple[str, ...]]
    trunk_body: str
    pelvis_body: str
    root_joint: str
    floor_geom: str
    sole_geoms: dict[str, str]
    sole_sites: dict[str, str]
    gyro_range_radps: float
    control_rate_hz: float
    leg_length_m: float
    mass_kg: float
    key: tuple[tuple[str, float | str], ...] = ()
    hip_half_width_m: float = 0.045
    servo_map: tuple[tuple[int, float, float], ...] | None = None

    def gait_scale(self) -> GaitScale:
        """How this robot's gait ranges differ from Jupp's (:func:`gaitopt.params.scale_for`)."""
        return scale_for(self.leg_length_m, self.hip_half_width_m)

    def parameters(self) -> tuple[Parameter, ...]:
        """The gait parameters with their ranges and defaults scaled to this robot."""
        return scaled_parameters(self.gait_scale())

    def physics_timestep_s(self, steps_per_tick: int) -> float:
        """The timestep (s) of ``steps_per_tick`` physics steps per control tick.

        Rounded to the 9 significant digits the MJCF carries, so that a model compiled
        with one timestep and a model switched to it at run time step identically.
        """
        return float(f"{1.0 / self.control_rate_hz / steps_per_tick:.9g}")
