"""What the simulation, the gait engine and the limits need to know of a robot.

A :class:`RobotDescription` is the seam between a robot's model and everything that
drives it: the MJCF to compile, the actuators in the order of the gait engine's
targets (``gaitopt.gait.engine.TARGET_ROLES``), the names of its sensors and bodies,
and the few numbers the trial loop reads (gyro range, control rate). The simulated
robot (``gaitopt.sim.robot.SimRobot``) reads nothing else; a robot is described by
a module of this package (Jupp: :mod:`gaitopt.robots.jupp`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

SIDES = ("left", "right")


@dataclass(frozen=True)
class RobotDescription:
    """One robot, as the simulation drives it.

    Attributes:
        name: the robot's name, as a configuration chooses it (``jupp``).
        mjcf: ``mjcf(steps_per_tick) -> str``, the model's MJCF text with the
            physics timestep of that many steps per control tick.
        actuator_names: the servos in the order of the gait engine's targets; each
            actuator drives the joint of the same name.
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
    key: tuple[tuple[str, float], ...] = ()
    """The choice it was built from (name's overrides): what tells two descriptions apart."""

    def physics_timestep_s(self, steps_per_tick: int) -> float:
        """The timestep (s) of ``steps_per_tick`` physics steps per control tick.

        Rounded to the 9 significant digits the MJCF carries, so that a model compiled
        with one timestep and a model switched to it at run time step identically.
        """
        return float(f"{1.0 / self.control_rate_hz / steps_per_tick:.9g}")
