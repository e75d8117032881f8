"""The robots gaitopt simulates, each described as the simulation drives it.

A configuration names its robot (``jupp``) and may override numbers of its
description (a payload on the trunk, weaker servos, more gear play): :func:`describe`
turns that choice into a :class:`~gaitopt.robots.description.RobotDescription`.
A team's own robot is a description file beside its model (:mod:`.own`), which
:func:`describe_file` makes walkable (:mod:`.own_model`, the only module here that
imports MuJoCo); its numbers too may be overridden (:data:`.own.OVERRIDE_FIELDS`: a
payload, the servos', gear play), on the model the file describes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from gaitopt.names import unknown as unknown_name
from gaitopt.robots import jupp, own, own_model
from gaitopt.robots.description import RobotDescription

Overrides = tuple[tuple[str, float], ...]


@dataclass(frozen=True)
class RobotEntry:
    """One robot of the registry: how to build it and which numbers a user may set."""

    build: Callable[[Overrides], RobotDescription]
    fields: Callable[[], dict[str, float]]
    summary: str


def _jupp(overrides: Overrides) -> RobotDescription:
    return jupp.description(jupp.spec_with(overrides), overrides)


ROBOTS: dict[str, RobotEntry] = {
    "jupp": RobotEntry(
        _jupp, jupp.overridable_fields, "the paper's Jupp (0.60 m, 2.3 kg, 19 servos)"
    ),
}
"""Every robot by name."""

DEFAULT_ROBOT = "jupp"


def describe(name: str = DEFAULT_ROBOT, overrides: Overrides = ()) -> RobotDescription:
    """The robot ``name`` with ``overrides`` applied.

    Raises:
        ValueError: an unknown robot or a bad override; the message says which.
    """
    entry = ROBOTS.get(name)
    if entry is None:
        raise ValueError(unknown_name("robot", name, sorted(ROBOTS)))
    return entry.build(tuple(overrides))


_BUILT: dict[tuple[str, Overrides], own_model.BuiltRobot] = {}


def build_file(path: str, sha256: str = "", overrides: Overrides = ()) -> own_model.BuiltRobot:
    """The walkable model of the description file ``path`` (built once per content and
    overrides), or of its variant ``overrides`` (:data:`.own.OVERRIDE_FIELDS`).

    Raises:
        RobotFileError: a bad description or model, or (``sha256`` given) a file whose
            content is no longer that digest's.
        ValueError: a bad override (one line naming the field).
    """
    robot = own.read(path)
    changes = own.checked_overrides(robot.name, overrides)
    if sha256 and robot.digest != sha256:
        raise own.RobotFileError(
            f"{path}: the robot description or its model changed since this run was "
            f"stored (digest {robot.digest[:12]}, the run's {sha256[:12]})"
        )
    built = _BUILT.get((robot.digest, changes))
    if built is None:
        built = _BUILT[(robot.digest, changes)] = own_model.build(robot, changes)
    return built


def file_fields(path: str, sha256: str = "") -> dict[str, float]:
    """Every number of the file's robot an override may set, by name, with its value
    (as :func:`gaitopt.robots.jupp.overridable_fields` for Jupp): no payload, the
    servos' numbers (the file's, or Jupp's scaled), no gear play."""
    built = build_file(path, sha256)
    out = {own.PAYLOAD_FIELD: 0.0}
    for servo, numbers in (("leg_servo", built.leg_servo), ("arm_servo", built.arm_servo)):
        out.update({f"{servo}.{k}": v for k, v in numbers.items()})
    return {k: out[k] for k in own.OVERRIDE_FIELDS}


def describe_file(path: str, sha256: str = "", overrides: Overrides = ()) -> RobotDescription:
    """The team's robot of the description file ``path``, or its variant ``overrides``
    (:func:`build_file`)."""
    built = build_file(path, sha256, overrides)
    return RobotDescription(
        name=built.file.name,
        mjcf=lambda steps_per_tick: own_model.xml_for(built, steps_per_tick),
        actuator_names=built.actuator_names,
        gyro_sensor=own_model.GYRO,
        fsr_sensors={side: own_model.fsr_names(side) for side in own.SIDES},
        trunk_body=built.trunk_body,
        pelvis_body=built.root_body,
        root_joint=built.root_joint,
        floor_geom=own_model.FLOOR,
        sole_geoms={side: built.legs[side].sole_geom for side in own.SIDES},
        sole_sites={side: own_model.sole_site(side) for side in own.SIDES},
        gyro_range_radps=built.file.gyro_range_radps,
        control_rate_hz=own_model.CONTROL_RATE_HZ,
        leg_length_m=built.leg_length_m,
        mass_kg=built.mass_kg,
        key=(("sha256", built.file.digest), *built.overrides),
        hip_half_width_m=built.hip_half_width_m,
        servo_map=built.servo_map,
    )


__all__ = [
    "DEFAULT_ROBOT",
    "ROBOTS",
    "RobotDescription",
    "build_file",
    "describe",
    "describe_file",
    "file_fields",
]
